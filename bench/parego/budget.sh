#!/usr/bin/env bash
# The budget comparison of issue #18: ParEGO at the bundled study's 352 passages against
# NSGA-II given ten times as many (3 520 passages: 16 × 110 rounds), every round's checkpoint
# kept, then the hypervolume of each study's feasible designs on one reference point. Usage,
# from the repository root after `cargo build --release -p btcs-cli`:
# bench/parego/budget.sh [OUT]   (about 20 minutes on 2 cores)
set -euo pipefail
RUNS="parego parego 9;nsga2-10x nsga2 109" exec "$(dirname "$0")/compare.sh" "${1:-target/bench-parego-budget}"
