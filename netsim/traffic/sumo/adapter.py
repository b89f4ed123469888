"""The narrow interface between netsim and SUMO: step, read, set_speed, safety, close.

:class:`SumoTraffic` is the only place in netsim that calls libsumo; :class:`FakeTraffic`
(:mod:`netsim.traffic.sumo.fake`) is its in-memory twin for tests.

Driving a train with ``set_speed`` (speedMode 31: SUMO's own safe speed still caps
the command, so trains stop at red signals and behind leaders):

* The engine computes the next speed from its own physics and calls ``set_speed``
  every step for every train; ``read`` after ``step`` is the truth (SUMO may have
  braked for a signal).
* Stopping at a station: brake so as to come to rest at the stop's chainage
  **plus 0.2 m in the running direction** (``VehicleStop.chainage_m + direction·0.2``).
  SUMO's stop-speed cap does the last centimetres and halts the head exactly at the
  stop point, where SUMO recognises the stop (``stopped`` becomes True). The
  ``<trainStop>`` spans the platform: ``endPos`` = the stop point, ``startPos`` = the
  platform length behind it. Measured (tiny line, 105 m train): SUMO also accepts a
  train at rest with its whole length on the platform (head between platform start +
  train length and the stop point); a train at rest short of that is not at its stop
  and a driver holding it at 0 waits forever. So never aim short of the stop point.
* While ``stopped`` is True SUMO holds the train whatever speed is set; it becomes
  False at the first step at or after the stop's ``until`` (and after its
  ``duration``), and the train then follows ``set_speed`` again. At the last stop the
  train disappears (``arrived``) one second after coming to rest.
* ``step()`` returns the time at the end of the step (``simulation.getTime``); a
  vehicle departs in the step that begins at its ``depart`` and so first appears in
  ``departed`` with ``time_s = departure + step_s``, at rest at its first stop point.
* A circulation's turned trip (``VehicleInfo.deferred``) is reported departed in the
  step in which the trip it follows leaves SUMO: the unit turns, off SUMO's tracks
  (terminus sidings and platforms beyond one per track are not in the network), and
  ``read`` gives it at rest and stopped at its departure platform. When its departure
  comes, or the turnaround after it got there if that is later, the adapter inserts it
  (``vehicle.add``, ``setBusStop`` for its stops) and SUMO places it at that platform in
  the next step, as it does a timed vehicle (later, if the platform is occupied).
* ``--step-method.ballistic``: a step advances the position by the mean of the old and
  the new speed, as netsim's own integration does.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from netsim.errors import TrafficError
from netsim.traffic.sumo.network import SumoNetwork
from netsim.traffic.sumo.routes import VehicleInfo, stop_times, turn_release_s

__all__ = ["SafetyCounters", "StepEvents", "SumoTraffic", "Traffic", "sumo_args"]

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class StepEvents:
    time_s: float
    departed: list[str] = field(default_factory=list)
    arrived: list[str] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class SafetyCounters:
    """Cumulative since the start; all zero in a sound run."""

    collisions: int = 0
    emergency_braking: int = 0
    teleports: int = 0


class Traffic(Protocol):
    def step(self) -> StepEvents: ...

    def read(
        self,
        ids: Sequence[str],
        *,
        track: IntArray,
        chainage_m: FloatArray,
        speed_m_per_s: FloatArray,
        stopped: BoolArray,
    ) -> None: ...

    def set_speed(self, ids: Sequence[str], speed_m_per_s: FloatArray) -> None: ...

    def safety(self) -> SafetyCounters: ...

    def close(self) -> None: ...


@dataclass(slots=True)
class _Parked:
    """A circulation's unit turning: off SUMO's tracks, at rest at the departure platform
    of its next trip, until ``release_s`` (its departure, or the turnaround after it got
    there) and SUMO has inserted it there."""

    info: VehicleInfo
    track: int
    chainage_m: float
    release_s: float
    inserted: bool = False

    @classmethod
    def of(cls, info: VehicleInfo, time_s: float) -> _Parked:
        release = turn_release_s(info, time_s)
        return cls(info, info.track, info.stops[0].chainage_m, release)


#: libsumo's "no until" (``INVALID_DOUBLE_VALUE``)
_NO_UNTIL = -1073741824.0
_active: list[SumoTraffic] = []  # libsumo holds one simulation per process


def sumo_args(
    network: SumoNetwork,
    routes_file: Path,
    *,
    begin_s: float,
    end_s: float,
    step_s: float,
    seed: int = 42,
    additional: Sequence[Path] = (),
    net_file: Path | None = None,
) -> list[str]:
    """SUMO's command line for netsim's runs: ballistic steps (positions advance by the mean
    of the old and new speed, as netsim integrates), no teleporting (a train waiting at red
    waits), rail collisions checked and counted."""
    files = ",".join(str(p) for p in (network.additional_file, *additional))
    return [
        "sumo",
        "--net-file", str(net_file or network.net_file),
        "--additional-files", files,
        "--route-files", str(routes_file),
        "--begin", f"{begin_s:g}",
        "--end", f"{end_s:g}",
        "--step-length", f"{step_s:g}",
        "--step-method.ballistic", "true",
        "--time-to-teleport", "-1",
        "--collision.action", "warn",
        "--collision.check-junctions", "true",
        "--collision.mingap-factor", "0",
        "--seed", str(seed),
        "--no-step-log", "true",
        "--no-warnings", "true",
        "--duration-log.disable", "true",
    ]  # fmt: skip


class SumoTraffic:
    """A libsumo simulation of ``network`` with the vehicles of ``routes_file``.

    ``track`` read for a vehicle off the track edges (a crossover) keeps its last
    known value (−1 before any). ``set_speed`` takes negative speeds as 0 (libsumo
    would read them as "hand the vehicle back to SUMO's own driving").
    """

    def __init__(
        self,
        network: SumoNetwork,
        routes_file: Path,
        *,
        begin_s: float,
        end_s: float,
        step_s: float,
        seed: int = 42,
        extra_args: Sequence[str] = (),
        vehicles: Mapping[str, VehicleInfo] | None = None,
    ) -> None:
        import libsumo

        if _active:
            raise RuntimeError("a SumoTraffic is already running in this process: close it first")
        args = sumo_args(
            network, routes_file, begin_s=begin_s, end_s=end_s, step_s=step_s, seed=seed
        ) + list(extra_args)
        try:
            libsumo.start(args)
        except libsumo.TraCIException as exc:
            raise RuntimeError(f"SUMO did not start ({' '.join(args)}): {exc}") from exc
        _active.append(self)
        self._sumo: Any = libsumo
        self._vehicle: Any = libsumo.vehicle
        # the SWIG functions themselves: libsumo.vehicle.getX wraps each in one more
        # Python call, and isStopped is getStopState & 1 in Python
        raw: Any = getattr(getattr(libsumo, "libsumo", None), "_libsumo", None)
        v = self._vehicle
        self._getters = (
            (v.getRoadID, v.getReferenceDistance, v.getSpeed, v.getStopState)
            if raw is None
            else (
                raw.vehicle_getRoadID,
                raw.vehicle_getReferenceDistance,
                raw.vehicle_getSpeed,
                raw.vehicle_getStopState,
            )
        )
        self._set_speed = v.setSpeed if raw is None else raw.vehicle_setSpeed
        self._edge_track = {e.id: e.track for e in network.edges.values()}
        self._last_track: dict[str, int] = {}
        sim = libsumo.simulation
        # the step and its queries, as SWIG functions where there are (no step listeners
        # are registered: libsumo.simulationStep's own bookkeeping has nothing to do)
        self._sim_calls = (
            (libsumo.simulationStep, sim.getTime, sim.getDepartedIDList, sim.getArrivedIDList,
             sim.getCollidingVehiclesNumber, sim.getEmergencyStoppingVehiclesNumber,
             sim.getStartingTeleportNumber)
            if raw is None
            else (raw.simulation_step, raw.simulation_getTime, raw.simulation_getDepartedIDList,
                  raw.simulation_getArrivedIDList, raw.simulation_getCollidingVehiclesNumber,
                  raw.simulation_getEmergencyStoppingVehiclesNumber,
                  raw.simulation_getStartingTeleportNumber)
        )  # fmt: skip
        self._counts = [0, 0, 0]
        # trips that depart when their unit has turned, by the trip they follow
        self._turns = {
            v.deferred.follows: v for v in (vehicles or {}).values() if v.deferred is not None
        }
        self._parked: dict[str, _Parked] = {}  # units turning (off SUMO's tracks), by trip
        self._open = True

    def step(self) -> StepEvents:
        step, get_time, get_departed, get_arrived, colliding, emergency, teleports = self._sim_calls
        step(0.0)
        time_s = get_time()
        parked = self._parked
        departed = []
        for vid in get_departed():
            self._vehicle.setSpeedMode(vid, 31)
            if parked.pop(vid, None) is None:  # a turned unit is running already for netsim
                departed.append(vid)
        arrived = list(get_arrived())
        for vid in arrived:
            self._last_track.pop(vid, None)
            turn = self._turns.pop(vid, None)
            if turn is not None:  # the unit turns: it is the next trip from now on
                parked[turn.id] = _Parked.of(turn, time_s)
                departed.append(turn.id)
        for p in parked.values():
            if not p.inserted and time_s >= p.release_s - 1e-9:
                self._insert(p.info)
                p.inserted = True
        counts = self._counts
        counts[0] += colliding()
        counts[1] += emergency()
        counts[2] += teleports()
        return StepEvents(time_s, departed, arrived)

    def _insert(self, info: VehicleInfo) -> None:
        """A turned unit whose time has come: SUMO inserts it in the next step at its
        departure platform, at rest, as it inserts a timed vehicle (later if the platform
        is occupied); its stops after the first have an absolute ``until``."""
        d = info.deferred
        assert d is not None
        v = self._vehicle
        try:
            v.add(
                info.id,
                d.route_id,
                typeID=d.type_id,
                depart="now",
                departPos=f"{d.depart_pos_m:.3f}",
                departSpeed="0",
                arrivalPos=f"{d.arrival_pos_m:.3f}",
            )
            stops = info.stops[1:]
            for i, stop in enumerate(stops):
                duration, until = stop_times(stop, last=i == len(stops) - 1)
                until_s = _NO_UNTIL if until is None else until
                v.setBusStop(info.id, stop.stop_id, duration=duration, until=until_s)
        except self._sumo.TraCIException as exc:
            raise TrafficError(
                f"SUMO did not take {info.id}, the next trip of unit {info.unit} after "
                f"{d.follows}: {exc}"
            ) from None

    def read(
        self,
        ids: Sequence[str],
        *,
        track: IntArray,
        chainage_m: FloatArray,
        speed_m_per_s: FloatArray,
        stopped: BoolArray,
    ) -> None:
        edge_track, last = self._edge_track, self._last_track
        road_of, distance_of, speed_of, state_of = self._getters
        n = len(ids)
        p = self._parked
        # one comprehension per quantity and one bulk store: cheaper than n numpy stores
        if not p:
            chainage_m[:n] = [distance_of(vid) for vid in ids]
            speed_m_per_s[:n] = [speed_of(vid) for vid in ids]
            stopped[:n] = [state_of(vid) & 1 for vid in ids]  # bit 0 of the stop state
            tracks = [edge_track.get(road_of(vid), -1) for vid in ids]
        else:  # turning units: at rest and stopped at their departure platform
            chainage_m[:n] = [p[v].chainage_m if v in p else distance_of(v) for v in ids]
            speed_m_per_s[:n] = [0.0 if v in p else speed_of(v) for v in ids]
            stopped[:n] = [True if v in p else state_of(v) & 1 for v in ids]
            tracks = [p[v].track if v in p else edge_track.get(road_of(v), -1) for v in ids]
        if -1 in tracks:
            for i, k in enumerate(tracks):
                if k < 0:  # off the track edges (a crossover): keep the last known track
                    tracks[i] = last.get(ids[i], -1)
                else:
                    last[ids[i]] = k
        else:
            last.update(zip(ids, tracks, strict=True))
        track[:n] = tracks

    def set_speed(self, ids: Sequence[str], speed_m_per_s: FloatArray) -> None:
        set_one = self._set_speed
        parked = self._parked
        for vid, s in zip(ids, speed_m_per_s.tolist(), strict=True):
            if not parked or vid not in parked:
                set_one(vid, s if s > 0.0 else 0.0)

    def safety(self) -> SafetyCounters:
        return SafetyCounters(*self._counts)

    def close(self) -> None:
        if self._open:
            self._open = False
            _active.remove(self)
            self._sumo.close()

    def __enter__(self) -> SumoTraffic:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
