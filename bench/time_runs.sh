#!/usr/bin/env bash
# Times whole `btcs simulate` runs of the given scenarios with one or more btcs binaries,
# alternating the binaries, one process at a time (one core each), and prints wall seconds
# and the solver statistics from summary.json. Used for BENCHMARKS.md's before/after rows:
#
#   bench/time_runs.sh "old=/path/to/old/btcs new=target/release/btcs" 3 \
#       examples/train/crh-bridge-400.toml examples/benchmarks/car-linear-track.toml
set -euo pipefail
binaries=$1; repeats=$2; shift 2
out=$(mktemp -d)
for scenario in "$@"; do
  for r in $(seq "$repeats"); do
    for pair in $binaries; do
      name=${pair%%=*}; bin=${pair#*=}
      start=$(date +%s.%N)
      "$bin" simulate "$scenario" --out "$out/$name" -q > /dev/null
      end=$(date +%s.%N)
      stats=$(python3 -c "
import json; r = json.load(open('$out/$name/summary.json'))['run']
print(f\"{r['iterations']/r['steps']:.2f} solves/step, {r.get('active_points', 0):.1f} points\")")
      printf '%s\t%s\trun %d\t%.2f s\t%s\n' "$(basename "$scenario")" "$name" "$r" "$(echo "$end - $start" | bc)" "$stats"
    done
  done
done
rm -rf "$out"
