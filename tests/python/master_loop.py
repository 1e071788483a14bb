"""The Python master of examples/fmpy_building.py on a given record, for the test that compares
it with `gsa cosim`. SI units.

usage: master_loop.py FMU_DIR GROUND_CSV STEP STOP OUT_CSV [absorber_param=value ...]
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'examples'))
import fmpy_building as ex  # noqa: E402


def main():
    fmu_dir, ground_csv, h, stop, out = sys.argv[1:6]
    h, stop = float(h), float(stop)
    params = {k: float(v) for k, v in (a.split('=') for a in sys.argv[6:])}
    tr, ar = ex.read_record(ground_csv)
    ground = lambda t: float(ex.np.interp(t, tr, ar, left=0.0, right=0.0))
    absorber = ex.open_slave(f'{fmu_dir}/GranularAbsorber.fmu', 'absorber', params)
    building = ex.open_slave(f'{fmu_dir}/ShearBuilding.fmu', 'building', {})
    rows = ex.couple(building, absorber, ground, h, stop)
    ex.close_slave(absorber)
    ex.close_slave(building)
    ex.write_rows(out, rows)
    print(f'{len(rows)} steps, peak roof displacement {max(abs(r[1]) for r in rows):.6e} m')


if __name__ == '__main__':
    main()
