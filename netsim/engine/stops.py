"""Each vehicle's scheduled stops along its track, and which one its driver aims at.

A stop's chainage is the platform's ``stop_position_m`` on the vehicle's track (default:
the station's chainage). The driver brakes to it; SUMO, which has the same stop in the
vehicle's route, holds the train there until its departure time.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.scenario.line import Line

__all__ = ["AIM_BEYOND_M", "StopPlan", "stop_chainage"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
#: the driver aims this far beyond the stop point, so that SUMO's own safe speed does the
#: last centimetres and SUMO registers the stop (its stop ends exactly at the stop point)
AIM_BEYOND_M = 0.2
#: a stop less than this far ahead is behind the train (it is standing at it or passed it)
AHEAD_M = 1.0


def stop_chainage(line: Line, station_id: str, track: str) -> float:
    station = line.station(station_id)
    if station is None:
        raise ValueError(f"unknown station {station_id!r}")
    for p in station.platforms:
        if p.track == track:
            return float(p.stop_position_m)
    return float(station.chainage_m)


class StopPlan:
    """Per slot: stop chainages, scheduled arrival and departure (NaN: none)."""

    def __init__(self, model: RunModel) -> None:
        line = model.scenario.line
        n = len(model.trips)
        self.chainage: list[FloatArray] = []
        self.arrival_s: list[FloatArray] = []
        self.departure_s: list[FloatArray] = []
        self.station: list[tuple[str, ...]] = []
        self.origin_m = np.zeros(n)
        for k, trip in enumerate(model.trips):
            track = model.track_ids[int(model.track_of[k])]
            stops = [s for s in trip.stops if s.station in trip.route]
            x = np.array([stop_chainage(line, s.station, track) for s in stops])
            self.chainage.append(x)
            self.arrival_s.append(
                np.array([np.nan if s.arrival_s is None else s.arrival_s for s in stops])
            )
            self.departure_s.append(
                np.array([np.nan if s.departure_s is None else s.departure_s for s in stops])
            )
            self.station.append(tuple(s.station for s in stops))
            first = trip.route[0]
            self.origin_m[k] = stop_chainage(line, first, track)
        self.direction = model.direction
        self.target = np.full(n, -1, np.intp)  # index of the stop aimed at, −1: none
        self.arrived_s = [np.full(x.size, np.nan) for x in self.chainage]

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
