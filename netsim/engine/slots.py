"""Trains enter and leave: a table of slots keyed by train id, with an active mask.

Every vehicle of the day owns one slot for its whole life (its row in the compiled fleet,
driver and state arrays). The traffic simulator reports departures and arrivals by id;
the slot table turns them into the ``active`` index array the step loop works on. State
that lives from step to step (dynamics, driver targets, the power solver's warm start)
is indexed by slot, never by a train's position in today's list of running trains.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["TrainSlots"]

IntArray = NDArray[np.intp]


class TrainSlots:
    """id ↔ slot map and which slots are running now (``active``, in slot order)."""

    def __init__(self, ids: Sequence[str]) -> None:
        self.ids: tuple[str, ...] = tuple(ids)
        self.slot_of: dict[str, int] = {train: k for k, train in enumerate(self.ids)}
        if len(self.slot_of) != len(self.ids):
            raise ValueError("train ids must be unique")
        self.mask = np.zeros(len(self.ids), dtype=bool)
        self.active: IntArray = np.zeros(0, dtype=np.intp)
        self.active_ids: list[str] = []
        self.finished = np.zeros(len(self.ids), dtype=bool)
        self.version = 0  # bumped on every change of the active set

    def __len__(self) -> int:
        return len(self.ids)

    def enter(self, ids: Iterable[str]) -> IntArray:
        """Mark trains as running; returns their slots."""
        slots = np.array([self._slot(i) for i in ids], dtype=np.intp)
        if slots.size:
            if bool(self.mask[slots].any()):
                raise ValueError("a train entered twice")
            self.mask[slots] = True
            self._refresh()
        return slots

    def leave(self, ids: Iterable[str]) -> IntArray:
        """Mark trains as gone (arrived, removed); returns their slots."""
        slots = np.array([self._slot(i) for i in ids], dtype=np.intp)
        if slots.size:
            self.mask[slots] = False
            self.finished[slots] = True
            self._refresh()
        return slots

    def _slot(self, train: str) -> int:
        try:
            return self.slot_of[train]
        except KeyError:
            raise ValueError(f"unknown train id {train!r}") from None

    def _refresh(self) -> None:
        self.active = np.flatnonzero(self.mask).astype(np.intp)
        self.active_ids = [self.ids[k] for k in self.active]
        self.version += 1
