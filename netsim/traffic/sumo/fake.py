"""FakeTraffic: the in-memory twin of :class:`~netsim.traffic.sumo.adapter.SumoTraffic`.

For unit tests of the engine's own logic. No signalling, no other trains: each vehicle

* departs in the step that begins at its departure time (reported with the step's end
  time, as SUMO does) at its first stop point, at rest;
* moves exactly at the speed set (ballistic: the mean of the old and new speed over
  the step, as SUMO runs with ``--step-method.ballistic``), negative speeds taken as 0;
* stops at its next stop point: reaching or passing it clamps the head there at rest
  (as SUMO's own stop speed does), and so does coming to rest less than
  :data:`REACH_TOLERANCE_M` short of it; it then reports ``stopped`` and holds until
  the step after ``max(departure, reached + dwell)``;
* at its last stop it rests ``max(dwell, 1 s)`` and then arrives and disappears;
* a circulation's turned trip (``VehicleInfo.deferred``) departs in the step in which the
  trip it follows arrived, standing at its first stop until ``max(departure, that time +
  turnaround)``, as the SUMO adapter has it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from netsim.traffic.sumo.adapter import (
    BoolArray,
    FloatArray,
    IntArray,
    SafetyCounters,
    StepEvents,
)
from netsim.traffic.sumo.routes import MIN_LAST_DWELL_S, VehicleInfo, turn_release_s

__all__ = ["REACH_TOLERANCE_M", "FakeTraffic"]

#: a train at rest this close short of its stop point is at its stop
REACH_TOLERANCE_M = 0.5
_AT_REST_M_PER_S = 0.1


@dataclass(slots=True)
class _Train:
    info: VehicleInfo
    chainage_m: float
    speed_m_per_s: float = 0.0
    command_m_per_s: float = 0.0
    next_stop: int = 1
    stopped: bool = False
    release_s: float = 0.0


class FakeTraffic:
    def __init__(
        self, vehicles: Mapping[str, VehicleInfo], *, begin_s: float, step_s: float
    ) -> None:
        self._time_s = begin_s
        self._step_s = step_s
        timed = [v for v in vehicles.values() if v.deferred is None]
        self._pending = sorted(timed, key=lambda v: (v.departure_s, v.id))
        self._turns: dict[str, VehicleInfo] = {
            v.deferred.follows: v for v in vehicles.values() if v.deferred is not None
        }
        self._trains: dict[str, _Train] = {}

    def step(self) -> StepEvents:
        t0, dt = self._time_s, self._step_s
        t1 = t0 + dt
        arrived = [vid for vid, train in self._trains.items() if self._advance(train, t0, t1)]
        departed = []
        while self._pending and self._pending[0].departure_s <= t0 + 1e-9:
            info = self._pending.pop(0)
            self._trains[info.id] = _Train(info, info.stops[0].chainage_m)
            departed.append(info.id)
        for vid in arrived:
            del self._trains[vid]
            turned = self._turns.pop(vid, None)
            if turned is not None:  # the unit turns, standing at its departure platform
                train = _Train(turned, turned.stops[0].chainage_m, next_stop=0, stopped=True)
                train.release_s = turn_release_s(turned, t1)
                self._trains[turned.id] = train
                departed.append(turned.id)
        self._time_s = t1
        return StepEvents(t1, departed, arrived)

    def _advance(self, train: _Train, t0: float, t1: float) -> bool:
        """Move one step; True when the train arrives (leaves the simulation)."""
        stops = train.info.stops
        last = train.next_stop == len(stops) - 1
        if train.stopped:
            if last and t1 >= train.release_s - 1e-9:
                return True
            if last or t0 < train.release_s - 1e-9:
                return False
            train.stopped = False
            train.next_stop += 1
        d = train.info.direction
        v_new = max(train.command_m_per_s, 0.0)
        x_new = train.chainage_m + d * 0.5 * (train.speed_m_per_s + v_new) * (t1 - t0)
        stop = stops[train.next_stop]
        short_m = d * (stop.chainage_m - x_new)
        if short_m <= 0 or (short_m < REACH_TOLERANCE_M and v_new < _AT_REST_M_PER_S):
            train.chainage_m, train.speed_m_per_s, train.stopped = stop.chainage_m, 0.0, True
            last = train.next_stop == len(stops) - 1
            dwell = max(stop.dwell_s, MIN_LAST_DWELL_S) if last else stop.dwell_s
            until = -1e300 if stop.departure_s is None else stop.departure_s
            train.release_s = max(until, t1 + dwell)
        else:
            train.chainage_m, train.speed_m_per_s = x_new, v_new
        return False

    def read(
        self,
        ids: Sequence[str],
        *,
        track: IntArray,
        chainage_m: FloatArray,
        speed_m_per_s: FloatArray,
        stopped: BoolArray,
    ) -> None:
        trains = self._trains
        for i, vid in enumerate(ids):
            train = trains[vid]
            track[i] = train.info.track
            chainage_m[i] = train.chainage_m
            speed_m_per_s[i] = train.speed_m_per_s
            stopped[i] = train.stopped

    def set_speed(self, ids: Sequence[str], speed_m_per_s: FloatArray) -> None:
        trains = self._trains
        for vid, s in zip(ids, speed_m_per_s.tolist(), strict=True):
            trains[vid].command_m_per_s = s

    def safety(self) -> SafetyCounters:
        return SafetyCounters()

    def close(self) -> None:
        self._trains.clear()
        self._pending.clear()
