"""Hypervolume of the feasible designs found so far against passages spent, for the studies
compare.sh ran: one reference point for all (10 % of the spread beyond the worst feasible
value of each objective over both studies), the non-dominated set of every feasible design
each study has evaluated up to each round (for NSGA-II the union of its populations, which
holds every survivor), in as many objectives as the study has (exact, by slicing). Writes
OUT/hypervolume.csv and OUT/hypervolume.png; prints the final values."""

import csv
import glob
import json
import os
import sys

PASSAGES_PER_DESIGN = 2  # the bundled study's two load cases


def members(path):
    state = json.load(open(path))
    opt = state["optimizer"]
    pop = opt.get("population") or opt.get("archive") or []
    # Non-finite values are written as the strings "inf", "-inf", "nan" (lossless JSON).
    return state["evaluations"], [(tuple(float(x) for x in m["minimised"]), float(m["violation"])) for m in pop]


def front(points):
    pts = sorted(set(points))
    return [p for p in pts if not any(q != p and all(a <= b for a, b in zip(q, p)) for q in pts)]


def hypervolume(points, ref):
    """Exact hypervolume (minimisation) by slicing along the first objective."""
    pts = [p for p in front(points) if all(a < r for a, r in zip(p, ref))]
    if not pts:
        return 0.0
    if len(ref) == 1:
        return ref[0] - min(p[0] for p in pts)
    pts.sort()
    total = 0.0
    for i, p in enumerate(pts):
        upper = pts[i + 1][0] if i + 1 < len(pts) else ref[0]
        if upper > p[0]:
            total += (upper - p[0]) * hypervolume([q[1:] for q in pts[: i + 1]], ref[1:])
    return total


def reference(points):
    """10 % of the spread beyond the worst value of each objective (at least 0.1 % of it)."""
    ref = []
    for i in range(len(points[0])):
        lo, hi = min(p[i] for p in points), max(p[i] for p in points)
        ref.append(hi + 0.1 * max(hi - lo, abs(hi) * 1e-3))
    return ref


def feasible_points(path):
    """The feasible, finite designs of a checkpoint (minimisation form)."""
    return [p for p, v in members(path)[1] if v == 0.0 and all(x == x and abs(x) != float("inf") for x in p)]


def runs_of(out):
    """Per study of OUT (every OUT/<name>-rounds directory): (evaluations, feasible designs so far) per round."""
    names = sorted(os.path.basename(d)[: -len("-rounds")] for d in glob.glob(os.path.join(out, "*-rounds")))
    runs = {}
    for alg in names:
        files = sorted(glob.glob(os.path.join(out, alg + "-rounds", "*.json")), key=lambda p: int(os.path.basename(p)[:-5]))
        seen, series = [], []
        for f in files:
            ev, ms = members(f)
            seen.extend(p for p, v in ms if v == 0.0 and all(x == x and abs(x) != float("inf") for x in p))
            series.append((ev, list(seen)))
        runs[alg] = series
    return runs


def save_against_passages(fig, ax, ylabel, title, path):
    """Labels, grid and legend of a hypervolume-against-passages figure, written to path."""
    ax.set_xlabel("passages")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(out):
    # The studies run: every OUT/<name>-rounds directory (nsga2, parego, and nsga2-10x when
    # budget.sh ran NSGA-II with ten times the passages).
    LABELS = {"nsga2": "NSGA-II", "parego": "ParEGO", "nsga2-10x": "NSGA-II, 10× the passages"}
    runs = runs_of(out)
    every = [p for alg in runs for p in runs[alg][-1][1]]
    ref = reference(every)
    rows = []
    for alg, series in runs.items():
        for ev, pts in series:
            rows.append((alg, ev, ev * PASSAGES_PER_DESIGN, hypervolume(pts, ref)))
    with open(os.path.join(out, "hypervolume.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["algorithm", "designs", "passages", "hypervolume"])
        w.writerows(rows)
    for alg in runs:
        last = [r for r in rows if r[0] == alg][-1]
        print(f"{alg}: {last[1]} designs, {last[2]} passages, hypervolume {last[3]:.6g} (reference {ref})")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        for alg in runs:
            label = LABELS.get(alg, alg)
            r = [x for x in rows if x[0] == alg]
            ax.plot([x[2] for x in r], [x[3] for x in r], marker="o", label=label)
        save_against_passages(
            fig,
            ax,
            "hypervolume of the feasible designs found",
            "Bundled study (bridge-zone-optimise): equal passage budgets",
            os.path.join(out, "hypervolume.png"),
        )
    except ImportError:
        print("matplotlib not found: no figure")


if __name__ == "__main__":
    main(sys.argv[1])
