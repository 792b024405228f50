"""btcs — bridge–track–car system dynamics, from Python.

Runs the btcs engine (the same code as the ``btcs`` command line, so the same numbers bit for
bit) on a scenario given as a file path, a TOML string or a dict::

    import btcs
    run = btcs.simulate("examples/verification/fryba.toml", set={"speed": 100.0})
    run.criteria            # {"midspan-deflection-max": ..., ...}
    run.histories           # pandas DataFrame: t and one column per probe (SI units, run.units)

Errors: :class:`ScenarioError` (file, line, column, key of each problem, before anything
runs) and :class:`RunError` (time, step and place where a run stopped). ``btcs.pymoo``
adapts a scenario's ``[optimise]`` study to pymoo.
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile
import warnings as _warnings
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _btcs
from ._errors import BtcsError, BtcsWarning, Diagnostic, RunError, ScenarioError
from ._run import Constraint, Run, load_run
from ._source import Overrides, Scenario, overrides as _overrides, source as _source
from ._tables import Tables, read_table

__version__: str = _btcs.version()

__all__ = [
    "BtcsError",
    "BtcsWarning",
    "Constraint",
    "Diagnostic",
    "Run",
    "RunError",
    "ScenarioError",
    "Tables",
    "check",
    "load_run",
    "montecarlo",
    "optimise",
    "plugins",
    "read_table",
    "schema",
    "simulate",
    "static",
    "StaticState",
    "sweep",
    "trains",
]

PathLike = Union[str, "os.PathLike[str]"]


def check(scenario: Scenario, set: Overrides = None) -> Dict[str, Any]:
    """Validates a scenario as ``btcs check`` does — reading, overrides, assembly — without
    running it. Returns its key figures (``dofs``, ``beams``, ``loads``, ``probes``, ``steps``,
    ``time_step``, ``duration``, ``structure``, ``warnings``); raises :class:`ScenarioError`
    otherwise."""
    return _btcs.check(*_source(scenario), _overrides(set))


def simulate(
    scenario: Scenario,
    out: Optional[PathLike] = None,
    set: Overrides = None,
    format: str = "csv",
) -> Run:
    """Runs a scenario (the GIL released). With ``out``, also writes its run directory as
    ``btcs simulate --out`` does (atomically; an existing directory is replaced only when it
    is a btcs output); ``format="parquet"`` writes ``histories.parquet`` there instead of
    ``histories.csv``. Ctrl-C stops the run and leaves ``out`` as it was."""
    kind, text, name = _source(scenario)
    raw = _btcs.simulate(kind, text, name, _overrides(set), None if out is None else os.fspath(out), format)
    run = Run._from_engine(raw, None if out is None else pathlib.Path(out))
    for w in run.warnings:
        _warnings.warn(w, BtcsWarning, stacklevel=2)
    return run


class StaticState:
    """The static equilibrium under everything standing at t = 0, along the structure.

    ``beams`` (``beam, x, displacement, rotation, moment`` at every node, m, rad, N m),
    ``layers`` (``layer, x, closure, force, load_per_metre, weight`` at every support, N per
    support positive in compression), ``wheels`` (``vehicle, wheel, x, force``), as
    DataFrames (dicts of numpy arrays without pandas); ``summary`` is ``summary.json``;
    ``layer_totals`` the load each layer carries (N).
    """

    def __init__(self, raw: Dict[str, Any], out: Optional[pathlib.Path]) -> None:
        from ._run import _floats, _table

        self.summary: Dict[str, Any] = json.loads(raw["summary"])
        self.out = out
        cols = lambda d, text: {k: (list(v) if k in text else _floats(v)) for k, v in d.items()}
        self.beams = _table(cols(raw["beams"], ("beam",)))
        self.layers = _table(cols(raw["layers"], ("layer",)))
        self.wheels = _table(cols(raw["wheels"], ("vehicle", "wheel")))

    @property
    def layer_totals(self) -> Dict[str, float]:
        return {name: v["total"] for name, v in self.summary.get("layers", {}).items()}

    def __repr__(self) -> str:
        beams = ", ".join(f"{n}: {1e3 * b['min']:.3f} mm" for n, b in self.summary.get("beams", {}).items())
        return f"<btcs.StaticState {self.summary.get('title', '')!r}: lowest w {beams}>"


def static(scenario: Scenario, out: Optional[PathLike] = None, set: Overrides = None) -> StaticState:
    """The static equilibrium, as ``btcs static`` solves it (the GIL released); with ``out``,
    also written there as the command line writes it (``beams.csv``, ``layers.csv``,
    ``wheels.csv``, ``summary.json``, atomically)."""
    kind, text, name = _source(scenario)
    raw = _btcs.static_state(kind, text, name, _overrides(set), None if out is None else os.fspath(out))
    return StaticState(raw, None if out is None else pathlib.Path(out))


def _speeds(speeds: Union[str, Sequence[float]]) -> List[float]:
    # "FROM:TO:STEP" as the command line reads it (the same speeds to the last bit).
    return _btcs.parse_speeds(speeds) if isinstance(speeds, str) else [float(v) for v in speeds]


def _study_dir(out: Optional[PathLike]):
    if out is not None:
        return pathlib.Path(out), None
    tmp = tempfile.TemporaryDirectory(prefix="btcs-")
    return pathlib.Path(tmp.name) / "out", tmp


def sweep(
    scenario: Scenario,
    speeds: Union[str, Sequence[float]],
    trains: Optional[Sequence[str]] = None,
    out: Optional[PathLike] = None,
    set: Overrides = None,
    jobs: int = 0,
    progress: bool = False,
) -> Tables:
    """``btcs sweep``: the scenario at each speed (km/h; ``"200:420:5"`` or a list) and for
    each library train (``["hslm-a"]`` is the ten HSLM-A trains), in parallel on ``jobs``
    threads (0: one per core; the results do not depend on it). Returns the tables
    (``"sweep"``, and ``"envelope"`` over several trains); with ``out`` the whole directory
    (figures, report) stays there."""
    kind, text, name = _source(scenario)
    path, tmp = _study_dir(out)
    try:
        _btcs.sweep(kind, text, name, _overrides(set), _speeds(speeds), list(trains or []), os.fspath(path), jobs, not progress)
        return Tables(path, keep=tmp is None)
    finally:
        if tmp is not None:
            tmp.cleanup()


def montecarlo(
    scenario: Scenario,
    realisations: int,
    out: Optional[PathLike] = None,
    seed: Optional[int] = None,
    set: Overrides = None,
    scatter: Optional[Dict[str, str]] = None,
    jobs: int = 0,
    progress: bool = False,
) -> Tables:
    """``btcs montecarlo``: the scenario over ``realisations`` of its random rail profile
    (realisation k draws seed ``seed + k - 1``; default the scenario's seed), in parallel on
    ``jobs`` threads (the results do not depend on it). ``scatter`` draws scenario keys anew
    per realisation: ``{"speed": "normal(83.3, 1.5)", "track.pad.stiffness":
    "uniform(5e7, 8e7)"}``. Returns the tables
    (``"realisations"``, ``"statistics"``, ``"constraints"``, ``"convergence"``); with
    ``out`` the whole directory (figure, report, summary) stays there."""
    kind, text, name = _source(scenario)
    path, tmp = _study_dir(out)
    try:
        scatters = [f"{k}={v}" for k, v in (scatter or {}).items()]
        _btcs.montecarlo(kind, text, name, _overrides(set), realisations, os.fspath(path), seed, scatters, jobs, not progress)
        return Tables(path, keep=tmp is None)
    finally:
        if tmp is not None:
            tmp.cleanup()


def optimise(
    scenario: Scenario,
    out: Optional[PathLike] = None,
    set: Overrides = None,
    resume: bool = False,
    force: bool = False,
    stop_after: Optional[int] = None,
    budget: Optional[Union[int, str]] = None,
    jobs: int = 0,
    progress: bool = False,
) -> Tables:
    """``btcs optimise``: the scenario's ``[optimise]`` study, resumable in ``out``
    (``resume=True`` continues from its checkpoint; ``force=True`` replaces an earlier study
    there; ``stop_after`` generations in this call; ``budget`` as ``--budget``: passages in
    all, ``640``, or wall time of this call, ``"50min"``). Returns the tables (``"pareto"``,
    ``"history"``, ``"compromise"``, …); without ``out`` the study runs in a temporary
    directory that is removed after its tables are read."""
    kind, text, name = _source(scenario)
    path, tmp = _study_dir(out)
    try:
        spent = None if budget is None else str(budget)
        _btcs.optimise(
            kind, text, name, _overrides(set), os.fspath(path), resume, force, stop_after, spent, jobs, not progress
        )
        return Tables(path, keep=tmp is None)
    finally:
        if tmp is not None:
            tmp.cleanup()


def trains() -> List[Dict[str, Any]]:
    """The train library as ``btcs trains`` lists it: name, cars, axle positions (m, from
    the first axle), whole-axle loads (N) and a description."""
    return [
        {"name": n, "cars": c, "axles": list(a), "axle_loads": list(l), "description": d}
        for n, c, a, l, d in _btcs.trains()
    ]


def plugins() -> List[Dict[str, Any]]:
    """Every registered plugin: kind, name, summary, the JSON Schema of its parameters and
    an example, as ``btcs plugins`` lists them."""
    return [
        {"kind": k, "name": n, "summary": s, "schema": json.loads(sc), "example": e}
        for k, n, s, sc, e in _btcs.plugins()
    ]


def schema() -> Dict[str, Any]:
    """The JSON Schema of scenario files (``btcs schema``)."""
    return json.loads(_btcs.schema())


def __getattr__(name: str):
    # `btcs.pymoo` is imported on first use, so that pymoo stays optional.
    if name == "pymoo":
        import importlib

        return importlib.import_module(".pymoo", __name__)
    raise AttributeError(f"module 'btcs' has no attribute {name!r}")
