"""The lab strip as an OpenSeesPy 2-D frame (three DOFs per node: ux, uy, rz) carrying the
granular absorber at its tip, served by `gsa bridge` over zenoh; the tip's sway and tilt go to
the absorber (64-byte step requests), its force and moment come back. SI units.

    cargo run --release -- bridge --config examples/bridge/bridge.toml --listen tcp/127.0.0.1:7447 &
    pip install openseespy==3.7.1.2 eclipse-zenoh numpy      # (Debian: apt-get install libblas3 liblapack3)
    python examples/opensees_frame.py --connect tcp/127.0.0.1:7447 --id strip --duration 8

The frame: the 780 x 50 x 3 mm mild-steel strip as 8 elastic beam-column elements with
consistent mass and the P-delta transformation, clamped at its foot, a 4.570 kg tip mass with
0.02 kg m^2 of rotary inertia (0.585 Hz with the empty absorber, as gsa's `lab_rig`), modal
damping 0.001, Newmark average acceleration at the communication step. The weight of the
strip, the tip mass and the absorber (`--carried`, 0.107 kg: the 100 g container and the 7 g
charge of the bridge's `strip` instance) is applied first, in a static analysis held
constant: upright, the strip stands near its buckling load (91 N) and that weight halves its
stiffness, as gsa's cantilever does with its geometric stiffness. Released from rest in its
first mode with the tip at 65 mm, tilted by -0.1276 rad: the bridge's `strip` instance rests
there (`initial_tilt` in examples/bridge/bridge.toml; for another --x0 set it to the tilt this
script prints). Per step [t, t+dt] the tip's absolute acceleration, tilt rz, its rate and angular
acceleration at t go to the bridge, and the force and moment the absorber returns (impulse-
averaged over the step) are applied to the tip over the step. Prints the tip's peaks and the
log-decrement damping; writes the history as CSV.
"""
import argparse
import csv
import math
import os
import sys
import time

import numpy as np
import openseespy.opensees as ops

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gsa_zenoh as gz  # noqa: E402

L, B, T, E, RHO = 0.78, 0.05, 0.003, 2.0e11, 7850.0
TIP_MASS, TIP_INERTIA, ZETA, N_EL = 4.570, 0.02, 0.001, 8
G = 9.80665


def build(x0, carried):
    """The strip under its weight and the absorber's (`carried`, kg), released from rest in its
    first mode with the tip at x0 (m). The absorber's inertia is not in the frame: it comes back
    through the force and moment the bridge returns."""
    ops.wipe()
    ops.model('basic', '-ndm', 2, '-ndf', 3)
    for i in range(N_EL + 1):
        ops.node(i, 0.0, L * i / N_EL)
    ops.fix(0, 1, 1, 1)
    ops.geomTransf('PDelta', 1)
    a, iz = B * T, B * T ** 3 / 12.0
    for i in range(N_EL):
        ops.element('elasticBeamColumn', i + 1, i, i + 1, a, E, iz, 1, '-mass', RHO * a, '-cMass')
    top = N_EL
    ops.mass(top, TIP_MASS, TIP_MASS, TIP_INERTIA)
    # Gravity first, held: the strip's weight lumped at its nodes, the tip's and the absorber's.
    ops.timeSeries('Linear', 2)
    ops.pattern('Plain', 2, 2)
    w_el = RHO * a * (L / N_EL) * G
    for i in range(1, N_EL + 1):
        ops.load(i, 0.0, -w_el * (0.5 if i == N_EL else 1.0), 0.0)
    ops.load(top, 0.0, -(TIP_MASS + carried) * G, 0.0)
    ops.constraints('Plain')
    ops.numberer('Plain')
    ops.system('FullGeneral')
    ops.test('NormDispIncr', 1e-12, 20)
    ops.algorithm('Newton')
    ops.integrator('LoadControl', 1.0)
    ops.analysis('Static')
    if ops.analyze(1) != 0:
        raise RuntimeError('the gravity analysis failed: the strip buckles under its load')
    ops.loadConst('-time', 0.0)
    ops.wipeAnalysis()
    w1 = math.sqrt(ops.eigen('-fullGenLapack', 1)[0])
    shape = [[ops.nodeEigenvector(i, 1, d) for d in (1, 2, 3)] for i in range(N_EL + 1)]
    scale = x0 / shape[top][0]
    for i in range(1, N_EL + 1):
        for d in (1, 3):
            ops.setNodeDisp(i, d, scale * shape[i][d - 1], '-commit')
    ops.modalDamping(ZETA)
    ops.timeSeries('Constant', 1)
    ops.constraints('Plain')
    ops.numberer('Plain')
    ops.system('FullGeneral')
    ops.algorithm('Linear')
    ops.integrator('Newmark', 0.5, 0.25)
    ops.analysis('Transient')
    return w1 / (2 * math.pi), top


def run(top, dt, steps, client):
    rows, f, m, seq = [], 0.0, 0.0, 1
    if client is not None:
        info = client.info()
        seq, t_abs = info['next_seq'], info['time_s']
    t0 = time.perf_counter()
    for k in range(steps):
        t = k * dt
        if client is not None:
            # No ground motion: the tip's acceleration is absolute. OpenSees's rz is about +z,
            # counter-clockwise, as gsa's theta.
            _, t_abs, out = client.step(seq, t_abs, dt, ops.nodeAccel(top, 1), 0.0,
                                        ops.nodeDisp(top, 3), ops.nodeVel(top, 3), ops.nodeAccel(top, 3))
            seq += 1
            f, m = out['F_x'], out['M_z']
        ops.remove('loadPattern', 1)
        ops.pattern('Plain', 1, 1)
        ops.load(top, f, 0.0, m)
        if ops.analyze(1, dt) != 0:
            raise RuntimeError(f'OpenSees analysis failed at t = {t} s')
        rows.append((t + dt, ops.nodeDisp(top, 1), ops.nodeDisp(top, 3), f, m))
    return rows, steps / (time.perf_counter() - t0)


def peaks(rows):
    x = [r[1] for r in rows]
    return [x[i] for i in range(1, len(x) - 1) if x[i - 1] < x[i] >= x[i + 1] and x[i] > 0]


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--connect', action='append', help='bridge endpoint, e.g. tcp/127.0.0.1:7447')
    p.add_argument('--config', help='zenoh JSON5 configuration instead (TLS, user/password)')
    p.add_argument('--id', default='strip')
    p.add_argument('--x0', type=float, default=0.065)
    p.add_argument('--carried', type=float, default=0.107, help='absorber mass on the tip (kg)')
    p.add_argument('--duration', type=float, default=8.0)
    p.add_argument('--dt', type=float, default=1e-3)
    p.add_argument('--out', default='opensees-frame-out')
    a = p.parse_args()
    steps = int(round(a.duration / a.dt))
    os.makedirs(a.out, exist_ok=True)
    with gz.session(a.connect, a.config) as s:
        client = gz.GsaClient(s, a.id, timeout=60.0)
        client.reset()
        f1, top = build(a.x0, a.carried)
        print(f'release: tip at {a.x0} m tilted by {ops.nodeDisp(top, 3):.4f} rad')
        rows, rate = run(top, a.dt, steps, client)
    with open(os.path.join(a.out, 'opensees_frame.csv'), 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(['t (s)', 'x_tip (m)', 'rz_tip (rad)', 'F_absorber (N)', 'M_absorber (N m)'])
        w.writerows(rows)
    pk = peaks(rows)
    zeta = [math.log(pk[i] / pk[i + 1]) / (2 * math.pi) for i in range(len(pk) - 1)]
    print(f'strip: first mode {f1:.4f} Hz bare, {rate:.0f} steps/s coupled')
    print('tip peaks (mm): ' + ', '.join(f'{1e3 * x:.1f}' for x in pk))
    print('zeta per cycle: ' + ', '.join(f'{z:.4f}' for z in zeta))
    print(f'largest tilt {max(abs(r[2]) for r in rows):.4f} rad, largest moment {max(abs(r[4]) for r in rows):.4f} N m')


if __name__ == '__main__':
    main()
