"""A Python FMI master (fmpy FMU2Slave) coupling ShearBuilding.fmu and GranularAbsorber.fmu,
the same Gauss-Seidel exchange as `gsa cosim`; writes CSV. SI units.

usage: master_loop.py FMU_DIR GROUND_CSV STEP STOP OUT_CSV [absorber_param=value ...]
GROUND_CSV: two columns, time (s) and a_g (m/s^2), linear between samples.
"""
import csv
import shutil
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def slave(path, name, params):
    md = read_model_description(path)
    unzip = extract(path)
    vr = {v.name: v for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for k, x in params.items():
        v = vr[k]
        if v.type == 'Integer':
            s.setInteger([v.valueReference], [int(x)])
        else:
            s.setReal([v.valueReference], [float(x)])
    s.exitInitializationMode()
    return s, {k: v.valueReference for k, v in vr.items()}, unzip


def main():
    fmu_dir, ground_csv, h, stop, out = sys.argv[1:6]
    h, stop = float(h), float(stop)
    params = dict(a.split('=') for a in sys.argv[6:])
    rec = np.loadtxt(ground_csv, delimiter=',', skiprows=1)
    ground = lambda t: float(np.interp(t, rec[:, 0], rec[:, 1], left=0.0, right=0.0))

    a, av, az = slave(f'{fmu_dir}/GranularAbsorber.fmu', 'absorber', params)
    b, bv, bz = slave(f'{fmu_dir}/ShearBuilding.fmu', 'building', {})
    rows = []
    f = 0.0
    t = 0.0
    n = int(round(stop / h))
    for k in range(n):
        t1 = (k + 1) * h
        ag0, ag1 = ground(t), ground(t1)
        b.setReal([bv['F_absorber']], [f])
        a_roof = b.getReal([bv['a_roof']])[0]
        a.setReal([av['a_x']], [a_roof])
        a.doStep(t, h)
        f, fy, phi = a.getReal([av['F_x'], av['F_y'], av['phi']])
        b.setReal([bv['a_g'], bv['F_absorber']], [ag0, f])
        b.setRealInputDerivatives([bv['a_g']], [1], [(ag1 - ag0) / h])
        b.doStep(t, h)
        t = t1
        x_roof, a1 = b.getReal([bv['x_roof'], bv['a_roof']])
        rows.append((t, x_roof, a1, f, fy, phi))
    for s, z in ((a, az), (b, bz)):
        s.terminate()
        s.freeInstance()
        shutil.rmtree(z, ignore_errors=True)
    with open(out, 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(['t (s)', 'x_floor (m)', 'a_floor (m/s^2)', 'F_x (N)', 'F_y (N)', 'phi (rad)'])
        for r in rows:
            w.writerow([repr(x) for x in r])
    print(f'{n} steps, peak roof displacement {max(abs(r[1]) for r in rows):.6e} m')


if __name__ == '__main__':
    main()
