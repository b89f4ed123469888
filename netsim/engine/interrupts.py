"""Ctrl-C and SIGTERM end a run between steps, never inside compiled code.

Python raises ``KeyboardInterrupt`` wherever the interpreter is when the signal arrives.
Inside a numba kernel's callback into Python that surfaces as ``SystemError: ...
returned a result with an exception set`` instead, and the run would end in a traceback
without its results. While a run steps, :class:`Deferred` holds the signal until the
step is over; outside a step (between steps: pacing, a paused service) it raises at
once. A second signal during the same step raises at once too (a stuck step can still
be left). :meth:`Deferred.holding` holds a signal over work that must not be cut short
(writing a run's results): the caller reads ``pending`` when it is done.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["Deferred"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Deferred:
    """``with deferred.handling(): ... with deferred.step(): engine_step()``."""

    def __init__(self) -> None:
        self.pending: int | None = None  # the signal held during the step
        self._in_step = False
        self.signal_name = ""  # the last signal that ended the run (for its message)
        self._step = _Step(self)

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        self.signal_name = signal.Signals(signum).name
        if self._in_step and self.pending is None:
            self.pending = signum
            return
        raise KeyboardInterrupt

    @contextmanager
    def handling(self) -> Iterator[None]:
        """Install the handlers (main thread only: elsewhere signals are not ours)."""
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        previous: dict[int, Any] = {s: signal.signal(s, self._handler) for s in _SIGNALS}
        try:
            yield
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)

    @contextmanager
    def holding(self) -> Iterator[None]:
        """Hold the first signal (``pending``, ``signal_name``) until the block ends, instead
        of raising it; a second one raises. Handlers installed inside (a run's stepping)
        take over while they are."""
        with self.handling():
            self._in_step = True
            try:
                yield
            finally:
                self._in_step = False

    def step(self) -> _Step:
        """A step: a signal arriving now is raised when it ends (a plain context manager:
        it is entered tens of thousands of times a run)."""
        return self._step


class _Step:
    __slots__ = ("_d",)

    def __init__(self, deferred: Deferred) -> None:
        self._d = deferred

    def __enter__(self) -> None:
        self._d._in_step = True

    def __exit__(self, kind: object, value: object, tb: object) -> None:
        d = self._d
        d._in_step = False
        if kind is None and d.pending is not None:
            d.pending = None
            raise KeyboardInterrupt
