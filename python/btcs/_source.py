"""A scenario argument (a path, TOML text or a dict) and ``set={...}`` overrides, as the engine
reads them: a (kind, text, name) triple and ``--set KEY=VALUE`` arguments."""

from __future__ import annotations

import json
import math
import os
import re
from typing import Any, Mapping, Sequence, Tuple, Union

import numpy as np

Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]
"""A scenario file's path, a TOML document, or a dict with the file's structure."""

Overrides = Union[Mapping[str, Any], Sequence[str], None]
"""``{"speed": 100.0, "contact.irregularity.seed": 3}`` (key paths as ``btcs check`` names
them), ``{"gamma": "pads.csv"}`` (a controlling function from a CSV file), or ``--set``
strings such as ``["analysis.time_step=1e-4"]``."""

# The controlling functions whose string value names a CSV file (`--set gamma=pads.csv`).
_CONTROL_FILES = ("gamma", "delta", "alpha")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def source(scenario: Scenario) -> Tuple[str, str, str]:
    """(kind, text, name): ``path`` with the path, or ``toml``/``json`` with the document."""
    if isinstance(scenario, Mapping):
        return "json", json.dumps(scenario), "<dict>"
    if isinstance(scenario, os.PathLike):
        path = os.fspath(scenario)
        return "path", path, path
    if isinstance(scenario, str):
        one_line = "\n" not in scenario
        if one_line and (os.path.exists(scenario) or scenario.lower().endswith((".toml", ".json"))):
            return "path", scenario, scenario
        return "toml", scenario, "<string>"
    raise TypeError(f"scenario: expected a path, a TOML string or a dict, not {type(scenario).__name__}")


def toml_value(value: Any) -> str:
    """``value`` in TOML syntax (floats in their shortest round-trip form)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, (str, os.PathLike)):
        return json.dumps(os.fspath(value))
    if isinstance(value, Mapping):
        items = (f"{k if _BARE_KEY.match(str(k)) else json.dumps(str(k))} = {toml_value(v)}" for k, v in value.items())
        return "{ " + ", ".join(items) + " }"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"set: cannot write a {type(value).__name__} as a TOML value")


def overrides(set: Overrides) -> list:
    """``set`` as ``--set`` arguments, in order."""
    if set is None:
        return []
    if isinstance(set, str):
        return [set]
    if isinstance(set, Mapping):
        out = []
        for key, value in set.items():
            if key in _CONTROL_FILES and isinstance(value, (str, os.PathLike)):
                out.append(f"{key}={os.fspath(value)}")
            else:
                out.append(f"{key}={toml_value(value)}")
        return out
    return [str(s) for s in set]
