"""Errors a user can act on: the file, the field and what was expected.

Every loader in netsim reports bad input as an :class:`InputError` that carries
one :class:`Problem` per defect found, so that a user sees all of them at once.
The CLI prints them (at most :data:`MAX_REPORTED`, then how many more) and exits
with status 2; no traceback reaches the user.

A :class:`Problem` may also be a *warning*: input that can be run but is probably not
what was meant (a service outside the simulated window, a train longer than a
platform). Loaders hand warnings back beside their result; the CLI prints them as
``file:line: warning: field: message`` and carries on (see docs/scenario.md).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

__all__ = ["MAX_REPORTED", "InputError", "NetsimError", "Problem", "SolverError", "TrafficError"]

#: most problems of one input printed (and located in detail); the rest are counted
MAX_REPORTED = 50


class NetsimError(Exception):
    """Base class of the errors netsim reports to its users."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One defect in one input: where it is and what was expected."""

    file: str | None
    path: str
    message: str
    line: int | None = None
    severity: Literal["error", "warning"] = "error"

    @property
    def is_warning(self) -> bool:
        return self.severity == "warning"

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where = f"{where}:{self.line}"
        if self.is_warning:
            where = f"{where}: warning"
        return f"{where}: {self.path}: {self.message}" if self.path else f"{where}: {self.message}"


class InputError(NetsimError):
    """Bad input: a scenario, snapshot, query or case that cannot be used as given.

    ``omitted`` counts further problems that were found but not itemized (a loader may
    stop locating them after :data:`MAX_REPORTED`).
    """

    def __init__(self, problems: Iterable[Problem], *, omitted: int = 0) -> None:
        self.problems: tuple[Problem, ...] = tuple(problems)
        self.omitted = omitted
        super().__init__(len(self.problems) + omitted)

    @property
    def count(self) -> int:
        """All problems found, itemized or not."""
        return len(self.problems) + self.omitted

    def report(self, limit: int = MAX_REPORTED) -> list[str]:
        """The lines to show a user: the first ``limit`` problems, then how many more."""
        lines = [str(p) for p in self.problems[:limit]]
        more = self.count - len(lines)
        if more > 0:
            lines.append(f"… and {more:,} more")
        return lines

    def __str__(self) -> str:
        return "\n".join(self.report())

    @classmethod
    def single(
        cls, file: str | None, path: str, message: str, line: int | None = None
    ) -> InputError:
        return cls([Problem(file, path, message, line)])


class SolverError(NetsimError):
    """A numerical solver could not produce a trustworthy answer; the message says why."""


class TrafficError(NetsimError):
    """The traffic simulator refused what netsim asked of it; the message says what."""
