"""Hypervolume of the feasible designs found so far against passages spent, for the studies
compare.sh ran: one reference point for all (10 % of the spread beyond the worst feasible
values of every study's first round), the non-dominated set of every design each study has
evaluated up to each round (for NSGA-II the union of its populations, which holds every
survivor). Writes OUT/hypervolume.csv and OUT/hypervolume.png; prints the final values."""

import csv
import glob
import json
import os
import sys

out = sys.argv[1]
PASSAGES_PER_DESIGN = 2  # the bundled study's two load cases


def members(path):
    state = json.load(open(path))
    opt = state["optimizer"]
    pop = opt.get("population") or opt.get("archive") or []
    # Non-finite values are written as the strings "inf", "-inf", "nan" (lossless JSON).
    return state["evaluations"], [(tuple(float(x) for x in m["minimised"]), float(m["violation"])) for m in pop]


def front(points):
    pts = sorted(set(points))
    kept = []
    for p in pts:
        if not any(all(q[i] <= p[i] for i in range(2)) and q != p for q in pts):
            kept.append(p)
    return kept


def hv2(points, ref):
    pts = sorted(p for p in front(points) if p[0] < ref[0] and p[1] < ref[1])
    area, last = 0.0, ref[1]
    for x, y in pts:
        if y < last:
            area += (ref[0] - x) * (last - y)
            last = y
    return area


runs = {}
for alg in ("nsga2", "parego"):
    files = sorted(glob.glob(os.path.join(out, alg + "-rounds", "*.json")), key=lambda p: int(os.path.basename(p)[:-5]))
    seen, series = [], []
    for f in files:
        ev, ms = members(f)
        seen.extend(p for p, v in ms if v == 0.0 and all(x == x and abs(x) != float("inf") for x in p))
        series.append((ev, list(seen)))
    runs[alg] = series
first = [p for alg in runs for p in runs[alg][0][1]]
ref = []
for i in range(2):
    lo, hi = min(p[i] for p in first), max(p[i] for p in first)
    ref.append(hi + 0.1 * max(hi - lo, abs(hi) * 1e-3))
rows = []
for alg, series in runs.items():
    for ev, pts in series:
        rows.append((alg, ev, ev * PASSAGES_PER_DESIGN, hv2(pts, ref)))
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
    for alg, label in (("nsga2", "NSGA-II"), ("parego", "ParEGO")):
        r = [x for x in rows if x[0] == alg]
        ax.plot([x[2] for x in r], [x[3] for x in r], marker="o", label=label)
    ax.set_xlabel("passages")
    ax.set_ylabel("hypervolume of the feasible designs found")
    ax.set_title("Bundled study (bridge-zone-optimise): equal passage budgets")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hypervolume.png"), dpi=110)
except ImportError:
    print("matplotlib not found: no figure")
