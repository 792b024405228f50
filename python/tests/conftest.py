"""Shared helpers: the repository's examples and the `btcs` command line to compare with.

The command line is `$BTCS_BIN`, else the repository's `target/release/btcs` (built by
`cargo build --release -p btcs-cli`, or by README's test command, which `.ci/run` runs first).
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
FRYBA = REPO / "examples" / "verification" / "fryba.toml"
BRIDGE_ZONE = REPO / "examples" / "track" / "bridge-zone.toml"
PAD_STUDY = REPO / "examples" / "optimise" / "pad-transition.toml"
# A study of four designs per generation, two generations after the initial one: seconds.
SMALL_STUDY = {"optimise.population": 4, "optimise.generations": 2}


def cli_path() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("BTCS_BIN", REPO / "target" / "release" / "btcs"))
    if not path.exists():
        pytest.fail(f"{path}: the btcs command line is needed to compare with; build it with "
                    "`cargo build --release -p btcs-cli` or set BTCS_BIN")
    return path


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs `btcs ARGS…` from the repository root."""
    return subprocess.run([str(cli_path()), *args], cwd=REPO, capture_output=True, text=True, check=check)


def exact_csv(path: pathlib.Path):
    """A CSV file of numbers read with Python's own float() (correctly rounded), independent
    of numpy's parser: header and columns."""
    lines = path.read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    rows = [[float(x) for x in line.split(",")] for line in lines[1:] if line]
    return header, np.array(rows, dtype=np.float64).reshape(len(rows), len(header))


def same_bits(a, b) -> bool:
    a, b = np.ascontiguousarray(a, dtype=np.float64), np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def summary(dir: pathlib.Path) -> dict:
    return json.loads((dir / "summary.json").read_text(encoding="utf-8"))
