"""An OpenSeesPy shear building under the El Centro 1940 N-S record, with the granular absorber
on its roof served by `gsa bridge` over zenoh. SI units.

    cargo run --release -- bridge --config examples/bridge/bridge.toml --listen tcp/127.0.0.1:7447 &
    pip install openseespy==3.7.1.2 eclipse-zenoh numpy
    python examples/opensees_building.py --connect tcp/127.0.0.1:7447 --duration 10

The building: 5 floors of 2 kg on 2500 N/m storeys (as examples/el_centro_5storey.toml),
Rayleigh damping of 1 % in modes 1 and 2, Newmark average acceleration at the communication
step. Per step [t, t+dt] the absolute roof acceleration at t goes to the bridge, and the force
the absorber returns (impulse-averaged over the step) is applied to the roof over the step.
The run is made bare (no absorber) and coupled; peaks, RMS and steps per second are printed
and both histories written as CSV.
"""
import argparse
import csv
import os
import sys
import time

import numpy as np
import openseespy.opensees as ops

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gsa_zenoh as gz  # noqa: E402
from fmpy_building import read_record  # noqa: E402


def build(n, m, k, zeta, rec_dt, rec_a):
    """The shear building in relative coordinates, with a uniform ground excitation."""
    ops.wipe()
    ops.model('basic', '-ndm', 1, '-ndf', 1)
    ops.node(0, 0.0)
    ops.fix(0, 1)
    ops.uniaxialMaterial('Elastic', 1, k)
    for i in range(1, n + 1):
        ops.node(i, 0.0)  # zeroLength storeys: every node at the origin
        ops.mass(i, m)
        ops.element('zeroLength', i, i - 1, i, '-mat', 1, '-dir', 1)
    w1, w2 = np.sqrt(ops.eigen(2))
    a0, a1 = zeta * 2 * w1 * w2 / (w1 + w2), zeta * 2 / (w1 + w2)
    ops.rayleigh(a0, 0.0, 0.0, a1)
    ops.timeSeries('Path', 1, '-dt', rec_dt, '-values', *rec_a)
    ops.pattern('UniformExcitation', 1, 1, '-accel', 1)
    ops.timeSeries('Constant', 2)
    ops.constraints('Plain')
    ops.numberer('Plain')
    ops.system('BandGeneral')
    ops.algorithm('Linear')
    ops.integrator('Newmark', 0.5, 0.25)
    ops.analysis('Transient')
    return w1 / (2 * np.pi)


def run(n, dt, steps, ground, client):
    rows, f, seq = [], 0.0, 1
    if client is not None:
        info = client.info()
        seq, t_abs = info['next_seq'], info['time_s']
    t0 = time.perf_counter()
    for k in range(steps):
        t = k * dt
        if client is not None:
            a_roof = ops.nodeAccel(n, 1) + ground(t)  # absolute = relative + ground
            _, t_abs, out = client.step(seq, t_abs, dt, a_roof)
            seq += 1
            f = out['F_x']
        ops.remove('loadPattern', 2)
        ops.pattern('Plain', 2, 2)
        ops.load(n, f)
        if ops.analyze(1, dt) != 0:
            raise RuntimeError(f'OpenSees analysis failed at t = {t} s')
        rows.append((t + dt, ops.nodeDisp(n, 1), ops.nodeAccel(n, 1) + ground(t + dt), f))
    return rows, steps / (time.perf_counter() - t0)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--connect', action='append', help='bridge endpoint, e.g. tcp/127.0.0.1:7447')
    p.add_argument('--config', help='zenoh JSON5 configuration instead (TLS, user/password)')
    p.add_argument('--id', default='roof')
    p.add_argument('--record', default=os.path.join(here, 'data', 'elcentro_1940_ns_chopra.csv'))
    p.add_argument('--scale', type=float, default=0.2)
    p.add_argument('--duration', type=float, default=10.0)
    p.add_argument('--dt', type=float, default=1e-3)
    p.add_argument('--no-reset', action='store_true', help='continue the instance instead of resetting it')
    p.add_argument('--out', default='opensees-out')
    a = p.parse_args()
    tr, ar = read_record(a.record, a.scale)
    rec_dt = float(tr[1] - tr[0])
    ground = lambda t: float(np.interp(t, tr, ar, left=0.0, right=0.0))
    steps = int(round(a.duration / a.dt))
    n = 5
    os.makedirs(a.out, exist_ok=True)
    results = {}
    with gz.session(a.connect, a.config) as s:
        client = gz.GsaClient(s, a.id, timeout=60.0)
        if not a.no_reset:
            client.reset()
        for label, c in (('bare', None), ('absorber', client)):
            f1 = build(n, 2.0, 2500.0, 0.01, rec_dt, ar)
            rows, rate = run(n, a.dt, steps, ground, c)
            x = np.array([r[1] for r in rows])
            results[label] = (np.max(np.abs(x)), np.sqrt(np.mean(x * x)))
            with open(os.path.join(a.out, f'opensees_{label}.csv'), 'w', newline='') as fh:
                w = csv.writer(fh)
                w.writerow(['t (s)', 'x_roof (m)', 'a_roof (m/s^2)', 'F_absorber (N)'])
                w.writerows(rows)
            print(f'{label:>9}: first mode {f1:.3f} Hz, peak roof displacement {results[label][0]:.4e} m, '
                  f'RMS {results[label][1]:.4e} m, {rate:.0f} steps/s')
    (pb, rb), (pa, ra) = results['bare'], results['absorber']
    print(f'reduction: peak {100 * (1 - pa / pb):.1f} %, RMS {100 * (1 - ra / rb):.1f} %')


if __name__ == '__main__':
    main()
