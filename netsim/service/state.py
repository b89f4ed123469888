"""What the queries read: the line's latest state and a bounded history of the trains.

Written by the engine's thread (the publisher sink, the service's hook between steps),
read by Zenoh's threads answering queries. Each snapshot is a new immutable object
swapped in whole (a reader sees one step, never half of two); the history ring is
guarded by a lock.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.record import TRAIN_COLUMNS, StepRecord, train_block
from netsim.service.payload import values

if TYPE_CHECKING:
    from netsim.engine.model import RunModel

__all__ = ["LineInfo", "LineState", "Snapshot"]

FloatArray = NDArray[np.float64]
VoltagePoints = Callable[[], list[tuple[FloatArray, FloatArray]]]


@dataclass(frozen=True)
class LineInfo:
    """What the line's side of the service knows of the run: its trains' ids (by slot),
    tracks, substations and storage units, the line's length and the run's start
    (picklable: it goes to the line process)."""

    train_ids: tuple[str, ...]
    track_ids: tuple[str, ...]
    substation_ids: tuple[str, ...]
    storage_ids: tuple[str, ...]
    length_m: float
    start_s: float

    @classmethod
    def of(cls, model: RunModel) -> LineInfo:
        power = model.power
        return cls(
            tuple(model.vehicle_ids),
            tuple(model.track_ids),
            tuple(power.substation_ids) if power else (),
            tuple(power.storage_ids) if power else (),
            float(model.scenario.line.length_m),
            float(model.start_s),
        )


@dataclass(slots=True)  # read-only by convention (a frozen one cost 4 us more to build)
class Snapshot:
    """One step of the line, JSON-ready for ``payload.dumps`` (columns as arrays)."""

    step: int
    time_s: float
    trains: dict[str, Any]
    substations: dict[str, Any]
    storage: dict[str, Any]
    solve: dict[str, Any]


class LineState:
    def __init__(self, run_id: str, info: LineInfo, *, history_steps: int) -> None:
        self.run_id = run_id
        self.info = info
        self.train_ids = list(info.train_ids)
        self.slot_of = {tid: k for k, tid in enumerate(self.train_ids)}
        self.substation_ids = list(info.substation_ids)
        self.storage_ids = list(info.storage_ids)
        self._ids = np.array(self.train_ids, dtype=object)
        self._tracks = np.array(info.track_ids, dtype=object)
        # the running trains' slots of the last record, their copy and ids: the engine's
        # array of running slots is a new object whenever the set changes, and the same
        # object while it does not (most steps)
        self._slots_seen: NDArray[np.intp] | None = None
        self._slots = np.zeros(0, np.intp)
        self._slot_ids: list[str] = []
        self.latest: Snapshot | None = None
        self.steps = 0
        self._lock = threading.Lock()
        self._history: deque[tuple[float, NDArray[np.intp], FloatArray]] = deque(
            maxlen=history_steps
        )
        # set by the service between steps: the last solve's voltage points, computed only
        # when a query asks for them (most steps no one does), once per step
        self._voltage: tuple[float, VoltagePoints | None] = (float("nan"), None)
        self._voltage_done: tuple[VoltagePoints, list[tuple[FloatArray, FloatArray]]] | None = None
        self.energy: dict[str, Any] | None = None
        self.status: dict[str, Any] = {"run": run_id, "state": "starting"}
        self.summary: dict[str, Any] | None = None

    def record(self, r: StepRecord) -> Snapshot:
        """The step's snapshot (now the latest) and its rows in the history."""
        if r.slot is not self._slots_seen:
            self._slots_seen, self._slots = r.slot, r.slot.copy()
            self._slot_ids = self._ids[r.slot].tolist()
        trains: dict[str, Any] = {
            "train_id": self._slot_ids,
            "track": self._tracks[r.track].tolist(),
        }
        # columns as arrays (``payload.dumps`` writes them): rows of the step's train block,
        # which the history keeps too (``train_block``: never changed after the step)
        rows = train_block(r)
        trains.update(zip(TRAIN_COLUMNS, rows, strict=True))
        sub = np.array([r.substation_voltage_v, r.substation_current_a, r.substation_power_w])
        sto = np.array([r.storage_power_w, r.storage_soc])
        snap = Snapshot(
            step=self.steps,
            time_s=r.time_s,
            trains=trains,
            substations={
                "substation_id": self.substation_ids,
                "voltage_v": sub[0],
                "current_a": sub[1],
                "power_w": sub[2],
            },
            storage={"storage_id": self.storage_ids, "power_w": sto[0], "soc": sto[1]},
            solve={"status": r.status, "load_factor": r.load_factor},
        )
        with self._lock:
            self._history.append((r.time_s, self._slots, rows))
        self.latest = snap
        self.steps += 1
        return snap

    def history_of(self, train_id: str, from_s: float, to_s: float) -> dict[str, Any]:
        """One train's rows with ``from_s <= time_s <= to_s`` still in the history."""
        k = self.slot_of[train_id]
        with self._lock:
            entries = [e for e in self._history if from_s <= e[0] <= to_s]
            oldest = self._history[0][0] if self._history else None
        times: list[float] = []
        cols: list[FloatArray] = []
        for t, slot, rows in entries:
            i = int(np.searchsorted(slot, k))
            if i < slot.size and slot[i] == k:
                times.append(t)
                cols.append(rows[:, i])
        table = np.array(cols).T if cols else np.zeros((len(TRAIN_COLUMNS), 0))
        out: dict[str, Any] = {"train_id": train_id, "history_from_s": oldest, "time_s": times}
        for j, name in enumerate(TRAIN_COLUMNS):
            out[name] = values(table[j])
        return out

    def set_voltage(self, time_s: float, points: VoltagePoints | None) -> None:
        """The step's voltage points, to compute when asked (``Engine.voltage_points_later``)."""
        self._voltage = (time_s, points)

    def voltage_points(self) -> tuple[float, list[tuple[FloatArray, FloatArray]] | None]:
        """The time of the last solve and its voltage points per track (None before the
        first solve or with an ideal supply)."""
        time_s, points = self._voltage
        if points is None:
            return time_s, None
        done = self._voltage_done
        if done is not None and done[0] is points:
            return time_s, done[1]
        pts = points()
        self._voltage_done = (points, pts)
        return time_s, pts

    def voltage_at(self, track: int, chainage_m: float) -> tuple[float, float | None, bool]:
        """The time of the last solve, the line voltage then at a point (linear between the
        solved nodes and trains; None on a track without conductor) and whether there was
        a solve at all."""
        time_s, pts = self.voltage_points()
        if pts is None:
            return time_s, None, False
        xs, vs = pts[track]
        if xs.size == 0:
            return time_s, None, True
        return time_s, float(np.interp(chainage_m, xs, vs)), True
