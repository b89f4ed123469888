"""Each vehicle's scheduled stops along its track, and which one its driver aims at.

The stops are those of the vehicle's SUMO route (:func:`netsim.traffic.sumo.routes.
write_routes` gives them as ``VehicleInfo``: first station, timed stops, last station,
each at its stop point). The driver brakes to a point ``AIM_BEYOND_M`` beyond the stop
point, so that SUMO's own stop-speed cap does the last centimetres and halts the head
exactly at the stop point, where SUMO registers the stop and holds the train until its
departure time (netsim.traffic.sumo.adapter explains why).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.sumo.routes import VehicleInfo

__all__ = ["AHEAD_M", "AIM_BEYOND_M", "AT_STOP_M", "StopPlan"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
#: the driver aims this far beyond the stop point (see the module docstring)
AIM_BEYOND_M = 0.2
#: a stop less than this far ahead is behind the train (it is standing at it or passed it)
AHEAD_M = 1.0
#: a stop that begins or ends this close to a scheduled stop point is one at that stop
AT_STOP_M = 5.0


def _times(values: list[float | None]) -> FloatArray:
    return np.array([np.nan if v is None else v for v in values], dtype=np.float64)


class StopPlan:
    """Per slot: stop chainages and scheduled arrivals (NaN: none); when each train arrived
    at and left each stop; the stop each driver aims at."""

    def __init__(self, ids: tuple[str, ...], vehicles: Mapping[str, VehicleInfo]) -> None:
        n = len(ids)
        missing = [v for v in ids if v not in vehicles]
        if missing:
            raise ValueError(f"no route for vehicle(s) {', '.join(missing[:5])}")
        infos = [vehicles[v] for v in ids]
        self.chainage = [np.array([s.chainage_m for s in i.stops]) for i in infos]
        self.arrival_s = [_times([s.arrival_s for s in i.stops]) for i in infos]
        self.station = [tuple(s.station for s in i.stops) for i in infos]
        self.origin_m = np.array([x[0] for x in self.chainage])
        self.direction = np.array([float(i.direction) for i in infos])
        self.target = np.full(n, -1, np.intp)  # index of the stop aimed at, −1: none
        self.arrived_s = [np.full(x.size, np.nan) for x in self.chainage]
        self.left_s = [np.full(x.size, np.nan) for x in self.chainage]

    def departed(self, slots: IntArray, time_s: float, position_m: FloatArray) -> None:
        """Trains whose SUMO stop ended: they leave the stop they stand at (also a turned
        trip's first stop, where its unit stood through the turn)."""
        for k in slots:
            gap = np.abs(self.chainage[k] - position_m[k])
            i = int(np.argmin(gap))
            if gap[i] <= AT_STOP_M and np.isnan(self.left_s[k][i]):
                self.left_s[k][i] = time_s

    def next_target(self, slots: IntArray, position_m: FloatArray) -> FloatArray:
        """The next stop at least ``AHEAD_M`` ahead of each train (NaN: none); remembered."""
        out = np.full(slots.size, np.nan)
        for j, (k, x) in enumerate(zip(slots, position_m, strict=True)):
            d = self.direction[k] * (self.chainage[k] - x)
            ahead = np.flatnonzero(d >= AHEAD_M)
            if ahead.size:
                i = int(ahead[0])
                self.target[k] = i
                out[j] = self.chainage[k][i] + self.direction[k] * AIM_BEYOND_M
            else:
                self.target[k] = -1
        return out
