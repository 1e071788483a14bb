#!/usr/bin/env bash
# Every throughput figure of issue 13 in one run on this machine, each beside its target:
#   1. settling the bench's 11 495-grain drum slice (wall s; target <= 5 s);
#   2. LIGGGHTS 3.8 and gsa on that slice, 1 and 2 ranks / threads (examples/bench/liggghts_drum.sh;
#      targets >= 16e6 particle-steps/s on 1 thread, >= 30e6 on 2, speed-up >= 1.8, >= 4x LIGGGHTS);
#   3. 1x, 10x, 100x the slice on 1 and 2 threads with the heap per grain and the peak memory
#      (targets >= 25e6 on 2 threads at 1.15 M grains, <= 700 B/grain);
#   4. the prototype's 10 s free decay with the whole 200 mm container, no slice
#      (examples/lab_cantilever_7g.toml; target <= 60 s wall);
#   5. `gsa study --config examples/study_fill_level.toml` (six cases; target <= 5 min wall).
# Units: particle-steps per second, seconds, bytes. Takes about an hour on 2 cores.
# Usage: examples/bench/targets.sh [WORK_DIR]   (WORK_DIR keeps the bench state and the outputs)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$here"
cargo build --release --quiet
gsa=${CARGO_TARGET_DIR:-$here/target}/release/gsa
echo "gsa $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(nproc) cores, $(date -u +%FT%TZ); work in $work"
state=$work/bench_state.bin
rm -f "$state"

echo "== 1. settling the slice (target <= 5 s)"
"$gsa" bench --scales 1 --threads 2 --particle-steps 2e6 --state "$state" 2>&1 | grep -E "settled|grains"

echo "== 2. beside LIGGGHTS (targets 16e6 / 30e6 particle-steps/s, speed-up 1.8, 4x LIGGGHTS on 2)"
bash examples/bench/liggghts_drum.sh 4000 "$state"

echo "== 3. scale and heap (targets 25e6 at 1.15 M grains on 2 threads, 700 B/grain)"
/usr/bin/time -f "peak resident memory %M kB, wall %e s" \
    "$gsa" bench --scales 1,10,100 --threads 1,2 --particle-steps 3e7 --state "$state" 2>&1 |
    grep -vE "^\s*$"

echo "== 4. the 10 s whole-container decay (target <= 60 s)"
grep -v "slice_length_m" examples/lab_cantilever_7g.toml |
    sed -E 's/^duration_s = .*/duration_s = 10.0/' > "$work/decay_whole.toml"
/usr/bin/time -f "wall %e s" "$gsa" decay --threads 2 --config "$work/decay_whole.toml" 2>&1 | tail -6

echo "== 5. the six-case fill study (target <= 5 min)"
rm -rf "$work/study"
/usr/bin/time -f "wall %e s" "$gsa" study --config examples/study_fill_level.toml --out "$work/study" 2>&1 | tail -4
