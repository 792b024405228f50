"""Type stubs of the compiled engine module (python/src/lib.rs). Use the ``btcs`` package's
functions; these are its internals."""

from typing import Any, Dict, List, Optional, Tuple

def version() -> str: ...
def check(kind: str, text: str, name: str, overrides: List[str]) -> Dict[str, Any]: ...
def simulate(
    kind: str, text: str, name: str, overrides: List[str], out: Optional[str] = None, format: str = "csv"
) -> Dict[str, Any]: ...
def static_state(
    kind: str, text: str, name: str, overrides: List[str], out: Optional[str] = None
) -> Dict[str, Any]: ...
def montecarlo(
    kind: str,
    text: str,
    name: str,
    overrides: List[str],
    realisations: int,
    out: str,
    seed: Optional[int] = None,
    scatter: List[str] = ...,
    jobs: int = 0,
    quiet: bool = True,
) -> None: ...
def sweep(
    kind: str,
    text: str,
    name: str,
    overrides: List[str],
    speeds: List[float],
    trains: List[str],
    out: str,
    jobs: int = 0,
    quiet: bool = True,
) -> None: ...
def optimise(
    kind: str,
    text: str,
    name: str,
    overrides: List[str],
    out: str,
    resume: bool = False,
    force: bool = False,
    stop_after: Optional[int] = None,
    budget: Optional[str] = None,
    jobs: int = 0,
    quiet: bool = True,
) -> None: ...
def parse_speeds(spec: str) -> List[float]: ...
def trains() -> List[Tuple[str, int, List[float], List[float], str]]: ...
def plugins() -> List[Tuple[str, str, str, str, str]]: ...
def schema() -> str: ...

class Study:
    def __init__(self, kind: str, text: str, name: str, overrides: List[str], jobs: int = 0) -> None: ...
    def variables(self) -> List[Tuple[str, str, str, float, float, Optional[List[float]]]]: ...
    def objectives(self) -> List[Tuple[str, str]]: ...
    def constraints(self) -> List[Tuple[str, float, str]]: ...
    def evaluate(
        self, designs: List[List[float]]
    ) -> List[Tuple[Optional[List[float]], Optional[List[float]], Optional[str]]]: ...
    def snap(self, design: List[float]) -> List[float]: ...
    def total_variation(self, design: List[float]) -> float: ...
