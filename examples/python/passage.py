"""One passage of the bundled study's initial design, from Python: the four wheels' contact
forces of car 2 against time, with R_min's limit, and the constraints' verdicts.

    pip install ./python matplotlib
    python examples/python/passage.py [--out passage.png]

Run from the repository root (the scenario path is relative to it).
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files, no window: works on a cluster node too
import matplotlib.pyplot as plt

import btcs

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", default="examples/paper/bridge-zone-optimise.toml")
parser.add_argument("--out", default="passage.png", help="figure file")
args = parser.parse_args()

run = btcs.simulate(args.scenario)
h = run.histories  # pandas DataFrame: t (s) and one column per probe, SI units (run.units)

fig, ax = plt.subplots(figsize=(8, 4))
for wheel in range(1, 5):
    name = f"car2.wheel{wheel}.contact"
    ax.plot(h["t"], h[name] / 1e3, lw=0.8, label=f"wheel {wheel}")
limit = run.constraints["R_min"].limit
ax.axhline(limit / 1e3, color="k", ls="--", lw=0.8, label=f"R_min limit {limit / 1e3:.3f} kN")
if "passage" in run.layout:  # the window the criteria read: the train inside the zone
    t0, t1 = run.layout["passage"]
    ax.axvspan(t0, t1, color="0.9", zorder=0, label="passage window")
ax.set_xlabel("t, s")
ax.set_ylabel(f"contact force, k{run.units['car2.wheel1.contact']}")
ax.set_title(run.summary["title"], fontsize=9)
ax.legend(fontsize=7, ncol=3)
fig.tight_layout()
fig.savefig(args.out, dpi=150)

for name, c in run.constraints.items():
    verdict = "pass" if c.passed else "FAIL"
    op = "≥" if c.kind == "lower" else "≤"
    print(f"{name}: {c.value:.6g} {c.unit} {op} {c.limit:.6g}  {verdict} (margin {c.margin:.4g})")
print(f"figure → {args.out}")
