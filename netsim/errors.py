"""Errors a user can act on: the file, the field and what was expected.

Every loader in netsim reports bad input as an :class:`InputError` that carries
one :class:`Problem` per defect found, so that a user sees all of them at once.
The CLI prints them and exits with status 2; no traceback reaches the user.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["InputError", "NetsimError", "Problem", "SolverError"]


class NetsimError(Exception):
    """Base class of the errors netsim reports to its users."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One defect in one input: where it is and what was expected."""

    file: str | None
    path: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where = f"{where}:{self.line}"
        return f"{where}: {self.path}: {self.message}" if self.path else f"{where}: {self.message}"


class InputError(NetsimError):
    """Bad input: a scenario, snapshot, query or case that cannot be used as given."""

    def __init__(self, problems: Iterable[Problem]) -> None:
        self.problems: tuple[Problem, ...] = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    @classmethod
    def single(
        cls, file: str | None, path: str, message: str, line: int | None = None
    ) -> InputError:
        return cls([Problem(file, path, message, line)])


class SolverError(NetsimError):
    """A numerical solver could not produce a trustworthy answer; the message says why."""
