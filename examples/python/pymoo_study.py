"""pymoo's NSGA-II driving btcs evaluations: the bundled small study (pad stiffness γ(x) at six
knots over a transition, one car, two irregularity seeds as load cases; objectives d23 and the
σ of the bed load under car 2; R_min and W_max as constraints G ≤ 0 in every case).

    pip install ./python pymoo
    python examples/python/pymoo_study.py [--generations 8] [--population 12]

Each population is evaluated in parallel in Rust, each design exactly as `btcs optimise`
evaluates it. Run from the repository root.
"""

import argparse

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

import btcs
import btcs.pymoo

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", default="examples/optimise/pad-transition.toml")
parser.add_argument("--generations", type=int, default=8)
parser.add_argument("--population", type=int, default=12)
parser.add_argument("--seed", type=int, default=1)
args = parser.parse_args()

problem = btcs.pymoo.Problem(args.scenario)
print(f"{problem.n_var} variables ({', '.join(problem.variable_names)}), "
      f"objectives {problem.objective_names}, constraints {[c[0] for c in problem.constraint_specs]}")

result = minimize(
    problem, NSGA2(pop_size=args.population), ("n_gen", args.generations), seed=args.seed, verbose=False
)

if result.X is None:
    print("no feasible design found")
else:
    X, F = np.atleast_2d(result.X), np.atleast_2d(result.F)
    print(f"{len(X)} non-dominated feasible designs:")
    print("  " + "  ".join(f"{n:>10}" for n in problem.variable_names + problem.objective_names))
    for x, f in sorted(zip(X.tolist(), F.tolist()), key=lambda r: r[1][0]):
        print("  " + "  ".join(f"{v:10.4g}" for v in x + f))
if problem.failures:
    print(f"{len(problem.failures)} designs failed to run; the first: {problem.failures[0][1]}")
