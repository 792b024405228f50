#!/usr/bin/env bash
# The budget comparison of issue #18: ParEGO at the bundled study's 352 passages against
# NSGA-II given ten times as many (3 520 passages: 16 × 110 rounds), every round's checkpoint
# kept, then the hypervolume of each study's feasible designs on one reference point
# (hypervolume.py). Usage, from the repository root after `cargo build --release -p btcs-cli`:
# bench/parego/budget.sh [OUT]   (about 20 minutes on 2 cores)
set -euo pipefail
out=${1:-target/bench-parego-budget}
btcs=target/release/btcs
study=examples/paper/bridge-zone-optimise.toml
mkdir -p "$out"
for run in "parego parego 9" "nsga2-10x nsga2 109"; do
    set -- $run
    dir="$out/$1"
    rm -rf "$dir" "$dir-rounds"
    mkdir -p "$dir-rounds"
    start=$(date +%s.%N)
    args=(--set optimise.algorithm="$2" --set optimise.generations="$3" --out "$dir" -q)
    "$btcs" optimise "$study" "${args[@]}" --stop-after 1
    k=0
    cp "$dir/checkpoint.json" "$dir-rounds/$k.json"
    while [ ! -e "$dir/results.json" ]; do
        "$btcs" optimise "$study" "${args[@]}" --resume --stop-after 1
        k=$((k + 1))
        cp "$dir/checkpoint.json" "$dir-rounds/$k.json"
    done
    echo "$1: $(python3 -c "print(round($(date +%s.%N) - $start, 1))") s with the final runs"
done
"${PYTHON:-python3}" "$(dirname "$0")/hypervolume.py" "$out"
