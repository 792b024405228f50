#!/usr/bin/env python3
"""btcs against OpenSees on the same linear problem: a moving force on a rail on discrete
spring-dashpot supports (issue #7).

Problem: 600 m Euler-Bernoulli rail, EI = 6.4e6 N m^2, 300 kg/m (rail plus smeared sleeper
mass), 2000 elements of 0.3 m, consistent mass, free ends, on 1001 spring-dashpots to fixed
ground at x = 0, 0.6, ..., 600 m (k = 3.0e7 N/m, c = 7348.47 N s/m each); a 100 kN force
enters at x = 0 at t = 0 and moves at 100 m/s for 6 s; Newmark average acceleration,
dt = 1e-4 s (60 000 steps); probe: deflection at x = 300 m, every 10 steps.

OpenSees (openseespy): the moving force as nodal forces split linearly between the two end
nodes of the loaded element (one Path time series per node, so the whole history runs in one
`analyze` call), BandSPD, Linear algorithm with -factorOnce. btcs: the same problem as a
scenario (`btcs simulate`), the force distributed with the Hermite shape functions
(work-consistent nodal forces and moments), banded LDL^T factorised once.

    python3 bench/opensees/side_by_side.py [--pairs 3] [--time-steps 10000] [--btcs PATH]

First both run the full 60 000 steps once and their probe histories are compared (peak, and
the largest difference over the history relative to the peak, each within 2 %; the RMS
difference is printed too); then each is timed as a whole process, alternating, over
`--pairs` pairs of runs of `--time-steps` steps (the same per-step work, shortened so the
repeats take minutes, not hours). Prints the figures and writes them to results.json.
Needs: pip install openseespy numpy; Debian's libblas3 and liblapack3.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

L, EI, MASS, NE = 600.0, 6.4e6, 300.0, 2000
K, C, SPACING = 3.0e7, 7348.47, 0.6
P, V, DT = 1.0e5, 100.0, 1.0e-4
PROBE_X = 300.0
EVERY = 10


def opensees_worker(steps, out):
    """One OpenSees run of `steps` steps; writes t, w at the probe to `out` (CSV)."""
    import openseespy.opensees as ops

    h = L / NE
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    for i in range(NE + 1):
        ops.node(i, i * h, 0.0)
        ops.fix(i, 1, 0, 0)  # no axial DOF: the problem is bending only
    ops.geomTransf("Linear", 1)
    area = 1.0  # axial stiffness plays no part (axial DOFs fixed)
    E = 1.0e9
    for e in range(NE):
        ops.element("elasticBeamColumn", e, e, e + 1, area, E, EI / E, 1, "-mass", MASS, "-cMass")
    ops.uniaxialMaterial("Elastic", 1, K, C)  # E = k, eta = c: force = k d + c d'
    ground = NE + 1
    nsup = int(round(L / SPACING)) + 1
    per = int(round(SPACING / h))
    for s in range(nsup):
        g = ground + s
        ops.node(g, s * SPACING, 0.0)
        ops.fix(g, 1, 1, 1)
        ops.element("zeroLength", NE + s, g, s * per, "-mat", 1, "-dir", 2)
    # The moving force split linearly between the loaded element's end nodes: node i carries
    # P (1 - |x - x_i| / h) while the force is within one element of it.
    for i in range(NE + 1):
        ti = i * h / V
        times, values = [ti], [1.0]
        if i > 0:
            times.insert(0, (i - 1) * h / V)
            values.insert(0, 0.0)
        if i < NE:
            times.append((i + 1) * h / V)
            values.append(0.0)
        ops.timeSeries("Path", i + 1, "-time", *times, "-values", *values)
        ops.pattern("Plain", i + 1, i + 1)
        ops.load(i, 0.0, -P, 0.0)
    probe = int(round(PROBE_X / h))
    ops.recorder("Node", "-file", out, "-time", "-dT", EVERY * DT * 0.999, "-node", probe, "-dof", 2, "disp")
    ops.constraints("Plain")
    ops.numberer("Plain")  # nodes are numbered along x already: band 3 DOFs x 2 nodes
    ops.system("BandSPD")
    ops.test("NormDispIncr", 1.0e-8, 10)
    ops.algorithm("Linear", "-factorOnce")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    status = ops.analyze(steps, DT)
    ops.wipe()  # flushes the recorder
    if status != 0:
        sys.exit(f"OpenSees analyze failed: {status}")


def btcs_scenario(steps):
    springs = ",\n".join(
        f"  {{ x = {s * SPACING:.1f}, stiffness = {K:e}, damping = {C} }}" for s in range(int(round(L / SPACING)) + 1)
    )
    return f"""title = "OpenSees side-by-side: moving force on a rail on discrete supports"
speed = {V}

[[structure.beams]]
name = "rail"
length = {L}
element_length = {L / NE}
left_end = "free"
right_end = "free"
element = {{ type = "euler-bernoulli", youngs_modulus = {EI}, second_moment = 1.0, mass_per_length = {MASS} }}
springs = [
{springs}
]

[[loads]]
type = "moving-force"
load = {P}
start = 0.0

[analysis]
time_step = {DT}
duration = {steps * DT:.10f}
integrator = {{ type = "newmark", variant = "average-acceleration" }}
solver = "banded"

[output]
every = {EVERY}

[[probes]]
name = "w"
beam = "rail"
x = {PROBE_X}
quantity = "displacement"
"""


def run_btcs(binary, steps, workdir):
    scenario = os.path.join(workdir, f"btcs-{steps}.toml")
    with open(scenario, "w") as f:
        f.write(btcs_scenario(steps))
    out = os.path.join(workdir, f"btcs-{steps}")
    start = time.perf_counter()
    subprocess.run([binary, "simulate", scenario, "--out", out, "-q"], check=True)
    wall = time.perf_counter() - start
    data = np.genfromtxt(os.path.join(out, "histories.csv"), delimiter=",", names=True)
    return wall, data["t"], data["w"]


def run_opensees(steps, workdir):
    out = os.path.join(workdir, f"opensees-{steps}.csv")
    start = time.perf_counter()
    subprocess.run([sys.executable, __file__, "--opensees-worker", str(steps), out], check=True)
    wall = time.perf_counter() - start
    data = np.loadtxt(out, ndmin=2)
    return wall, data[:, 0], data[:, 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--time-steps", type=int, default=10000, help="steps of each timed run")
    ap.add_argument("--full-steps", type=int, default=60000, help="steps of the accuracy run")
    ap.add_argument("--btcs", default=os.path.join(os.path.dirname(__file__), "../../target/release/btcs"))
    ap.add_argument("--opensees-worker", nargs=2, metavar=("STEPS", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.opensees_worker:
        opensees_worker(int(args.opensees_worker[0]), args.opensees_worker[1])
        return
    results = {"problem": "600 m rail, 2000 EB elements, 1001 spring-dashpots, 100 kN at 100 m/s, dt 1e-4"}
    with tempfile.TemporaryDirectory() as work:
        wb, tb, zb = run_btcs(args.btcs, args.full_steps, work)
        wo, to, zo = run_opensees(args.full_steps, work)
        # Same sampling instants: compare on btcs's output times.
        zo_on_b = np.interp(tb, to, zo)
        peak_b, peak_o = np.max(np.abs(zb)), np.max(np.abs(zo))
        # The history's difference, relative to the peak (the measure of "the same curve"),
        # and, stricter, its RMS against the signal's RMS (weighs the long quiet parts).
        max_diff = np.max(np.abs(zb - zo_on_b)) / peak_b
        rms_diff = np.sqrt(np.mean((zb - zo_on_b) ** 2)) / np.sqrt(np.mean(zb**2))
        results["accuracy"] = {
            "steps": args.full_steps,
            "peak_btcs_m": float(peak_b),
            "peak_opensees_m": float(peak_o),
            "peak_difference": float((peak_o - peak_b) / peak_b),
            "max_difference_over_history_per_peak": float(max_diff),
            "rms_difference_over_history": float(rms_diff),
            "wall_btcs_s": wb,
            "wall_opensees_s": wo,
        }
        print(json.dumps(results["accuracy"], indent=1))
        assert abs(peak_o - peak_b) / peak_b < 0.02, "peak deflections differ by more than 2 %"
        assert max_diff < 0.02, "histories differ by more than 2 % of the peak"
        times_b, times_o = [], []
        for _ in range(args.pairs):
            times_o.append(run_opensees(args.time_steps, work)[0])
            times_b.append(run_btcs(args.btcs, args.time_steps, work)[0])
        ratios = sorted(o / b for o, b in zip(times_o, times_b))
        results["timing"] = {
            "steps": args.time_steps,
            "btcs_s": sorted(times_b),
            "opensees_s": sorted(times_o),
            "ratio_min": ratios[0],
            "ratio_median": ratios[len(ratios) // 2],
            "ratio_max": ratios[-1],
        }
        print(json.dumps(results["timing"], indent=1))
        print(f"btcs is {ratios[len(ratios) // 2]:.0f}x faster (median of {args.pairs} pairs; min {ratios[0]:.0f}x, max {ratios[-1]:.0f}x)")
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "results.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
