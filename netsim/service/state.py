"""What the queries read: the line's latest state and a bounded history of the trains.

Written by the engine's thread (the publisher sink, the service's hook between steps),
read by Zenoh's threads answering queries. Each snapshot is a new immutable object
swapped in whole (a reader sees one step, never half of two); the history ring is
guarded by a lock.
"""

from __future__ import annotations

import threading
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.engine.record import StepRecord
from netsim.engine.sinks import TRAIN_COLUMNS
from netsim.service.payload import values

__all__ = ["LineState", "Snapshot"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Snapshot:
    """One step of the line, JSON-ready (columns as lists)."""

    step: int
    time_s: float
    trains: dict[str, Any]
    substations: dict[str, Any]
    storage: dict[str, Any]
    solve: dict[str, Any]


class LineState:
    def __init__(self, run_id: str, model: RunModel, *, history_steps: int) -> None:
        self.run_id = run_id
        self.model = model
        self.train_ids = model.vehicle_ids
        self.slot_of = {tid: k for k, tid in enumerate(self.train_ids)}
        power = model.power
        self.substation_ids = list(power.substation_ids) if power else []
        self.storage_ids = list(power.storage_ids) if power else []
        self._ids = np.array(self.train_ids, dtype=object)
        self._tracks = np.array(model.track_ids, dtype=object)
        self.latest: Snapshot | None = None
        self.steps = 0
        self._lock = threading.Lock()
        self._history: deque[tuple[float, NDArray[np.intp], FloatArray]] = deque(
            maxlen=history_steps
        )
        # set by the service between steps
        self.voltage_points: list[tuple[FloatArray, FloatArray]] | None = None
        self.voltage_time_s = float("nan")
        self.energy: dict[str, Any] | None = None
        self.status: dict[str, Any] = {"run": run_id, "state": "starting"}
        self.summary: dict[str, Any] | None = None

    def record(self, r: StepRecord) -> Snapshot:
        """The step's snapshot (now the latest) and its rows in the history."""
        trains: dict[str, Any] = {
            "train_id": self._ids[r.slot].tolist(),
            "track": self._tracks[r.track].tolist(),
        }
        for name in TRAIN_COLUMNS:
            trains[name] = values(getattr(r, name))
        snap = Snapshot(
            step=self.steps,
            time_s=r.time_s,
            trains=trains,
            substations={
                "substation_id": self.substation_ids,
                "voltage_v": values(r.substation_voltage_v),
                "current_a": values(r.substation_current_a),
                "power_w": values(r.substation_power_w),
            },
            storage={
                "storage_id": self.storage_ids,
                "power_w": values(r.storage_power_w),
                "soc": values(r.storage_soc),
            },
            solve={"status": r.status, "load_factor": r.load_factor},
        )
        rows = np.stack([getattr(r, name) for name in TRAIN_COLUMNS])
        with self._lock:
            self._history.append((r.time_s, r.slot.copy(), rows))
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

    def voltage_at(self, track: int, chainage_m: float) -> float | None:
        """The line voltage now at a point (linear between the solved nodes and trains),
        None before the first solve or on a track without conductor."""
        pts = self.voltage_points
        if pts is None:
            return None
        xs, vs = pts[track]
        if xs.size == 0:
            return None
        return float(np.interp(chainage_m, xs, vs))
