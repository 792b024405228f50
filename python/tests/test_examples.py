"""The Python examples run as a newcomer would run them (from the repository root)."""

import subprocess
import sys

import pytest

from conftest import REPO


def run_example(*args: str) -> str:
    done = subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_passage_example_draws_the_contact_forces(tmp_path):
    pytest.importorskip("matplotlib")
    figure = tmp_path / "passage.png"
    out = run_example("examples/python/passage.py", "--out", str(figure))
    assert figure.stat().st_size > 10_000
    # The study's initial design fails R_min (what the study fixes) and passes W_max.
    assert "R_min:" in out and "FAIL" in out.split("R_min:")[1].splitlines()[0]
    assert "pass" in out.split("W_max:")[1].splitlines()[0]


def test_pymoo_example_runs_nsga2_on_btcs(tmp_path):
    out = run_example("examples/python/pymoo_study.py", "--generations", "2", "--population", "4")
    assert "6 variables" in out and "non-dominated feasible designs" in out
