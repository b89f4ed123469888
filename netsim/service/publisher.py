"""Publishes each step (or every N-th) and keeps the line state.

Every step updates ``LineState`` (the latest snapshot, the trains' history) so queries
see the line now; every ``every``-th step is published on ``trains``, ``substations``
and ``storage`` (JSON), and a step with a voltage profile on ``line/voltage_profile``
(Arrow IPC). Status, energy and events are published by the line side
(:mod:`netsim.service.line`) when the engine's side of the service asks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.engine.record import StepRecord
from netsim.service.bus import ARROW, JSON, Bus, Publisher
from netsim.service.payload import arrow_profile, dumps, key
from netsim.service.state import LineState

__all__ = ["LinePublisher", "published"]


def published(steps: int, every: int) -> bool:
    """Whether the last of ``steps`` recorded steps is published (every ``every``-th,
    from the first)."""
    return (steps - 1) % every == 0


class LinePublisher:
    def __init__(self, bus: Bus, state: LineState, *, every: int = 1) -> None:
        if every < 1:
            raise ValueError(f"every must be >= 1, not {every}")
        self.bus, self.state, self.every = bus, state, every
        self.pubs: dict[str, Publisher] = {}
        self.published = 0

    def start(self) -> None:
        """Declare the publishers."""
        run_id, info = self.state.run_id, self.state.info
        for name in ("trains", "substations", "storage"):
            self.pubs[name] = self.bus.publisher(key(run_id, name), JSON)
        self.pubs["profile"] = self.bus.publisher(key(run_id, "line", "voltage_profile"), ARROW)
        # Arrow's IPC writer sets itself up on its first use (25 ms on the project's machine,
        # against 0.3 ms a profile after it): here, not in the middle of the run
        tracks = info.track_ids
        arrow_profile(info.start_s, tracks, np.zeros(1), np.zeros((len(tracks), 1)))

    def due(self) -> bool:
        """Whether the step just recorded is one to publish."""
        return published(self.state.steps, self.every)

    def step(self, r: StepRecord) -> None:
        snap = self.state.record(r)
        if r.profile_voltage_v is not None and r.profile_chainage_m is not None:
            body = arrow_profile(r.time_s, self.state.info.track_ids,
                                 r.profile_chainage_m, r.profile_voltage_v)  # fmt: skip
            self.pubs["profile"].put(body)
        if not self.due():
            return
        head: dict[str, Any] = {"run": self.state.run_id, "step": snap.step, "time_s": snap.time_s}
        self.pubs["trains"].put(dumps({**head, **snap.trains}))
        if snap.substations["substation_id"]:
            self.pubs["substations"].put(dumps({**head, **snap.substations}))
        if snap.storage["storage_id"]:
            self.pubs["storage"].put(dumps({**head, **snap.storage}))
        self.published += 1
