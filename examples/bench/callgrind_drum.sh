#!/usr/bin/env bash
# Instructions per DEM stage on the drum slice of `gsa bench`, counted by valgrind's callgrind:
# the same count for the same binary whatever else the machine does, so two builds can be
# compared on a shared machine whose wall times scatter. One thread, 200 timed steps of the
# settled 11 495-grain slice (read from STATE, written there by the first run, which settles).
# Prints, per binary: instructions in all, and inclusive in the pair, gather, rebuild and
# drift stages, each per timed grain-step.
# Usage: examples/bench/callgrind_drum.sh STATE GSA_BINARY [GSA_BINARY ...]
set -euo pipefail
state=$1
shift
command -v valgrind >/dev/null || { apt-get update -qq && apt-get install -y -qq valgrind; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Settle once, natively (minutes), so that the counted runs start from the same bed.
[ -e "$state" ] || "$1" bench --scales 1 --threads 1 --particle-steps 1e6 --state "$state" >/dev/null
grains=11495
steps=210 # 10 untimed and 200 timed; the counts below are over all 210
for bin in "$@"; do
  valgrind --tool=callgrind --callgrind-out-file="$work/cg" \
    "$bin" bench --scales 1 --threads 1 --particle-steps 2.3e6 --state "$state" >/dev/null 2>&1
  (cd "$work" && callgrind_annotate --inclusive=yes cg 2>/dev/null) | awk -v bin="$bin" -v per=$((grains * steps)) '
    function num(x) { gsub(",", "", x); return x + 0 }
    function keep(k, x) { if (num(x) > v[k]) v[k] = num(x) }
    /PROGRAM TOTALS/ { keep("total", $1) }
    /pair_stage::\{\{closure\}\} \[|pairs::pair_block_here \[/ { keep("pairs", $1) }
    /gather_stage::\{\{closure\}\} \[/ { keep("gather", $1) }
    /Dem<L>::rebuild \[/ { keep("rebuild", $1) }
    /Dem<L>::drift::\{\{closure\}\} \[/ { keep("drift", $1) }
    END {
      printf "%s: %.4g instructions; per grain-step: pairs %.0f, gather %.0f, rebuild %.0f, drift %.0f\n",
        bin, v["total"], v["pairs"] / per, v["gather"] / per, v["rebuild"] / per, v["drift"] / per
    }'
done
