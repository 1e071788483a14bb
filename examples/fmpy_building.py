"""A 5-storey shear building under the El Centro 1940 N-S record, with and without the granular
absorber on its roof: two FMUs coupled by a Python master loop on fmpy. SI units.

    cargo run --release -- fmu build              # makes target/fmu-out/*.fmu
    pip install fmpy matplotlib
    python examples/fmpy_building.py --duration 10

Per communication step [t, t+h] (Gauss-Seidel, the same exchange as `gsa cosim`):
  1. the building gives its roof's absolute acceleration at t, under the last absorber force;
  2. the absorber steps with it as input and returns the force it exerted over the step,
     averaged by impulse;
  3. the building steps under that force, with a_g linear over the step (input derivative).
Writes building_bare.csv and building_absorber.csv, and a plot when matplotlib is installed.
"""
import argparse
import csv
import os
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

G = 9.80665


def open_slave(path, name, params):
    """Instantiates and initialises a Co-Simulation FMU with parameters {name: value}."""
    md = read_model_description(path)
    unzip = extract(path)
    var = {v.name: v for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for k, x in params.items():
        if var[k].type == 'Integer':
            s.setInteger([var[k].valueReference], [int(x)])
        else:
            s.setReal([var[k].valueReference], [float(x)])
    s.exitInitializationMode()
    s.vr = {k: v.valueReference for k, v in var.items()}
    s.unzip = unzip
    return s


def close_slave(s):
    s.terminate()
    s.freeInstance()
    shutil.rmtree(s.unzip, ignore_errors=True)


def read_record(path, scale=1.0):
    """Two-column CSV, time (s) and acceleration with its unit in the header: (g) or (m/s^2)."""
    with open(path) as f:
        header = f.readline().lower()
    unit = G if '(g)' in header else 1.0
    rec = np.loadtxt(path, delimiter=',', skiprows=1)
    return rec[:, 0], rec[:, 1] * unit * scale


def couple(building, absorber, ground, h, stop):
    """Runs the loop; absorber None leaves the roof free. Returns rows
    (t, x_roof, a_roof, F_x, F_y, phi) after each step."""
    b = building.vr
    rows, f, t = [], 0.0, 0.0
    for k in range(int(round(stop / h))):
        t1 = (k + 1) * h
        ag0, ag1 = ground(t), ground(t1)
        fy = phi = 0.0
        if absorber is not None:
            building.setReal([b['F_absorber']], [f])
            a_roof = building.getReal([b['a_roof']])[0]
            absorber.setReal([absorber.vr['a_x']], [a_roof])
            absorber.doStep(t, h)
            f, fy, phi = absorber.getReal([absorber.vr[n] for n in ('F_x', 'F_y', 'phi')])
        building.setReal([b['a_g'], b['F_absorber']], [ag0, f])
        building.setRealInputDerivatives([b['a_g']], [1], [(ag1 - ag0) / h])
        building.doStep(t, h)
        t = t1
        x_roof, a_roof = building.getReal([b['x_roof'], b['a_roof']])
        rows.append((t, x_roof, a_roof, f, fy, phi))
    return rows


HEADER = ['t (s)', 'x_floor (m)', 'a_floor (m/s^2)', 'F_x (N)', 'F_y (N)', 'phi (rad)']


def write_rows(path, rows):
    with open(path, 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(HEADER)
        w.writerows([[repr(x) for x in r] for r in rows])


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--fmus', default=os.path.join(here, '..', 'target', 'fmu-out'))
    p.add_argument('--record', default=os.path.join(here, 'data', 'elcentro_1940_ns_chopra.csv'))
    p.add_argument('--scale', type=float, default=0.2, help='factor on the record')
    p.add_argument('--duration', type=float, default=10.0, help='simulated time (s)')
    p.add_argument('--step', type=float, default=1e-3, help='communication step (s)')
    p.add_argument('--slice', type=float, default=0.02,
                   help='periodic slice of the container simulated (m); 0 for all 200 mm')
    p.add_argument('--out', default='fmpy-building-out')
    a = p.parse_args()

    tr, ar = read_record(a.record, a.scale)
    ground = lambda t: float(np.interp(t, tr, ar, left=0.0, right=0.0))
    # The building of examples/el_centro_5storey.toml: 2 kg floors, 2500 N/m storeys, 1 %.
    building_params = {'storeys': 5, 'damping_ratio': 0.01}
    absorber_params = {'slice_length': a.slice, 'track_radius': 0.35, 'fill_level': 0.01}
    os.makedirs(a.out, exist_ok=True)
    results = {}
    for label in ('bare', 'absorber'):
        building = open_slave(os.path.join(a.fmus, 'ShearBuilding.fmu'), 'building', building_params)
        absorber = None
        if label == 'absorber':
            absorber = open_slave(os.path.join(a.fmus, 'GranularAbsorber.fmu'), 'absorber', absorber_params)
        rows = couple(building, absorber, ground, a.step, a.duration)
        for s in (building, absorber):
            if s is not None:
                close_slave(s)
        write_rows(os.path.join(a.out, f'building_{label}.csv'), rows)
        x = np.array([r[1] for r in rows])
        results[label] = (rows, np.max(np.abs(x)), np.sqrt(np.mean(x * x)))
        print(f'{label:>9}: peak roof displacement {results[label][1]:.4e} m, RMS {results[label][2]:.4e} m')
    (_, pb, rb), (_, pa, ra) = results['bare'], results['absorber']
    print(f'reduction: peak {100 * (1 - pa / pb):.1f} %, RMS {100 * (1 - ra / rb):.1f} %')
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except ImportError:
        print('matplotlib not installed: no plot')
        return
    fig, ax = plt.subplots(figsize=(9, 4))
    for label, (rows, _, _) in results.items():
        ax.plot([r[0] for r in rows], [r[1] for r in rows], label=label, lw=0.8)
    ax.set_xlabel('time (s)')
    ax.set_ylabel('roof displacement (m)')
    ax.set_title(f'5-storey building, El Centro 1940 N-S x {a.scale}')
    ax.legend()
    fig.tight_layout()
    png = os.path.join(a.out, 'building.png')
    fig.savefig(png, dpi=120)
    print(png)


if __name__ == '__main__':
    main()
