"""trains, plugins, schema and check agree with the command line; sweeps and studies return
the command line's tables."""

import json

import numpy as np
import pytest

import btcs
from conftest import FRYBA, PAD_STUDY, SMALL_STUDY, cli, exact_csv, same_bits


def test_schema_plugins_and_trains_are_the_command_lines():
    assert btcs.schema() == json.loads(cli("schema").stdout)
    listed = cli("plugins").stdout
    plugins = btcs.plugins()
    assert len(plugins) >= 20
    for p in plugins:
        assert f"  {p['name']}" in listed, p["name"]
        assert isinstance(p["schema"], dict)
    kinds = [line[:-1] for line in listed.splitlines() if line and not line.startswith(" ") and line.endswith(":")]
    assert sorted({p["kind"] for p in plugins}) == sorted(kinds) and len(kinds) == 9
    text = cli("trains").stdout
    trains = btcs.trains()
    assert {"hslm-a1", "crh", "perspective"} <= {t["name"] for t in trains}
    for t in trains:
        line = next(l for l in text.splitlines() if l.startswith(t["name"] + " "))
        assert f" {len(t['axles'])} " in line and len(t["axles"]) == len(t["axle_loads"])


def test_check_reports_the_figures_of_btcs_check():
    info = btcs.check(FRYBA)
    line = cli("check", str(FRYBA)).stdout
    assert f"{info['dofs']} DOF" in line and f"{info['steps']} steps" in line and f"{info['beams']} beams" in line


def test_sweep_returns_the_command_lines_table(tmp_path):
    tables = btcs.sweep(FRYBA, "80:120:20", out=tmp_path / "py")
    cli("sweep", str(FRYBA), "--speeds", "80:120:20", "--out", str(tmp_path / "cli"), "-q")
    assert (tmp_path / "py" / "sweep.csv").read_bytes() == (tmp_path / "cli" / "sweep.csv").read_bytes()
    table = tables["sweep"]
    assert len(table) == 3 and tables.out == tmp_path / "py"
    # Without `out`, a temporary directory that is gone afterwards; the same table.
    again = btcs.sweep(FRYBA, [80.0, 100.0, 120.0])
    assert again.out is None and again["sweep"].equals(table)


def test_montecarlo_returns_the_command_lines_tables(tmp_path):
    # Three realisations of the pad-transition passage (shortened), from seed 4.
    short = {"analysis.duration": 0.25}
    tables = btcs.montecarlo(PAD_STUDY, 3, out=tmp_path / "py", seed=4, set=short, scatter={"speed": "normal(83.3, 1.0)"})
    cli("montecarlo", str(PAD_STUDY), "-n", "3", "--seed", "4", "--set", "analysis.duration=0.25",
        "--scatter", "speed=normal(83.3, 1.0)", "--out", str(tmp_path / "cli"), "-q")
    for f in ("realisations.csv", "statistics.csv", "constraints.csv", "convergence.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert list(tables["realisations"]["seed"]) == [4, 5, 6]
    assert abs(tables["realisations"]["speed"].mean() - 83.3) < 3.0
    assert set(tables["constraints"]["constraint"]) == {"R_min", "W_max"}
    assert set(tables) == {"realisations", "statistics", "constraints", "convergence"}


def test_optimise_returns_the_command_lines_tables(tmp_path):
    # Stopped after its first generation, then resumed from the checkpoint: the uninterrupted
    # command line's study, file for file.
    first = btcs.optimise(PAD_STUDY, out=tmp_path / "py", set=SMALL_STUDY, stop_after=1)
    assert len(first["history"]) == 1
    tables = btcs.optimise(PAD_STUDY, out=tmp_path / "py", set=SMALL_STUDY, resume=True)
    sets = [a for k, v in SMALL_STUDY.items() for a in ("--set", f"{k}={v}")]
    cli("optimise", str(PAD_STUDY), "--out", str(tmp_path / "cli"), "-q", *sets)
    for f in ("pareto.csv", "history.csv", "compromise.csv", "simplest.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert {"pareto", "history", "compromise"} <= set(tables) and len(tables["history"]) == SMALL_STUDY["optimise.generations"] + 1
    header, pareto = exact_csv_numeric(tmp_path / "cli" / "pareto.csv")
    for k, name in enumerate(header):
        assert same_bits(tables["pareto"][name].to_numpy(dtype=np.float64), pareto[:, k]), name
    # A fresh start over the study is refused without force, as on the command line.
    with pytest.raises(OSError, match="--force"):
        btcs.optimise(PAD_STUDY, out=tmp_path / "py", set=SMALL_STUDY)


def test_optimise_respects_a_passage_budget(tmp_path):
    # Population 4 over two load cases: 8 passages a generation, so 12 allow the first only;
    # the results are then written for its designs.
    tables = btcs.optimise(PAD_STUDY, out=tmp_path / "b", set=SMALL_STUDY, budget=12)
    assert len(tables["history"]) == 1 and len(tables["pareto"]) > 0
    with pytest.raises(ValueError, match="budget"):
        btcs.optimise(PAD_STUDY, out=tmp_path / "c", set=SMALL_STUDY, budget="ten")


def exact_csv_numeric(path):
    """pareto.csv's numeric columns (its `feasible` column is true/false)."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    keep = [k for k, n in enumerate(header) if n != "feasible"]
    rows = [[float(line.split(",")[k]) for k in keep] for line in lines[1:]]
    return [header[k] for k in keep], np.array(rows)
