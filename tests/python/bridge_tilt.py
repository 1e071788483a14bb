"""Steps an absorber served by `gsa bridge` on a rocking, swaying floor through the Python
client of examples/gsa_zenoh.py (64-byte step requests). Writes CSV rows (a_x, theta,
theta_dot, theta_ddot sent; F_x (N), M_z (N m) back) per step. usage: bridge_tilt.py ENDPOINT ID STEPS OUT"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'examples'))
import gsa_zenoh as gz  # noqa: E402

endpoint, inst, steps, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
h, w = 1e-3, 2.0 * math.pi * 0.6
rows = []
with gz.session([endpoint]) as s:
    c = gz.GsaClient(s, inst)
    for k in range(steps):
        t = k * h
        sn, cs = math.sin(w * t), math.cos(w * t)
        sent = (0.5 * cs, 0.1 * sn, 0.1 * w * cs, -0.1 * w * w * sn)
        _, _, o = c.step(k + 1, t, h, sent[0], 0.0, *sent[1:])
        rows.append(sent + (o['F_x'], o['M_z']))
with open(out, 'w') as fh:
    for r in rows:
        fh.write(','.join(repr(x) for x in r) + '\n')
print(f'{steps} steps, M_z at the end {rows[-1][1]:.6e} N m')
