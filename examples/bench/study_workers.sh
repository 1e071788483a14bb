#!/usr/bin/env bash
# Wall time of a study run here (rayon across cases), on one `gsa worker` and on two, over
# zenoh on loopback, each from an empty cache; prints cases per minute and the speed-up of two
# workers over one. Workers run with THREADS threads each (default 1).
# Usage, from the repository root after `cargo build --release`:
#   bash examples/bench/study_workers.sh [study.toml]   (default examples/bench/study_bench.toml)
set -euo pipefail
GSA=${GSA:-target/release/gsa}
STUDY=${1:-examples/bench/study_bench.toml}
THREADS=${THREADS:-1}
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a - b }'; }
echo "study: $STUDY"
t0=$(now); "$GSA" study --config "$STUDY" --out "$tmp/local" --no-charts >/dev/null 2>&1; t1=$(now)
local_s=$(sub "$t1" "$t0")
echo "local (rayon across cases): ${local_s} s"
declare -A wall
for n in 1 2; do
  port=$((7600 + n + RANDOM % 300))
  z="$tmp/w$n.json5"
  echo "{ mode: \"peer\", scouting: { multicast: { enabled: false } }, connect: { endpoints: [\"tcp/127.0.0.1:$port\"] } }" > "$z"
  pids=()
  for k in $(seq "$n"); do
    RAYON_NUM_THREADS=$THREADS "$GSA" worker --id "bench$k" --prefix "gsa-bench/$port" --zenoh "$z" 2>"$tmp/w$n-$k.log" &
    pids+=($!)
  done
  t0=$(now)
  "$GSA" study --config "$STUDY" --out "$tmp/d$n" --no-charts --distributed \
    --prefix "gsa-bench/$port" --listen "tcp/127.0.0.1:$port" >/dev/null 2>&1
  t1=$(now)
  kill "${pids[@]}" 2>/dev/null || true
  wait "${pids[@]}" 2>/dev/null || true
  wall[$n]=$(sub "$t1" "$t0")
  cmp -s "$tmp/local/study.csv" "$tmp/d$n/study.csv" && same=yes || same=NO
  echo "$n worker(s), $THREADS thread(s) each: ${wall[$n]} s; table equal to the local one: $same"
done
echo "speed-up of 2 workers over 1: $(awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN { printf "%.2f", a / b }')"
echo "cores on this machine: $(nproc)"
