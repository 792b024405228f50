"""Errors carry their location; overrides change what they name and nothing else; a scenario
can be a path, TOML text or a dict."""

import json
import sys

import pytest

import btcs
from conftest import FRYBA, PAD_STUDY, cli, same_bits


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


def test_scenario_error_gives_file_line_column_and_key(tmp_path):
    text = FRYBA.read_text(encoding="utf-8")
    broken = text.replace("load = 1.0e5", 'load = "heavy"', 1)
    assert broken != text
    path = tmp_path / "broken.toml"
    path.write_text(broken, encoding="utf-8")
    with pytest.raises(btcs.ScenarioError) as e:
        btcs.check(path)
    err = e.value
    assert err.file == str(path)
    assert err.line == line_of(broken, 'load = "heavy"')
    assert err.key.endswith(".load") and err.column >= 1
    assert f"{path}:{err.line}:{err.column}" in str(err)
    # The command line names the same place.
    out = cli("check", str(path), check=False)
    assert out.returncode != 0 and err.key in out.stderr and err.diagnostics[0].message.split(" (")[0] in out.stderr
    # The same text given as a string is located in it.
    with pytest.raises(btcs.ScenarioError) as e2:
        btcs.check(broken)
    assert (e2.value.file, e2.value.line, e2.value.key) == ("<string>", err.line, err.key)


def test_every_problem_is_listed_and_syntax_errors_are_located():
    with pytest.raises(btcs.ScenarioError) as e:
        btcs.check('title = "x"\nspeed = [1,\n')
    assert e.value.line is not None and e.value.file == "<string>"
    text = FRYBA.read_text(encoding="utf-8").replace("load = 1.0e5", "load = 1.0e5\nweight = 3", 1)
    with pytest.raises(btcs.ScenarioError) as e:
        btcs.check(text.replace("speed =", "sped =", 1))
    keys = [d.key for d in e.value.diagnostics]
    assert len(keys) >= 2 and any("weight" in k for k in keys) and any("sped" in k for k in keys)


def test_assembly_problems_are_located_too():
    # A probe on a beam that does not exist: found by the assembly, located in the text.
    text = FRYBA.read_text(encoding="utf-8")
    assert 'beam = "bridge"' in text
    broken = text.replace('beam = "bridge"', 'beam = "viaduct"')
    with pytest.raises(btcs.ScenarioError) as e:
        btcs.check(broken)
    assert e.value.line is not None and "viaduct" in str(e.value)


def test_run_error_gives_time_step_and_place():
    text = FRYBA.read_text(encoding="utf-8")
    old = 'type = "moving-force"\nload = 1.0e5'
    assert old in text
    diverging = text.replace(
        old, 'type = "moving-harmonic-force"\nload = 1.0e308\namplitude = 1.0e308\nfrequency = 1.0'
    )
    with pytest.raises(btcs.RunError) as e:
        btcs.simulate(diverging)
    err = e.value
    assert "numerical divergence" in str(err)
    assert err.time is not None and err.time > 0 and err.step >= 1
    assert "beam `bridge`, x = " in err.location


def test_overrides_change_what_they_name_and_nothing_else(tmp_path):
    base = btcs.simulate(PAD_STUDY, out=tmp_path / "base")
    changed = btcs.simulate(PAD_STUDY, out=tmp_path / "set", set={"speed": 70.0, "contact.irregularity.seed": 3})
    as_run = lambda d: json.loads((d / "input" / "scenario-as-run.json").read_text())
    a, b = as_run(tmp_path / "base"), as_run(tmp_path / "set")
    assert b["speed"] == 70.0 and b["contact"]["irregularity"]["seed"] == 3
    a_rest = json.loads(json.dumps(a))
    a_rest["speed"], a_rest["contact"]["irregularity"]["seed"] = 70.0, 3
    assert a_rest == b
    assert base.criteria != changed.criteria
    # The command line's --set gives the same numbers.
    cli("simulate", str(PAD_STUDY), "--out", str(tmp_path / "cli"), "-q",
        "--set", "speed=70.0", "--set", "contact.irregularity.seed=3")
    provenance = json.loads((tmp_path / "set" / "provenance.json").read_text())
    assert provenance["overrides"] == ["speed=70.0", "contact.irregularity.seed=3"]
    assert (tmp_path / "set" / "histories.csv").read_bytes() == (tmp_path / "cli" / "histories.csv").read_bytes()


def test_a_bad_override_is_a_scenario_error():
    with pytest.raises(btcs.ScenarioError, match="speed"):
        btcs.check(FRYBA, set={"speed": "fast"})
    with pytest.raises(btcs.ScenarioError, match="unknown controlling function"):
        btcs.check(FRYBA, set=["pads=pads.csv"])
    with pytest.raises(btcs.ScenarioError, match="cannot read"):
        btcs.check(FRYBA, set={"gamma": "/no/such/file.csv"})


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib is in the standard library from 3.11")
def test_a_dict_and_a_string_run_as_the_file_does():
    import tomllib

    text = FRYBA.read_text(encoding="utf-8")
    from_file = btcs.simulate(FRYBA)
    for scenario in (tomllib.loads(text), text):
        run = btcs.simulate(scenario)
        assert run.criteria == from_file.criteria
        for name in run.channels:
            assert same_bits(run.channel(name), from_file.channel(name))


def test_out_never_replaces_what_btcs_did_not_write(tmp_path):
    precious = tmp_path / "thesis"
    precious.mkdir()
    (precious / "chapter1.tex").write_text("years of work")
    with pytest.raises(OSError, match="thesis"):
        btcs.simulate(FRYBA, out=precious)
    assert (precious / "chapter1.tex").read_text() == "years of work"


def test_an_unresolved_contact_is_a_warning_in_python_too():
    # A 1000 kg wheel on a bilateral 1e11 N/m contact at Δt = 1e-4 s: ωΔt = 1.0.
    stiff = """speed = 40.0
gravity = 9.81
[[structure.beams]]
name = "b"
length = 25.0
element_length = 0.5
element = { type = "euler-bernoulli", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 2303.0 }
[[vehicles]]
vehicle = { type = "moving-mass", mass = 1000.0 }
[contact]
law = { type = "bilateral", stiffness = 1.0e11 }
[analysis]
time_step = 1e-4
duration = 0.01
"""
    info = btcs.check(stiff)
    assert len(info["warnings"]) == 1 and "ωΔt = 1.00" in info["warnings"][0]
    with pytest.warns(btcs.BtcsWarning, match="contact frequency"):
        run = btcs.simulate(stiff)
    assert run.warnings == info["warnings"]
    assert btcs.check(stiff, set={"analysis.time_step": 1e-5})["warnings"] == []


def test_out_never_holds_an_input_of_the_run(tmp_path):
    # A previous btcs output holding the CSV a `set` reads: replacing it would delete that
    # input, so it is refused, as `btcs simulate --set gamma=…` refuses it.
    d = tmp_path / "run"
    btcs.simulate(FRYBA, out=d)
    pads = d / "pads.csv"
    pads.write_text("0,1\n200,1\n")
    with pytest.raises(OSError, match="pads.csv|input|holds"):
        btcs.simulate(PAD_STUDY, out=d, set={"gamma": pads})
    assert pads.read_text() == "0,1\n200,1\n"
