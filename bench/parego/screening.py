"""Hypervolume of a screened study's front (its designs run again on the full model,
`screening.csv`) beside a ParEGO study on the full model, both on the reference point of the
budget comparison (budget.sh: ParEGO and NSGA-II with ten times the passages), so that the
values compare with BENCHMARKS.md's. Usage:

    python3 bench/parego/screening.py BUDGET_OUT SCREENED_DIR [FULL_DIR]

BUDGET_OUT is budget.sh's output (its *-rounds checkpoints); SCREENED_DIR a finished
`btcs optimise` with [optimise.screening]; FULL_DIR a finished study without it (its
checkpoint's archive). Prints one line per study."""

import csv
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from hypervolume import feasible_points, hypervolume, reference, runs_of  # noqa: E402


def screened_front(directory):
    """The full model's values (minimisation form) of the feasible designs run again."""
    rows = list(csv.DictReader(open(os.path.join(directory, "screening.csv"))))
    names = [k[: -len("_full")] for k in rows[0] if k.endswith("_full") and not k.startswith(("constraint_", "feasible_", "first_front"))]
    return [tuple(float(r[n + "_full"]) for n in names) for r in rows if r["feasible_full"] == "true"], len(rows)


def main(budget_out, screened, full=None):
    runs = runs_of(budget_out)
    ref = reference([p for alg in runs for p in runs[alg][-1][1]])
    for alg, series in runs.items():
        print(f"{alg}: {series[-1][0]} designs, hypervolume {hypervolume(series[-1][1], ref):.6g}")
    pts, n = screened_front(screened)
    print(f"screened: {n} designs run again on the full model, {len(pts)} feasible, hypervolume {hypervolume(pts, ref):.6g}")
    if full:
        pts = feasible_points(os.path.join(full, "checkpoint.json"))
        print(f"full: {len(pts)} feasible designs, hypervolume {hypervolume(pts, ref):.6g}")
    print(f"reference point {ref}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
