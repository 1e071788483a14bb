"""The lab strip in OpenSees (examples/opensees_frame.py's frame: PDelta beam-columns, gravity
applied first) for the Rust test that compares its first frequency with gsa's cantilever.
Prints `tip_mass carried gravity f1` (kg, kg, m/s^2, Hz) per line. SI units."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'examples'))
import opensees_frame as of  # noqa: E402

for tip, carried, g in [(4.570, 0.1, 9.80665), (2.0, 0.0, 9.80665), (7.0, 0.1, 9.80665), (4.570, 0.1, 0.0)]:
    of.TIP_MASS, of.G = tip, g
    f1, _ = of.build(0.065, carried)
    # OpenSees writes its own lines to stdout: ours stand on lines of their own.
    sys.stdout.write(f'\nstrip {tip} {carried} {g} {f1!r}\n')
    sys.stdout.flush()
