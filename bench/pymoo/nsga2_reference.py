"""pymoo's NSGA-II on the test problems of `crates/btcs-opt/src/test_problems.rs`: the
hypervolume of the final feasible non-dominated set after a fixed budget, per seed and the
median over seeds. Writes `crates/btcs-opt/tests/data/pymoo_nsga2.json`, which the Rust tests
compare against (they never run Python).

    pip install pymoo==0.6.2
    python3 bench/pymoo/nsga2_reference.py
"""
import json
import os
import statistics

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize
from pymoo.problems import get_problem

# (pymoo name, reference point, population, generations) — the same in the Rust test.
CASES = {
    "zdt1": ("zdt1", [1.1, 1.1], 100, 200),
    "zdt2": ("zdt2", [1.1, 1.1], 100, 200),
    "zdt3": ("zdt3", [1.1, 1.1], 100, 200),
    "bnh": ("bnh", [140.0, 50.0], 100, 200),
    "tnk": ("tnk", [1.2, 1.2], 100, 200),
    "osy": ("osy", [0.0, 80.0], 100, 200),
}
SEEDS = [1, 2, 3, 4, 5]


def run(name, ref, pop, gens, seed):
    problem = get_problem(name)
    res = minimize(problem, NSGA2(pop_size=pop), ("n_gen", gens), seed=seed, verbose=False)
    opt = res.opt
    feasible = opt[opt.get("feasible")[:, 0]] if opt.get("feasible") is not None else opt
    F = feasible.get("F")
    if F is None or len(F) == 0:
        return 0.0
    return float(HV(ref_point=np.array(ref))(F))


out = {}
for key, (name, ref, pop, gens) in CASES.items():
    hvs = [run(name, ref, pop, gens, s) for s in SEEDS]
    out[key] = {
        "reference_point": ref,
        "population": pop,
        "generations": gens,
        "seeds": SEEDS,
        "hypervolume": hvs,
        "median": statistics.median(hvs),
    }
    print(f"{key}: median hypervolume {statistics.median(hvs):.6f} over seeds {SEEDS}: {hvs}")

path = os.path.join(os.path.dirname(__file__), "../../crates/btcs-opt/tests/data/pymoo_nsga2.json")
os.makedirs(os.path.dirname(path), exist_ok=True)
with open(path, "w") as f:
    json.dump(out, f, indent=2)
    f.write("\n")
