"""A scenario's ``[optimise]`` study as a pymoo problem.

``Problem(scenario)`` has the study's design variables (knot values of the controlling
functions, with their bounds), its objectives (minimised; a maximised criterion enters as its
negative) and one inequality constraint G ≤ 0 per criterion limit: ``limit − value`` for a
lower limit (R_min > 23.814 kN: ``23814 − R_min``), ``value − limit`` for an upper one. A
population is evaluated in parallel in Rust, each design exactly as ``btcs optimise``
evaluates it (every load case; objectives aggregated over the cases, constraints the worst
case). Values of catalogue and integer variables are moved to their domain first
(:meth:`Problem.snap`), as btcs's own optimisers do.

A design whose passage fails (it diverges, say) gets F = G = +inf, and its message is kept in
``Problem.failures``.
"""

from __future__ import annotations

from typing import Any, List, Tuple

import numpy as np
from pymoo.core.problem import Problem as _PymooProblem

from . import _btcs
from ._source import Overrides, Scenario, overrides as _overrides, source as _source


class Problem(_PymooProblem):
    """pymoo's ``Problem`` for the scenario's study; ``jobs`` threads evaluate a population
    (0: one per core; results do not depend on it)."""

    def __init__(self, scenario: Scenario, set: Overrides = None, jobs: int = 0, **kwargs: Any) -> None:
        self.study = _btcs.Study(*_source(scenario), _overrides(set), jobs)
        self.variables = self.study.variables()
        self.objective_names = [name for name, _ in self.study.objectives()]
        self._signs = np.array([-1.0 if sense == "maximise" else 1.0 for _, sense in self.study.objectives()])
        self.constraint_specs = self.study.constraints()
        self.failures: List[Tuple[np.ndarray, str]] = []
        super().__init__(
            n_var=len(self.variables),
            n_obj=len(self.objective_names),
            n_ieq_constr=len(self.constraint_specs),
            xl=np.array([v[3] for v in self.variables]),
            xu=np.array([v[4] for v in self.variables]),
            **kwargs,
        )

    @property
    def variable_names(self) -> List[str]:
        """``gamma[1]``, ``gamma[2]``, … in the order of X's columns."""
        return [v[0] for v in self.variables]

    def snap(self, X: np.ndarray) -> np.ndarray:
        """Each design moved to its variables' domains (bounds, integers, catalogues)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        return np.array([self.study.snap(list(x)) for x in X])

    def evaluate_designs(self, X: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(F, G) of the designs in X's rows, in pymoo's convention (minimised, G ≤ 0)."""
        X = self.snap(X)
        results = self.study.evaluate([list(x) for x in X])
        F = np.full((len(X), self.n_obj), np.inf)
        G = np.full((len(X), self.n_ieq_constr), np.inf)
        for i, (objectives, constraints, error) in enumerate(results):
            if error is not None:
                self.failures.append((X[i], error))
                continue
            F[i] = self._signs * np.asarray(objectives)
            for j, ((_, limit, kind), value) in enumerate(zip(self.constraint_specs, constraints)):
                G[i, j] = limit - value if kind == "lower" else value - limit
        return F, G

    def _evaluate(self, X: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
        F, G = self.evaluate_designs(X)
        out["F"] = F
        if self.n_ieq_constr:
            out["G"] = G
