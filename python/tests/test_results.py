"""The numbers from Python are the command line's, bit for bit; load_run reads what simulate
wrote; the output directory is the command line's."""

import math

import numpy as np
import pandas as pd
import pytest

import btcs
from conftest import BRIDGE_ZONE, FRYBA, PAD_STUDY, cli, exact_csv, same_bits, summary


def test_simulate_equals_the_command_line_bit_for_bit(tmp_path):
    # The bundled study's passage: Hertz contacts, nonlinear bed, criteria with limits.
    cli("simulate", str(PAD_STUDY), "--out", str(tmp_path / "cli"), "-q")
    header, table = exact_csv(tmp_path / "cli" / "histories.csv")
    run = btcs.simulate(PAD_STUDY)
    assert list(run.histories.columns) == header
    assert same_bits(run.time, table[:, 0])
    for k, name in enumerate(header[1:], start=1):
        assert same_bits(run.channel(name), table[:, k]), name
        assert same_bits(run.histories[name].to_numpy(), table[:, k]), name
    expected = summary(tmp_path / "cli")
    assert run.criteria == {n: c["value"] for n, c in expected["criteria"].items()}
    assert len(run.criteria) >= 4
    assert run.summary["constraints"] == expected["constraints"]
    assert run.summary["layout"] == expected["layout"]
    assert run.summary["probes"] == expected["probes"]
    assert run.units["t"] == "s" and all(run.units[n] == expected["probes"][n]["unit"] for n in header[1:])


def test_constraints_carry_value_limit_margin_and_verdict():
    run = btcs.simulate(PAD_STUDY)
    c = run.constraints["R_min"]
    assert c.kind == "lower" and c.limit == 23814.0 and c.unit == "N"
    assert c.value == run.criteria["R_min"]
    assert math.isclose(c.margin, c.value - c.limit, rel_tol=0, abs_tol=1e-9)
    assert c.passed == (c.value > c.limit) and run.feasible == all(k.passed for k in run.constraints.values())
    failing = btcs.simulate(PAD_STUDY, set={"criteria[2].lower": 1e9})
    assert not failing.feasible and not failing.constraints["R_min"].passed
    assert failing.constraints["R_min"].margin < 0


def test_load_run_reads_what_simulate_wrote(tmp_path):
    run = btcs.simulate(FRYBA, out=tmp_path / "run")
    assert run.out == tmp_path / "run"
    back = btcs.load_run(tmp_path / "run")
    assert back.channels == run.channels
    assert same_bits(back.time, run.time)
    for name in run.channels:
        assert same_bits(back.channel(name), run.channel(name)), name
    assert back.criteria == run.criteria
    assert back.units == run.units
    # The written summary is the one returned (the wall time included: it is the same run's).
    assert back.summary == run.summary


def test_the_run_directory_is_the_command_lines(tmp_path):
    # The 600 m bridge zone with its two envelopes along x (pad force, deck moment).
    run = btcs.simulate(BRIDGE_ZONE, out=tmp_path / "py")
    cli("simulate", str(BRIDGE_ZONE), "--out", str(tmp_path / "cli"), "-q")
    py, c = tmp_path / "py", tmp_path / "cli"
    for f in ("histories.csv", "envelopes.csv", "input/scenario-as-run.json"):
        assert (py / f).read_bytes() == (c / f).read_bytes(), f
    assert (py / "input" / BRIDGE_ZONE.name).read_bytes() == BRIDGE_ZONE.read_bytes()
    names = lambda d: sorted(p.relative_to(d).as_posix() for p in d.rglob("*"))
    assert names(py) == names(c)
    a, b = summary(py), summary(c)
    a["run"].pop("wall_s"), b["run"].pop("wall_s")
    assert a == b
    # The envelopes in memory, from the directory, and in the command line's file.
    env = run.envelopes
    assert isinstance(env, pd.DataFrame) and set(env["envelope"]) == {"pad_force", "deck_moment"}
    assert btcs.load_run(py).envelopes.equals(env)
    rows = [line.split(",") for line in (c / "envelopes.csv").read_text().splitlines()[1:]]
    assert list(env["envelope"]) == [r[0] for r in rows]
    for k, col in enumerate(("x", "max", "t_max", "min", "t_min"), start=1):
        assert same_bits(env[col].to_numpy(), [float(r[k]) for r in rows]), col


def test_parquet_histories(tmp_path):
    pq = btcs.simulate(FRYBA, out=tmp_path / "pq", format="parquet")
    assert (tmp_path / "pq" / "histories.parquet").exists()
    assert not (tmp_path / "pq" / "histories.csv").exists()
    back = btcs.load_run(tmp_path / "pq")  # pandas with pyarrow (the `test` extra)
    assert same_bits(back.time, pq.time)
    for name in pq.channels:
        assert same_bits(back.channel(name), pq.channel(name)), name


def test_without_pandas_histories_are_numpy_arrays(monkeypatch):
    from btcs import _run

    monkeypatch.setattr(_run, "_pd", None)
    h = btcs.simulate(FRYBA).histories
    assert isinstance(h, dict) and list(h)[0] == "t" and isinstance(h["t"], np.ndarray)


def test_ctrl_c_stops_a_run_and_leaves_out_as_it_was(tmp_path):
    import os
    import signal
    import threading

    # The 600 m zone takes seconds; SIGINT arrives a fraction of a second in.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            btcs.simulate(BRIDGE_ZONE, out=tmp_path / "run")
    finally:
        timer.cancel()
    assert not (tmp_path / "run").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.")], list(tmp_path.iterdir())


def test_snapshots_and_wheel_states(tmp_path):
    # Frýba's beam with the deflection line at two times, and a run with every wheel's state.
    text = FRYBA.read_text() + (
        '\n[[envelopes]]\nname = "deflection"\nbeam = "bridge"\nquantity = "displacement"\nsnapshots = [0.1, 0.2]\n'
    )
    run = btcs.simulate(text, out=tmp_path / "run")
    snaps = run.snapshots
    assert isinstance(snaps, pd.DataFrame) and list(snaps.columns) == ["envelope", "requested", "time", "x", "value"]
    assert sorted(set(snaps["requested"])) == [0.1, 0.2] and len(snaps) == 2 * 51
    assert btcs.load_run(tmp_path / "run").snapshots.equals(snaps)
    rows = [line.split(",") for line in (tmp_path / "run" / "snapshots.csv").read_text().splitlines()[1:]]
    assert same_bits(snaps["value"].to_numpy(), [float(r[4]) for r in rows])
    # The mid-span node of the first snapshot is the probe's value at that step.
    first = snaps[(snaps["requested"] == 0.1) & (np.isclose(snaps["x"], 12.5))]
    step = int(np.argmin(np.abs(run.time - first["time"].iloc[0])))
    assert first["value"].iloc[0] == run.channel("midspan_w")[step]
    wheels = btcs.simulate(PAD_STUDY, set={"output.wheels": True})
    assert wheels.units["car2.wheel1.displacement"] == "m" and wheels.units["car2.wheel4.velocity"] == "m/s"


def test_static_state_is_the_command_lines(tmp_path):
    # btcs.static equals `btcs static`: the same tables, bit for bit, and the same summary.
    example = FRYBA.parent.parent / "track" / "ballasted-deck.toml"
    st = btcs.static(example, out=tmp_path / "py")
    cli("static", str(example), "--out", str(tmp_path / "cli"), "-q")
    for f in ("beams.csv", "layers.csv", "wheels.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    rows = [line.split(",") for line in (tmp_path / "cli" / "beams.csv").read_text().splitlines()[1:]]
    assert list(st.beams.columns) == ["beam", "x", "displacement", "rotation", "moment"]
    assert list(st.beams["beam"]) == [r[0] for r in rows]
    assert same_bits(st.beams["displacement"].to_numpy(), [float(r[2]) for r in rows])
    assert st.summary["analysis"] == "static" and set(st.layer_totals) == {"pad", "ballast", "subgrade"}
    assert len(st.wheels) == 4 and (st.wheels["force"] > 0).all()
    # Without a directory, the same numbers.
    again = btcs.static(example)
    assert same_bits(again.layers["force"].to_numpy(), st.layers["force"].to_numpy())
