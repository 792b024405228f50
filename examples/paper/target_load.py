#!/usr/bin/env python3
"""What the choice of Q does to the full study's d23 (VALIDATION.md, "The full study").

d23 = ∫∫ (U − Q)² dx dt is a quadratic in the constant Q:

    d(Q) = A − 2 Q S + Q² B,   A = d21 = ∫∫ U²,  S = ∫∫ U,  B = ∫∫ 1 = L T,

so three values — Q = 0 (d21), the study's Q and 2Q — give A, S and B exactly, whatever the
zone's discretisation and the window. d(Q) is smallest at Q* = S / B, the space–time mean of U,
where it is the variance of U: d(Q) = d(Q*) + (Q − Q*)² B. Since B and (nearly) Q* are the
same for every design, no constant Q makes a design's relative change of d23 larger than
its change of d(Q*).

This runs the initial design and the study's compromise (its compromise-{gamma,delta,alpha}.csv)
on the full model for both trains' first realisation, with d21 and d(2Q) added as criteria,
and prints A, S, B, Q*, d(Q*) and the changes.

    python3 examples/paper/target_load.py STUDY_DIR [--btcs target/release/btcs]

STUDY_DIR: the output directory of `btcs optimise examples/paper/full-study.toml` (e.g.
bench/parego/full-scale-run/study). Four passages: about a minute on one core.
"""

import argparse
import json
import os
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = os.path.join(HERE, "full-study.toml")
Q = 1.3344e4  # N/m, the study's target load (full-study.toml)

EXTRA = f"""
[[criteria]]
type = "bed-integral"
measure = "load"
name = "d21"

[[criteria]]
type = "bed-integral"
measure = "deviation"
target = {2 * Q:e}
name = "d23_2Q"
"""


def criteria(path):
    with open(os.path.join(path, "summary.json")) as f:
        return {k: v["value"] for k, v in json.load(f)["criteria"].items()}


def quadratic(c):
    """A, S, B of d(Q) = A − 2QS + Q²B from d(0), d(Q), d(2Q)."""
    a, d1, d2 = c["d21"], c["d23"], c["d23_2Q"]
    b = (d2 - 2 * d1 + a) / (2 * Q * Q)
    s = (a + Q * Q * b - d1) / (2 * Q)
    return a, s, b


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", help="output directory of the full study")
    ap.add_argument("--btcs", default=os.path.join(HERE, "../../target/release/btcs"))
    args = ap.parse_args()
    design = [f"{f}={os.path.join(args.study, f'compromise-{f}.csv')}" for f in ("gamma", "delta", "alpha")]
    with tempfile.TemporaryDirectory() as work:
        scenario = os.path.join(work, "study.toml")
        with open(STUDY) as f, open(scenario, "w") as g:
            g.write(f.read() + EXTRA)
        print("| train | design | d21 | d23 (Q = 13.34 kN/m) | B = L·T, m s | Q* (mean U), N/m | d(Q*) | d(Q*)/d23 |")
        print("|---|---|---:|---:|---:|---:|---:|---:|")
        for train in ("perspective", "crh"):
            got = {}
            for name, sets in (("initial", []), ("compromise", design)):
                out = os.path.join(work, f"{train}-{name}")
                cmd = [args.btcs, "simulate", scenario, "--set", f"train.name={train}", "--out", out, "-q"]
                for s in sets:
                    cmd += ["--set", s]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                c = criteria(out)
                a, s, b = quadratic(c)
                q_star, d_star = s / b, a - s * s / b
                got[name] = (c["d23"], a, d_star)
                print(
                    f"| {train} | {name} | {a:.4e} | {c['d23']:.4e} | {b:.2f} | {q_star:.0f} | "
                    f"{d_star:.4e} | {d_star / c['d23']:.3f} |"
                )
            (d0, a0, s0), (d1, a1, s1) = got["initial"], got["compromise"]
            print(
                f"| {train} | change | {100 * (a1 / a0 - 1):+.2f} % | {100 * (d1 / d0 - 1):+.2f} % | | | "
                f"{100 * (s1 / s0 - 1):+.2f} % | |"
            )


if __name__ == "__main__":
    main()
