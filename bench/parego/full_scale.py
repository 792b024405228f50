"""The full-scale budget comparison of issue #18 (full-scale.sh): the study as bundled against
plain NSGA-II on the full model given FACTOR times its passages.

    python3 full_scale.py rounds STUDY STUDY_OUT POPULATION FACTOR
        prints the NSGA-II rounds (of POPULATION designs) that reach FACTOR times the study's
        passages;
    python3 full_scale.py compare STUDY OUT FACTOR
        writes OUT/full-scale.csv (hypervolume against passages), OUT/full-scale.png (the same
        as a figure) and OUT/full-scale-fronts.png (both studies' designs), and prints the
        verdict.

The study's passages are those of its search and of every design it ran again on the full model
(`after-search.json`: the screened front and the smoothing path); the final runs (initial and
compromise of every case), the same for both studies, are not counted. A passage of the
screening model counts as one passage, although it costs about 0.6 of a full one
(BENCHMARKS.md): NSGA-II gets more than FACTOR times the study's cost, never less.

The study's designs compared are those evaluated on the full model (`screening.csv`'s feasible
`_full` values and `simplify.csv`'s accepted designs; for a study without screening, its
checkpoint's members); NSGA-II's are every feasible member of its populations up to each
round. Hypervolume is exact, on one reference point for both (hypervolume.py: 10 % of the
spread beyond the worst feasible value of each objective over both), every objective minimised
(d23 and the bed-load σ of the full study). `compare` also prints the ratio of the two
hypervolumes on points near the joint front, to show how much the verdict owes to the point."""

import csv
import glob
import json
import math
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(__file__))
from hypervolume import feasible_points, front, hypervolume, members, reference, save_against_passages  # noqa: E402


def passages_per_design(scenario):
    """(full model, screening model) passages of one design: the load cases' realisations."""
    opt = scenario.get("optimise", {})
    cases = opt.get("cases") or [{}]
    full = sum(int(c.get("realisations", 1)) for c in cases)
    screening = opt.get("screening")
    if screening is None:
        return full, full
    limit = int(screening.get("realisations", 1 << 30))
    return full, sum(min(int(c.get("realisations", 1)), limit) for c in cases)


def study_passages(study, out):
    """Passages the study spent on its search and on the designs it ran again."""
    scenario = tomllib.load(open(study, "rb"))
    full, cheap = passages_per_design(scenario)
    searched = json.load(open(os.path.join(out, "checkpoint.json")))["evaluations"]
    again = 0
    path = os.path.join(out, "after-search.json")
    if os.path.exists(path):
        again = len(json.load(open(path))["entries"])
    return searched * cheap + again * full, full


def finite(p):
    return all(x == x and abs(x) != float("inf") for x in p)


def study_points(out):
    """The study's feasible designs on the full model (minimisation form)."""
    path = os.path.join(out, "screening.csv")
    if not os.path.exists(path):
        return feasible_points(os.path.join(out, "checkpoint.json"))
    rows = list(csv.DictReader(open(path)))
    names = [
        k[: -len("_full")]
        for k in rows[0]
        if k.endswith("_full") and not k.startswith(("constraint_", "feasible_", "first_front"))
    ]
    pts = [tuple(float(r[n + "_full"]) for n in names) for r in rows if r["feasible_full"] == "true"]
    path = os.path.join(out, "simplify.csv")
    if os.path.exists(path):
        for r in csv.DictReader(open(path)):
            if r["accepted"] == "true" and float(r["violation"]) == 0.0:
                pts.append(tuple(float(r[n]) for n in names))
    return [p for p in pts if finite(p)]


def nsga2_series(out):
    """(designs, feasible designs so far) after each kept round of NSGA-II."""
    files = sorted(glob.glob(os.path.join(out, "nsga2-rounds", "*.json")), key=lambda p: int(os.path.basename(p)[:-5]))
    seen, series = [], []
    for f in files:
        ev, ms = members(f)
        seen.extend(p for p, v in ms if v == 0.0 and finite(p))
        series.append((ev, list(seen)))
    return series


def compare(study, out, factor):
    spent, per_design = study_passages(study, os.path.join(out, "study"))
    ours = study_points(os.path.join(out, "study"))
    series = nsga2_series(out)
    if not ours or not series:
        sys.exit("nothing to compare yet: the study or NSGA-II has no feasible design")
    ref = reference(ours + series[-1][1])
    hv_ours = hypervolume(ours, ref)
    rows = [("study", spent, hv_ours)] + [("nsga2", ev * per_design, hypervolume(pts, ref)) for ev, pts in series]
    with open(os.path.join(out, "full-scale.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["study", "passages", "hypervolume"])
        w.writerows(rows)
    budget = factor * spent
    reached = [r for r in rows[1:] if r[1] >= budget]
    at_budget = reached[0] if reached else rows[-1]
    print(f"study: {spent} passages, {len(ours)} feasible full-model designs, hypervolume {hv_ours:.6g}")
    print(f"NSGA-II: {rows[-1][1]} passages, hypervolume {rows[-1][2]:.6g}; at {at_budget[1]} passages {at_budget[2]:.6g}")
    if not reached:
        print(f"NSGA-II has not reached {factor:g} × {spent} = {budget} passages yet: no verdict")
    else:
        verdict = "at least as good as" if hv_ours >= at_budget[2] else "worse than"
        print(f"the study's front is {verdict} NSGA-II's with {factor:g}× its passages ({hv_ours / at_budget[2]:.3f}×)")
    print(f"reference point {ref}")
    # The verdict is on the point fixed before the run (hypervolume.py's convention). Where
    # neither study's designs dominate the other's, the ratio depends on that point: a point
    # near the joint front weighs the objective each study is better at differently.
    seen = series[-1][1]
    joint = front(ours + seen)
    lo = [min(p[k] for p in joint) for k in range(len(ref))]
    hi = [max(p[k] for p in joint) for k in range(len(ref))]
    for f in (0.1, 0.5, 1.0, 2.0):
        r = [h + f * (h - l) for l, h in zip(lo, hi)]
        ratio = hypervolume(ours, r) / max(hypervolume(seen, r), 1e-300)
        print(f"  on the joint front's worst values + {f:.0%} of its spread: the study's / NSGA-II's {ratio:.3f}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot([r[1] for r in rows[1:]], [r[2] for r in rows[1:]], marker="o", label="NSGA-II, full model")
        ax.plot([spent], [hv_ours], marker="*", markersize=14, linestyle="none", label="the study (ParEGO, screened)")
        ax.axvline(budget, color="grey", linestyle=":", label=f"{factor:g}× the study's passages")
        save_against_passages(
            fig,
            ax,
            "hypervolume of the feasible full-model designs",
            os.path.basename(study),
            os.path.join(out, "full-scale.png"),
        )
        # The designs themselves: what NSGA-II's extra hypervolume is made of.
        fig, ax = plt.subplots(figsize=(7, 4.5))
        nsga_front = front(seen)
        ax.scatter([p[0] for p in seen], [p[1] for p in seen], s=6, color="C0", alpha=0.25,
                   label=f"NSGA-II, every feasible design ({rows[-1][1]} passages)")
        ax.plot([p[0] for p in nsga_front], [p[1] for p in nsga_front], color="C0", marker="o",
                markersize=3, drawstyle="steps-post", label="NSGA-II's front")
        ax.scatter([p[0] for p in ours], [p[1] for p in ours], marker="*", s=120, color="C1",
                   zorder=3, label=f"the study's full-model designs ({spent} passages)")
        ax.plot([ref[0]], [ref[1]], marker="x", color="grey", linestyle="none", label="reference point")
        ax.set_xlabel("d23 (minimised)")
        ax.set_ylabel("bed-load σ under car 2 [N] (minimised)")
        ax.set_title(os.path.basename(study))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "full-scale-fronts.png"), dpi=110)
    except ImportError:
        print("matplotlib not found: no figure")


def main(args):
    if args[0] == "rounds":
        study, out, population, factor = args[1], args[2], int(args[3]), float(args[4])
        spent, per_design = study_passages(study, out)
        print(max(1, math.ceil(factor * spent / (population * per_design))))
    elif args[0] == "compare":
        compare(args[1], args[2], float(args[3]))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
