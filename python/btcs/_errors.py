"""The exceptions of btcs: a scenario that cannot be read, a run that cannot finish."""

from __future__ import annotations

from typing import NamedTuple, Optional, Sequence, Tuple


class Diagnostic(NamedTuple):
    """One located problem in a scenario, as ``btcs check`` reports it."""

    file: str
    """The file (or ``<string>``, ``<dict>`` for a scenario given in memory)."""
    line: int
    """1-based line."""
    column: int
    """1-based column (characters)."""
    key: str
    """Dotted key path, e.g. ``structure.beams[0].element.youngs_modulus``; empty for the document."""
    message: str
    """What is wrong and what was expected."""

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}:{self.column}"
        return f"{where}: key `{self.key}`: {self.message}" if self.key else f"{where}: {self.message}"


class BtcsError(Exception):
    """Base class of the errors btcs raises."""


class BtcsWarning(UserWarning):
    """What a run's set-up found doubtful but not wrong (e.g. a contact oscillation the time
    step does not resolve); ``Run.warnings`` lists them too."""


class ScenarioError(BtcsError, ValueError):
    """The scenario (or an override of it) is not valid; nothing was run.

    ``diagnostics`` lists every located problem; ``file``, ``line``, ``column`` and ``key``
    are those of the first one (``None`` when the problem has no place, e.g. a file that
    cannot be read or a malformed override).
    """

    def __init__(self, message: str, diagnostics: Sequence[Tuple[str, int, int, str, str]] = ()) -> None:
        super().__init__(message)
        self.diagnostics = [Diagnostic(*d) for d in diagnostics]

    def _first(self, field: str):
        return getattr(self.diagnostics[0], field) if self.diagnostics else None

    @property
    def file(self) -> Optional[str]:
        return self._first("file")

    @property
    def line(self) -> Optional[int]:
        return self._first("line")

    @property
    def column(self) -> Optional[int]:
        return self._first("column")

    @property
    def key(self) -> Optional[str]:
        return self._first("key")


class RunError(BtcsError, RuntimeError):
    """A run (or a study) stopped: numerical divergence, a nonlinear iteration that did not
    converge, an output that could not be written.

    ``time`` (s), ``step`` and ``location`` (subsystem and place, e.g. ``rail at x = 12.3 m``)
    say where the integration stopped, when it did.
    """

    def __init__(
        self,
        message: str,
        time: Optional[float] = None,
        step: Optional[int] = None,
        location: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.location = location
