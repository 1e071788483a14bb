"""Runs the shipped SSP (ShearBuilding + GranularAbsorber) with fmpy's SSP simulator and prints
a JSON summary. usage: ssp_check.py SSP STOP STEP"""
import json
import sys
from types import SimpleNamespace

import numpy as np
from fmpy.ssp.simulation import simulate_ssp

ssp, stop, step = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
# fmpy applies only the parameter set it is given: a 6 mm slice keeps the run short.
params = SimpleNamespace(parameters=[SimpleNamespace(name='absorber.slice_length', value=0.006)])
r = simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=params,
                 input={'a_g': lambda t: 1.0 * np.sin(2 * np.pi * 1.2 * t)})
names = list(r.dtype.names)
out = {'rows': len(r), 'columns': names}
for n in names:
    out['max_abs ' + n] = float(np.max(np.abs(r[n])))
print(json.dumps(out))
