#!/usr/bin/env bash
# The budget comparison of issue #18 at full scale: the full study as bundled
# (examples/paper/full-study.toml: ParEGO on the screening model, its front and its smoothing
# path run on the full model) against plain NSGA-II on the full model given ten times the
# study's passages, NSGA-II run one round per invocation (--stop-after 1, --resume) so that
# every round's checkpoint is kept; then full_scale.py draws the hypervolume of each study's
# feasible full-model designs on one reference point against the passages spent.
#
# Resumable: run it again after a kill and both studies go on where they stopped.
# Cost of the full study: ≈ 45 min on 2 cores. NSGA-II: ≈ 8 600 passages of 18 000 steps,
# ≈ 10 h on 2 cores, ≈ 75 min on 16 (≈ 8.3 s of one core a passage).
#
# Usage, from the repository root after `cargo build --release -p btcs-cli`:
#   bench/parego/full-scale.sh [OUT]          (default OUT: target/bench-full-scale)
# Settings (environment): STUDY (the scenario), POPULATION (NSGA-II's, default 32), FACTOR
# (default 10), SET (extra `--set key=value` arguments for both studies), BTCS (the binary),
# PYTHON (a Python with matplotlib draws the figure). A smoke test of the whole chain in two
# minutes: STUDY=examples/paper/bridge-zone-optimise.toml POPULATION=8 FACTOR=1
# SET="--set optimise.generations=1" bench/parego/full-scale.sh target/full-scale-smoke
set -euo pipefail
here=$(dirname "$0")
out=${1:-target/bench-full-scale}
btcs=${BTCS:-target/release/btcs}
study=${STUDY:-examples/paper/full-study.toml}
population=${POPULATION:-32}
factor=${FACTOR:-10}
python=${PYTHON:-python3}
read -ra extra <<< "${SET:-}"
mkdir -p "$out"

# 1. The study as bundled (its search, front run again, smoothing path, final runs).
if [ ! -e "$out/study/results.json" ]; then
    resume=()
    [ -e "$out/study/checkpoint.json" ] && resume=(--resume)
    "$btcs" optimise "$study" --out "$out/study" -q "${resume[@]}" "${extra[@]}"
fi

# 2. NSGA-II's rounds for FACTOR times the study's passages.
rounds=$(python3 "$here/full_scale.py" rounds "$study" "$out/study" "$population" "$factor")
echo "study done; NSGA-II: $rounds rounds of $population designs"

# 3. Plain NSGA-II on the full model: the same scenario without screening and smoothing.
plain="$out/nsga2.toml"
awk '/^\[/ { skip = ($0 ~ /^\[optimise\.(screening|simplify)\]/) } !skip' "$study" > "$plain"
# SET first: the algorithm, its population and its rounds are this comparison's.
args=("${extra[@]}" --set optimise.algorithm=nsga2 --set optimise.population="$population"
      --set optimise.generations=$((rounds - 1)) --out "$out/nsga2" -q)
mkdir -p "$out/nsga2-rounds"
while [ ! -e "$out/nsga2/results.json" ]; do
    k=$(find "$out/nsga2-rounds" -name '*.json' | wc -l)
    resume=()
    [ -e "$out/nsga2/checkpoint.json" ] && resume=(--resume)
    "$btcs" optimise "$plain" "${args[@]}" "${resume[@]}" --stop-after 1
    cp "$out/nsga2/checkpoint.json" "$out/nsga2-rounds/$k.json"
done

# 4. The comparison.
"$python" "$here/full_scale.py" compare "$study" "$out" "$factor"
