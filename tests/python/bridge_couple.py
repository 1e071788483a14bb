"""Couples the lab prototype's strip (ShearBuilding.fmu, 1 storey, from 20 mm) with an absorber
served by `gsa bridge`, through the Python client of examples/gsa_zenoh.py. Writes CSV rows
(x (m), F_x (N)) per step. usage: bridge_couple.py FMU_DIR ENDPOINT ID STEPS"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'examples'))
import fmpy_building as ex  # noqa: E402
import gsa_zenoh as gz  # noqa: E402

fmu_dir, endpoint, inst, steps, out = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
strip = ex.open_slave(os.path.join(fmu_dir, 'ShearBuilding.fmu'), 'strip',
                      {'storeys': 1, 'm_1': 10.5, 'k_1': 142.0, 'damping_ratio': 0.001,
                       'initial_roof_displacement': 0.02})
v = strip.vr
h, f = 1e-3, 0.0
rows = []
with gz.session([endpoint]) as s:
    c = gz.GsaClient(s, inst)
    for k in range(steps):
        t = k * h
        strip.setReal([v['F_absorber']], [f])
        a = strip.getReal([v['a_roof']])[0]
        _, _, o = c.step(k + 1, t, h, a)
        f = o['F_x']
        strip.setReal([v['a_g'], v['F_absorber']], [0.0, f])
        strip.doStep(t, h)
        rows.append((strip.getReal([v['x_roof']])[0], f))
ex.close_slave(strip)
with open(out, 'w') as fh:
    for x, f in rows:
        fh.write(f'{x!r},{f!r}\n')
print(f'{steps} steps, x at the end {rows[-1][0]:.6e} m')
