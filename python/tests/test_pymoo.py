"""The pymoo adapter: its F and G are btcs's own evaluation of the same designs."""

import numpy as np
import pytest

import btcs
from conftest import PAD_STUDY, SMALL_STUDY, cli, same_bits

pymoo = pytest.importorskip("pymoo")


def test_problem_has_the_studys_variables_objectives_and_constraints():
    p = btcs.pymoo.Problem(PAD_STUDY)
    assert p.variable_names == [f"gamma[{k}]" for k in range(1, 7)]
    assert p.objective_names == ["d23", "car2.bed-load.std"]
    assert [c[0] for c in p.constraint_specs] == ["R_min", "W_max"]
    assert p.n_var == 6 and p.n_obj == 2 and p.n_ieq_constr == 2
    assert np.all(p.xl < p.xu)


def test_f_and_g_equal_btcs_own_evaluation(tmp_path):
    # The command line's study: every Pareto design with its objectives and constraints.
    sets = [a for k, v in SMALL_STUDY.items() for a in ("--set", f"{k}={v}")]
    cli("optimise", str(PAD_STUDY), "--out", str(tmp_path / "cli"), "-q", *sets)
    lines = (tmp_path / "cli" / "pareto.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    col = lambda name: np.array([float(r[header.index(name)]) for r in rows])
    p = btcs.pymoo.Problem(PAD_STUDY, jobs=2)
    X = np.column_stack([col(n) for n in p.variable_names])
    F, G = p.evaluate_designs(X)
    assert same_bits(F[:, 0], col("d23")) and same_bits(F[:, 1], col("car2.bed-load.std"))
    limits = {name: (limit, kind) for name, limit, kind in p.constraint_specs}
    for j, name in enumerate(["R_min", "W_max"]):
        value = col(f"constraint_{name}")
        limit, kind = limits[name]
        expected = limit - value if kind == "lower" else value - limit
        assert same_bits(G[:, j], expected), name
    # pymoo's own entry point gives the same, and the thread count changes nothing.
    out = p.evaluate(X, return_values_of=["F", "G"])
    assert same_bits(out[0], F) and same_bits(out[1], G)
    one = btcs.pymoo.Problem(PAD_STUDY, jobs=1).evaluate_designs(X)
    assert same_bits(one[0], F) and same_bits(one[1], G)


def test_pymoo_nsga2_runs_on_btcs_evaluations():
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    p = btcs.pymoo.Problem(PAD_STUDY)
    result = minimize(p, NSGA2(pop_size=4), ("n_gen", 2), seed=1, verbose=False)
    assert result.F is not None and np.all(np.isfinite(result.F))
    assert not p.failures


def test_catalogue_values_are_snapped_as_btcs_does():
    p = btcs.pymoo.Problem(PAD_STUDY, set={"controls.gamma.catalogue": [0.5, 1.0, 2.0]})
    snapped = p.snap(np.array([[0.6, 0.9, 1.4, 1.6, 1.9, 0.74]]))
    assert snapped.tolist() == [[0.5, 1.0, 1.0, 2.0, 2.0, 0.5]]
