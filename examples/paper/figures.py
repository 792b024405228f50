#!/usr/bin/env python3
"""The reference paper's (Poliakov) figures 3-12 and its results table, from a finished
`btcs optimise examples/paper/full-study.toml --out DIR`.

    python3 examples/paper/figures.py DIR docs/figures/paper

writes fig03.png ... fig12.png into the second directory and prints the side-by-side table
(markdown) that VALIDATION.md holds. Needs numpy and matplotlib. Every number comes from the
study's own files: cases/<case>/{initial,compromise}/{summary.json,histories.csv},
history.csv, compromise.csv, simplest.csv.
"""
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

R_LIM = 23_814.0
# Car 2's wheels behind the train's leading wheel, m: cars 25 m apart, bogies 17.375 m,
# axles 2.5 m (the library's `perspective` and `crh` trains alike).
CAR2_OFFSETS = [25.0, 27.5, 42.375, 44.875]
# Set from the study's scenario as run (`input/scenario-as-run.json`) by `load_layout`.
SPEED = math.nan
CAR2_X0 = []


def load_layout(out: Path):
    """Speed and car 2's wheel positions at t = 0, as the study ran."""
    global SPEED, CAR2_X0
    s = json.load(open(out / "input" / "scenario-as-run.json"))
    SPEED = s["speed"]
    CAR2_X0 = [s["train"]["start"] - o for o in CAR2_OFFSETS]


def histories(run: Path):
    with open(run / "histories.csv") as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(run / "histories.csv", delimiter=",", skiprows=1)
    return {n: data[:, i] for i, n in enumerate(names)}


def summary(run: Path):
    return json.load(open(run / "summary.json"))


def value(s, name):
    return s["criteria"][name]["value"]


def in_window(h, s, j):
    """The samples car 2's bed-load criteria read of wheel j (0-based): its own time in the zone
    (`channel_windows`, window = "each-in-zone"), else the criterion's window."""
    c = s["criteria"]["car2.bed-load.std"]
    w = c.get("channel_windows", {}).get(f"car2.wheel{j + 1}.bed-load", c.get("window"))
    t = h["t"]
    return (t >= w[0]) & (t <= w[1])


def wheel_plot(ax, h, s, title):
    for j in range(4):
        m = in_window(h, s, j)
        x = CAR2_X0[j] + SPEED * h["t"][m]
        ax.plot(x, h[f"car2.wheel{j + 1}.contact"][m] / 1e3, lw=0.7, label=f"wheel {j + 1}")
    ax.axhline(R_LIM / 1e3, color="k", ls="--", lw=0.8, label="R_lim = 23.814 kN")
    ax.set_xlabel("wheel position x, m")
    ax.set_ylabel("contact force, kN")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, ncol=5, loc="lower center")


def bed_plot(ax, h, s, title):
    for j in range(4):
        m = in_window(h, s, j)
        x = CAR2_X0[j] + SPEED * h["t"][m]
        ax.plot(x, h[f"car2.wheel{j + 1}.bed-load"][m] / 1e3, lw=0.6)
    mean, std, mx = (value(s, f"car2.bed-load.{k}") / 1e3 for k in ("mean", "std", "max"))
    ax.axhline(mean, color="k", lw=0.8)
    ax.set_title(f"{title}\nmean {mean:.2f} kN, σ {std:.2f} kN, max {mx:.2f} kN", fontsize=9)
    ax.set_xlabel("wheel position x, m")
    ax.set_ylabel("rail-bed load under car 2, kN")


def function_rows(path: Path):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["function"], []).append((float(r["x"]), float(r["value"])))
    return rows


def compromise_rows(out: Path):
    rows = {}
    for name in ("gamma", "delta", "alpha"):
        p = out / f"compromise-{name}.csv"
        if p.exists():
            with open(p) as f:
                # `x,value` rows, as `--set gamma=FILE` reads them (a header, if any, skipped).
                rows[name] = [(float(r[0]), float(r[1])) for r in csv.reader(f) if r and r[0][0].isdigit()]
    return rows


def total_variation(points):
    v = [p[1] for p in points]
    return sum(abs(b - a) for a, b in zip(v, v[1:]))


def gamma_plot(ax, points, title, behind=None):
    if behind is not None:
        # The compromise, faint, behind the design it was smoothed from.
        bx, bv = zip(*behind)
        ax.plot(bx, bv, "o-", ms=2, color="0.75", lw=0.8, label="compromise")
    x, v = zip(*points)
    ax.plot(x, v, "o-", ms=3, label="this design" if behind is not None else None)
    if behind is not None:
        ax.legend(fontsize=7, loc="upper right")
    ax.axhline(1.0, color="0.6", lw=0.6)
    for edge in (250.0, 282.0, 314.0, 346.0):
        ax.axvline(edge, color="0.8", lw=0.6)
    ax.set_xlabel("x, m")
    ax.set_ylabel("γ(x)")
    ax.set_title(f"{title} (total variation {total_variation(points):.2f})", fontsize=9)


def wilson(k, n, z=1.959964):
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def table(out: Path):
    cases = sorted(p.name for p in (out / "cases").iterdir())
    trains = sorted({c.split(".r")[0] for c in cases})
    lines = [
        "| train | design | R_min kN (worst of k) | d23 N²s/m (worst) | bed load mean kN | σ kN | max kN | W_max m/s² (worst) | P(violation) [95 % Wilson] |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for train in trains:
        runs = [c for c in cases if c.split(".r")[0] == train]
        for design in ("initial", "compromise"):
            ss = [summary(out / "cases" / c / design) for c in runs]
            r = [value(s, "R_min") for s in ss]
            w = [value(s, "W_max") for s in ss]
            d = [value(s, "d23") for s in ss]
            mean = [value(s, "car2.bed-load.mean") for s in ss]
            std = [value(s, "car2.bed-load.std") for s in ss]
            mx = [value(s, "car2.bed-load.max") for s in ss]
            bad = sum(1 for s in ss if not s["feasible"])
            lo, hi = wilson(bad, len(ss))
            lines.append(
                f"| {train} | {design} | {min(r) / 1e3:.2f} | {max(d):.4g} | {np.mean(mean) / 1e3:.2f} | "
                f"{np.mean(std) / 1e3:.2f} | {max(mx) / 1e3:.2f} | {max(w):.3f} | "
                f"{bad}/{len(ss)} [{lo:.2f}, {hi:.2f}] |"
            )
    return "\n".join(lines)


def main():
    out, figs = Path(sys.argv[1]), Path(sys.argv[2])
    figs.mkdir(parents=True, exist_ok=True)
    load_layout(out)
    case = out / "cases" / "perspective.r1"
    hi, hc = histories(case / "initial"), histories(case / "compromise")
    si, sc = summary(case / "initial"), summary(case / "compromise")

    # Fig. 3: one wheel before and after: the wheel of car 2 with the least force before.
    j = min(range(4), key=lambda k: hi[f"car2.wheel{k + 1}.contact"][in_window(hi, si, k)].min())
    fig, ax = plt.subplots(figsize=(7, 3))
    for h, s, label in ((hi, si, "initial design"), (hc, sc, "compromise")):
        m = in_window(h, s, j)
        ax.plot(CAR2_X0[j] + SPEED * h["t"][m], h[f"car2.wheel{j + 1}.contact"][m] / 1e3, lw=0.7, label=label)
    ax.axhline(R_LIM / 1e3, color="k", ls="--", lw=0.8, label="R_lim")
    ax.set_xlabel("wheel position x, m")
    ax.set_ylabel("contact force, kN")
    ax.set_title(f"Fig. 3: car 2, wheel {j + 1}, perspective train, realisation 1", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(figs / "fig03.png", dpi=120)

    for name, h, s, label in (("fig04", hi, si, "before"), ("fig05", hc, sc, "after")):
        fig, ax = plt.subplots(figsize=(7, 3))
        wheel_plot(ax, h, s, f"Fig. {name[-1]}: the four wheels of car 2 {label} optimisation (perspective, r1)")
        fig.tight_layout()
        fig.savefig(figs / f"{name}.png", dpi=120)

    # Fig. 6: the search's history of D (d23, best feasible or, before one, none) and R_min.
    with open(out / "history.csv") as f:
        rows = list(csv.DictReader(f))
    ev = [int(r["evaluations"]) for r in rows]
    d = [float(r["best_d23"]) if r["best_d23"] else math.nan for r in rows]
    rmin = [float(r["leader_R_min"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(ev, np.array(rmin) / 1e3, "o-", label="R_min of the leading design, kN")
    ax.axhline(R_LIM / 1e3, color="k", ls="--", lw=0.8)
    ax.set_xlabel("designs evaluated")
    ax.set_ylabel("R_min, kN")
    ax2 = ax.twinx()
    ax2.plot(ev, d, "s-", color="C1", label="best feasible d23")
    ax2.set_ylabel("d23, N² s/m")
    # A screened study's history is the search on its cheaper model (`screening.csv`).
    cheap = " (the search, on the screening model)" if (out / "screening.csv").exists() else ""
    ax.set_title(f"Fig. 6: R_min and the criterion D (d23) over the search{cheap}", fontsize=9)
    handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(handles, [h.get_label() for h in handles], fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(figs / "fig06.png", dpi=120)

    crh = out / "cases" / "crh.r1"
    for name, run, label in (
        ("fig07", case / "initial", "Fig. 7: perspective train, before"),
        ("fig08", case / "compromise", "Fig. 8: perspective train, after"),
        ("fig09", crh / "compromise", "Fig. 9: CRH-type train on the same design"),
    ):
        fig, ax = plt.subplots(figsize=(7, 3))
        bed_plot(ax, histories(run), summary(run), label)
        fig.tight_layout()
        fig.savefig(figs / f"{name}.png", dpi=120)

    functions = compromise_rows(out)
    simplest = function_rows(out / "simplest.csv")
    for name, points, label, behind in (
        ("fig10", functions["gamma"], "Fig. 10: γ(x) of the compromise", None),
        ("fig11", simplest["gamma"], "Fig. 11: γ(x) of the simplest design within 2 %", functions["gamma"]),
    ):
        fig, ax = plt.subplots(figsize=(7, 2.8))
        gamma_plot(ax, points, label, behind)
        fig.tight_layout()
        fig.savefig(figs / f"{name}.png", dpi=120)

    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for ax, (key, label) in zip(axes, (("gamma", "γ(x)"), ("delta", "δ(x), m"), ("alpha", "α(x)"))):
        if key == "alpha":
            x, v = zip(*functions[key])
            edges = list(x) + [346.0]
            for k, val in enumerate(v):
                ax.plot([edges[k], edges[k + 1]], [val, val], "C0-")
            ax.axhline(1.0, color="0.6", lw=0.6)
        else:
            x, v = zip(*functions[key])
            ax.plot(x, v, "o-", ms=3)
        ax.set_ylabel(label)
    axes[0].set_title("Fig. 12: the three controlling functions of the compromise", fontsize=9)
    axes[-1].set_xlabel("x, m")
    fig.tight_layout()
    fig.savefig(figs / "fig12.png", dpi=120)

    print(table(out))
    print()
    print("realisation 1, perspective: R_min", value(si, "R_min"), "->", value(sc, "R_min"))


if __name__ == "__main__":
    main()
