#!/usr/bin/env bash
# Side-by-side benchmark: the drum slice of `gsa bench` in LIGGGHTS and in gsa.
# Drum: inner radius 37.5 mm, 20 mm slice periodic along the axis, 20 % fill, k_n 600 N/m,
# k_t 2/7 k_n, mu 0.7, density 2645 kg/m^3, dt 5e-6 s, spinning at 20 rad/s.
# Differences kept small but stated: LIGGGHTS gets equal 1.2 mm grains on a cubic lattice and
# a per-mass damping constant (hooke/stiffness), gsa 1.0-1.4 mm grains and restitution 0.75.
# Both settle first, spin up, then time STEPS steps. LIGGGHTS runs on 1 and on 2 MPI ranks
# (the slice cut in two along x), gsa on 1 and 2 threads, all in this one run; prints
# particle-steps per second of each and the ratios gsa / LIGGGHTS.
# Usage: examples/bench/liggghts_drum.sh [STEPS] [GSA_STATE_FILE]
#   (installs liggghts and mpirun with apt-get if missing; GSA_STATE_FILE is `gsa bench
#   --state`'s file: read when it exists, so gsa skips its settling, written otherwise)
set -euo pipefail
STEPS=${1:-4000}
STATE=${2:-}
here=$(cd "$(dirname "$0")/../.." && pwd)
command -v liggghts >/dev/null && command -v mpirun >/dev/null ||
    { apt-get update -qq && apt-get install -y -qq liggghts openmpi-bin; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# Open cylinder of radius 37.5 mm as an STL mesh (the rotating wall).
python3 - <<'PY'
import math
n, r, z0, z1 = 120, 0.0375, -0.002, 0.022
with open("drum.stl", "w") as f:
    f.write("solid drum\n")
    for i in range(n):
        a0, a1 = 2*math.pi*i/n, 2*math.pi*(i+1)/n
        p = [(r*math.cos(a0), r*math.sin(a0)), (r*math.cos(a1), r*math.sin(a1))]
        for tri in [((p[0], z0), (p[1], z0), (p[1], z1)), ((p[0], z0), (p[1], z1), (p[0], z1))]:
            am = 0.5*(a0+a1)
            f.write(f"facet normal {-math.cos(am)} {-math.sin(am)} 0\n outer loop\n")
            for (x, y), z in tri:
                f.write(f"  vertex {x} {y} {z}\n")
            f.write(" endloop\nendfacet\n")
    f.write("endsolid drum\n")
PY
# Particle count for 20 % fill at bulk density 1600 kg/m^3 is about 11 500 grains of the
# 1.0-1.4 mm mix; cubic lattice of 1.42 mm spacing in the lower part gives a similar count.
cat > in.drum <<LIG
atom_style granular
processors \${px} 1 1
atom_modify map array
boundary f f p
newton off
communicate single vel yes
units si
region domain block -0.038 0.038 -0.038 0.038 0.0 0.02 units box
create_box 1 domain
neighbor 0.00028 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 1 600.0
fix m2 all property/global kt peratomtypepair 1 171.43
fix m3 all property/global gamman peratomtypepair 1 2000.0
fix m4 all property/global gammat peratomtypepair 1 2000.0
fix m5 all property/global coefficientFriction peratomtypepair 1 0.7
pair_style gran model hooke/stiffness tangential history
pair_coeff * *
timestep 5e-6
fix gravi all gravity 9.81 vector 0.0 -1.0 0.0
fix cad all mesh/surface file drum.stl type 1
fix wall all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 meshes cad
region bottom cylinder z 0.0 0.0 0.0366 0.0 0.02 units box
lattice sc 0.00142
region low block -0.038 0.038 -0.038 -0.0075 0.0 0.02 units box
region fillr intersect 2 bottom low
create_atoms 1 region fillr
set group all diameter 0.0012 density 2645
fix integr all nve/sphere
thermo 5000
run 30000
fix spin all move/mesh mesh cad rotate origin 0. 0. 0. axis 0. 0. 1. period 0.3141592653589793
run 4000
run ${STEPS}
LIG
# One process, then two ranks (the slice cut at x = 0: the bed lies across it).
lig=()
for np in 1 2; do
    mpirun --allow-run-as-root --oversubscribe -np $np liggghts -var px $np -in in.drum > log$np.txt
    loop=$(grep "Loop time" log$np.txt | tail -1)
    lt=$(echo "$loop" | awk '{print $4}')
    atoms=$(echo "$loop" | sed -E 's/.* with ([0-9]+) atoms.*/\1/')
    lig+=("$(python3 -c "print(f'{$atoms * $STEPS / $lt:.4e}')")")
done
cd "$here"
state_arg=()
[ -n "$STATE" ] && state_arg=(--state "$STATE")
gsa=($(cargo run --release --quiet -- bench --scales 1 --threads 1,2 --json "${state_arg[@]}" 2>/dev/null |
    python3 -c "
import json, sys
s = json.load(sys.stdin)
print(s['base_particles'], *(f\"{c['particle_steps_per_s']:.4e}\" for c in s['cases']))"))
echo "LIGGGHTS 3.8: $atoms grains; 1 rank ${lig[0]}, 2 ranks ${lig[1]} particle-steps/s (speed-up $(python3 -c "print(f'{${lig[1]}/${lig[0]}:.2f}')"))"
echo "gsa: ${gsa[0]} grains; 1 thread ${gsa[1]}, 2 threads ${gsa[2]} particle-steps/s (speed-up $(python3 -c "print(f'{${gsa[2]}/${gsa[1]}:.2f}')"))"
python3 -c "print(f'gsa / LIGGGHTS: 1 thread / 1 rank {${gsa[1]}/${lig[0]}:.2f}, 2 threads / 2 ranks {${gsa[2]}/${lig[1]}:.2f}')"
