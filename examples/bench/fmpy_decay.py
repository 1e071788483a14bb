"""Benchmark: wall time of the lab prototype's free decay through fmpy (two FMUs and the Python
master of examples/fmpy_building.py), to set beside `gsa fmu bench` (in process and through
gsa's own FMI host). Prints figures; asserts nothing. SI units.

    cargo run --release -- fmu build
    python examples/bench/fmpy_decay.py --duration 10
"""
import argparse
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..'))
import fmpy_building as ex  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument('--fmus', default=os.path.join(here, '..', '..', 'target', 'fmu-out'))
p.add_argument('--duration', type=float, default=10.0)
p.add_argument('--step', type=float, default=1e-3)
a = p.parse_args()

t0 = time.perf_counter()
# The steel strip of docs/model.md section 10 as a 1-storey building, released from 65 mm.
strip = ex.open_slave(os.path.join(a.fmus, 'ShearBuilding.fmu'), 'strip',
                      {'storeys': 1, 'm_1': 10.5, 'k_1': 142.0, 'damping_ratio': 0.001,
                       'initial_roof_displacement': 0.065})
absorber = ex.open_slave(os.path.join(a.fmus, 'GranularAbsorber.fmu'), 'absorber',
                         {'slice_length': 0.02})
t1 = time.perf_counter()
rows = ex.couple(strip, absorber, lambda t: 0.0, a.step, a.duration)
t2 = time.perf_counter()
n = absorber.getReal([absorber.vr['grain_count']])[0]
ex.close_slave(strip)
ex.close_slave(absorber)
print(f'fmpy: lab prototype free decay {a.duration} s, {int(n)} grains (20 mm slice): '
      f'{t2 - t0:.1f} s wall ({t1 - t0:.1f} s instantiation and settling, '
      f'{(t2 - t1) / len(rows) * 1e6:.0f} us per communication step); x at the end {rows[-1][1]:.6e} m')
