"""A run's results in Python: histories, criteria, constraints, layout and envelopes, from a
run made in this process (``btcs.simulate``) or read from a run directory (``btcs.load_run``)."""

from __future__ import annotations

import json
import os
import pathlib
from typing import Any, Dict, List, NamedTuple, Optional, Tuple

import numpy as np

from ._errors import BtcsError

try:  # pandas is optional: without it, tables are dicts of numpy arrays.
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised only where pandas is missing
    _pd = None


class Constraint(NamedTuple):
    """A criterion's limit and its verdict in a run."""

    criterion: str
    value: float
    """The criterion's value, in ``unit``."""
    limit: float
    kind: str
    """``"lower"`` (value ≥ limit required) or ``"upper"`` (value ≤ limit)."""
    margin: float
    """Distance to the limit, ≥ 0 when satisfied."""
    passed: bool
    unit: str


def _floats(raw: bytes) -> np.ndarray:
    return np.frombuffer(raw, dtype="<f8")


def _table(columns: Dict[str, np.ndarray]):
    """A DataFrame when pandas is installed, else the dict of columns itself."""
    return _pd.DataFrame(columns) if _pd is not None else columns


class Run:
    """The results of one passage.

    ``histories`` holds the time ``t`` (s) and one column per probe, SI units, in
    ``units``; ``summary`` is ``summary.json`` as a dict. ``out`` is the run directory when
    there is one.
    """

    def __init__(
        self,
        summary: Dict[str, Any],
        time: np.ndarray,
        channels: List[Tuple[str, str, np.ndarray]],
        envelopes: Optional[List[Tuple[str, str, Dict[str, np.ndarray]]]] = None,
        out: Optional[pathlib.Path] = None,
        snapshots: Optional[List[Tuple[str, float, float, np.ndarray, np.ndarray]]] = None,
    ) -> None:
        self.summary = summary
        self.out = out
        self.time = time
        self._channels = {name: values for name, _, values in channels}
        self.units: Dict[str, str] = {"t": "s", **{name: unit for name, unit, _ in channels}}
        self._envelopes = envelopes or []
        self._snapshots = snapshots or []

    @classmethod
    def _from_engine(cls, raw: Dict[str, Any], out: Optional[pathlib.Path]) -> "Run":
        channels = [(n, u, _floats(v)) for n, u, v in raw["channels"]]
        envelopes = [(n, u, {k: _floats(v) for k, v in f.items()}) for n, u, f in raw["envelopes"]]
        snapshots = [(n, r, t, _floats(x), _floats(v)) for n, r, t, x, v in raw["snapshots"]]
        return cls(json.loads(raw["summary"]), _floats(raw["time"]), channels, envelopes, out, snapshots)

    @property
    def channels(self) -> List[str]:
        """The probe names, in scenario order."""
        return list(self._channels)

    def channel(self, name: str) -> np.ndarray:
        """One probe's history (``KeyError`` naming the known ones when there is none)."""
        try:
            return self._channels[name]
        except KeyError:
            raise KeyError(f"no channel `{name}`; channels: {', '.join(self._channels)}") from None

    @property
    def histories(self):
        """``t`` and every probe: a pandas DataFrame, or a dict of numpy arrays without pandas."""
        return _table({"t": self.time, **self._channels})

    @property
    def criteria(self) -> Dict[str, float]:
        """Criterion values by name, in their units (``summary["criteria"]`` has the units)."""
        return {name: c["value"] for name, c in self.summary.get("criteria", {}).items()}

    @property
    def constraints(self) -> Dict[str, Constraint]:
        """Every constraint (a criterion's limit) with its value, margin and verdict."""
        return {
            name: Constraint(c["criterion"], c["value"], c["limit"], c["kind"], c["margin"], c["pass"], c["unit"])
            for name, c in self.summary.get("constraints", {}).items()
        }

    @property
    def warnings(self) -> List[str]:
        """What the set-up found doubtful but not wrong (``summary.json``'s ``warnings``)."""
        return list(self.summary.get("warnings", []))

    @property
    def feasible(self) -> bool:
        """Whether every constraint passes."""
        return bool(self.summary.get("feasible", True))

    @property
    def layout(self) -> Dict[str, Any]:
        """Vehicles, zones, supports (x, γ, δ), sections (x, α) and the modelled share."""
        return self.summary.get("layout", {})

    @property
    def envelopes(self):
        """The scenario's ``[[envelopes]]`` as ``envelopes.csv`` holds them (``envelope, x,
        max, t_max, min, t_min``); empty when it has none."""
        cols: Dict[str, list] = {k: [] for k in ("envelope", "x", "max", "t_max", "min", "t_min")}
        for name, _, f in self._envelopes:
            cols["envelope"].extend([name] * len(f["x"]))
            for k in ("x", "max", "t_max", "min", "t_min"):
                cols[k].extend(f[k].tolist())
        return _table({k: (np.asarray(v) if k != "envelope" else v) for k, v in cols.items()})

    @property
    def snapshots(self):
        """The profiles along x at the times an envelope's ``snapshots`` asked for, as
        ``snapshots.csv`` holds them (``envelope, requested, time, x, value``: ``time`` is the
        step nearest to ``requested``, s); empty when there are none."""
        cols: Dict[str, list] = {k: [] for k in ("envelope", "requested", "time", "x", "value")}
        for name, requested, time, x, values in self._snapshots:
            cols["envelope"].extend([name] * len(x))
            cols["requested"].extend([requested] * len(x))
            cols["time"].extend([time] * len(x))
            cols["x"].extend(x.tolist())
            cols["value"].extend(values.tolist())
        return _table({k: (np.asarray(v, dtype=np.float64) if k != "envelope" else v) for k, v in cols.items()})

    def __repr__(self) -> str:
        run = self.summary.get("run", {})
        verdict = "feasible" if self.feasible else "a constraint FAILS"
        where = f" → {self.out}" if self.out else ""
        return (
            f"<btcs.Run {self.summary.get('title', '')!r}: {run.get('steps', '?')} steps, "
            f"{len(self._channels)} channels, {len(self.criteria)} criteria, {verdict}{where}>"
        )


def _read_csv_columns(path: pathlib.Path) -> Tuple[List[str], np.ndarray]:
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split(",")
        # numpy's parser rounds correctly: the shortest round-trip numbers btcs writes come
        # back as the same doubles (tests/test_results.py checks it bit for bit).
        data = np.loadtxt(f, delimiter=",", ndmin=2, dtype=np.float64)
    if data.size == 0:
        data = np.empty((0, len(header)))
    return header, data


def load_run(dir: "str | os.PathLike[str]", allow_incomplete: bool = False) -> Run:
    """Reads a run directory written by ``btcs simulate --out`` or ``btcs.simulate(out=...)``:
    ``summary.json`` with ``histories.csv`` (or ``histories.parquet``, which needs pandas
    with pyarrow) and ``envelopes.csv`` and ``snapshots.csv`` when present.

    A directory that a killed run left unfinished (it holds ``INCOMPLETE``) is refused unless
    ``allow_incomplete``: then the histories recorded so far are read, with an empty summary.
    """
    d = pathlib.Path(dir)
    if not d.is_dir():
        raise BtcsError(f"{d}: no such run directory")
    incomplete = (d / "INCOMPLETE").exists()
    if incomplete and not allow_incomplete:
        raise BtcsError(f"{d}: an unfinished run (INCOMPLETE); load_run(..., allow_incomplete=True) reads its prefix")
    summary: Dict[str, Any] = {}
    if not incomplete:
        try:
            summary = json.loads((d / "summary.json").read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise BtcsError(f"{d}: no summary.json: not a btcs run directory") from None
    probes = summary.get("probes", {})
    if (d / "histories.csv").exists():
        header, data = _read_csv_columns(d / "histories.csv")
        if header[0] != "t":
            raise BtcsError(f"{d / 'histories.csv'}: the first column is `{header[0]}`, expected `t`")
        time = data[:, 0].copy()
        channels = [(n, probes.get(n, {}).get("unit", ""), data[:, k].copy()) for k, n in enumerate(header) if k > 0]
    elif (d / "histories.parquet").exists():
        if _pd is None:
            raise BtcsError(f"{d}: reading histories.parquet needs pandas (with pyarrow)")
        try:
            frame = _pd.read_parquet(d / "histories.parquet")
        except ImportError as e:
            raise BtcsError(f"{d}: reading histories.parquet needs pyarrow (or fastparquet): {e}") from None
        time = frame["t"].to_numpy(dtype=np.float64)
        channels = [(n, probes.get(n, {}).get("unit", ""), frame[n].to_numpy(dtype=np.float64)) for n in frame.columns if n != "t"]
    else:
        raise BtcsError(f"{d}: neither histories.csv nor histories.parquet")
    envelopes = []
    if (d / "envelopes.csv").exists():
        with open(d / "envelopes.csv", encoding="utf-8") as f:
            f.readline()
            rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
        units = {n: e.get("unit", "") for n, e in summary.get("envelopes", {}).items()}
        for name in dict.fromkeys(r[0] for r in rows):
            mine = np.array([[float(x) for x in r[1:]] for r in rows if r[0] == name])
            fields = {k: mine[:, i].copy() for i, k in enumerate(("x", "max", "t_max", "min", "t_min"))}
            envelopes.append((name, units.get(name, ""), fields))
    snapshots = []
    if (d / "snapshots.csv").exists():
        with open(d / "snapshots.csv", encoding="utf-8") as f:
            f.readline()
            rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
        # One snapshot per (envelope, requested time), in file order.
        for name, requested in dict.fromkeys((r[0], r[1]) for r in rows):
            mine = np.array([[float(x) for x in r[2:]] for r in rows if (r[0], r[1]) == (name, requested)])
            snapshots.append((name, float(requested), float(mine[0, 0]), mine[:, 1].copy(), mine[:, 2].copy()))
    return Run(summary, time, channels, envelopes, d, snapshots)
