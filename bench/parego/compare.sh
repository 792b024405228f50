#!/usr/bin/env bash
# ParEGO against NSGA-II on the bundled study at equal passage budgets: each study is run one
# round per invocation (--stop-after 1, --resume) so that every round's checkpoint is kept;
# hypervolume.py then draws the hypervolume of the feasible designs found so far against the
# passages spent, both on one reference point. Usage (from the repository root, after
# `cargo build --release -p btcs-cli`): bench/parego/compare.sh [OUT]   (about 4 minutes on 2 cores;
# PYTHON=a Python with matplotlib draws the figure). RUNS="NAME ALGORITHM GENERATIONS;…" replaces
# the two studies (budget.sh uses it).
set -euo pipefail
out=${1:-target/bench-parego}
btcs=target/release/btcs
study=examples/paper/bridge-zone-optimise.toml
mkdir -p "$out"
# 176 designs each: NSGA-II 16 × 11 rounds; ParEGO 32 + 16 × 9.
IFS=';' read -ra runs <<< "${RUNS:-nsga2 nsga2 10;parego parego 9}"
for run in "${runs[@]}"; do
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
