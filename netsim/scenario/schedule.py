"""Timetable expansion: repeated services become individual trips with times in seconds."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from netsim.scenario.line import Line
from netsim.scenario.timetable import Service, Timetable

__all__ = [
    "MAX_TRIPS",
    "Trip",
    "TripStop",
    "Turn",
    "circulation_turns",
    "copies",
    "expand_trips",
    "running_track",
    "service_direction",
]

#: most trips the repeats of one timetable may expand to (docs/scenario.md, "Limits")
MAX_TRIPS = 100_000

_TRAILING_NUMBER = re.compile(r"^(.*?)(\d+)$")


@dataclass(frozen=True, slots=True)
class TripStop:
    station: str
    arrival_s: float | None
    departure_s: float | None
    dwell_s: float


@dataclass(frozen=True, slots=True)
class Trip:
    """One run of one service: the unit the engine will hand to SUMO."""

    id: str
    service: str
    rolling_stock: str
    units: int
    track: str | None
    direction: str
    route: tuple[str, ...]
    departure_s: float
    stops: tuple[TripStop, ...]

    @property
    def arrival_s(self) -> float | None:
        return self.stops[-1].arrival_s if self.stops else None


def service_direction(service: Service, line: Line) -> str:
    """``"up"`` when the route runs towards increasing chainage, else ``"down"``."""
    first, last = line.station(service.route[0]), line.station(service.route[-1])
    if first is None or last is None:
        return "up"
    return "up" if last.chainage_m > first.chainage_m else "down"


def running_track(line: Line, track: str | None, direction: str) -> int | None:
    """Index of the track a service runs on: its own ``track``, else the first track of its
    direction, else the first two-way track; None if there is none (or ``track`` is unknown)."""
    ids = line.track_ids()
    if track is not None:
        return ids.index(track) if track in ids else None
    for wanted in (direction, "both"):
        for k, t in enumerate(line.tracks):
            if t.direction == wanted:
                return k
    return None


def _copy_id(base: str, k: int, step: int) -> str:
    if k == 0:
        return base
    m = _TRAILING_NUMBER.match(base)
    if m is None:
        return f"{base}-{k}"
    digits = m.group(2)
    return f"{m.group(1)}{int(digits) + k * step:0{len(digits)}d}"


def _stops(service: Service, shift: float) -> tuple[TripStop, ...]:
    out = []
    for stop in service.stops:
        arr = None if stop.arrival is None else stop.arrival + shift
        dep = None if stop.departure is None else stop.departure + shift
        dwell = stop.dwell_s
        if dwell is None:
            dwell = (dep - arr) if (arr is not None and dep is not None) else 0.0
        out.append(TripStop(stop.station, arr, dep, dwell))
    return tuple(out)


def copies(service: Service) -> int:
    """How many trips a service expands to (1 without ``repeat``), by arithmetic alone."""
    if service.repeat is None:
        return 1
    period = service.repeat.every_min * 60.0
    return int((service.repeat.until - service.departure) // period) + 1


def expand_trips(timetable: Timetable, line: Line) -> list[Trip]:
    """Every trip of the timetable in departure order (repeats expanded).

    Raises ``ValueError`` beyond :data:`MAX_TRIPS` (``load_scenario`` reports that as a
    problem at the service before any caller gets here).
    """
    total = sum(copies(service) for service in timetable.services)
    if total > MAX_TRIPS:
        raise ValueError(f"repeats expand to {total:,} trips, more than {MAX_TRIPS:,}")
    trips = []
    for service in timetable.services:
        direction = service_direction(service, line)
        for k in range(copies(service)):
            shift = 0.0 if service.repeat is None else k * service.repeat.every_min * 60.0
            step = 1 if service.repeat is None else service.repeat.number_step
            trips.append(
                Trip(
                    id=_copy_id(service.id, k, step),
                    service=service.id,
                    rolling_stock=service.rolling_stock,
                    units=service.units,
                    track=service.track,
                    direction=direction,
                    route=tuple(service.route),
                    departure_s=service.departure + shift,
                    stops=_stops(service, shift),
                )
            )
    trips.sort(key=lambda t: (t.departure_s, t.id))
    return trips


@dataclass(frozen=True, slots=True)
class Turn:
    """A unit of a circulation turning at a terminus: it arrives with trip ``arriving``,
    stands at that platform at least ``min_turnaround_s`` and runs trip ``departing`` next
    (which cannot leave before the unit has turned, however late ``arriving`` was)."""

    unit: str  # the circulation's id
    arriving: str
    departing: str
    departure_s: float  # the departing trip's scheduled departure
    min_turnaround_s: float


def circulation_turns(timetable: Timetable, trips: Sequence[Trip]) -> list[Turn]:
    """The turns of ``timetable``'s circulations between two of ``trips`` (a pair with one
    trip outside ``trips``, e.g. outside a run's window, is no turn: each then runs alone).
    The scenario's checks have made sure that each pair connects in time and place."""
    by_id = {t.id: t for t in trips}
    out = []
    for circ in timetable.circulations:
        for a, b in zip(circ.services, circ.services[1:], strict=False):
            if a in by_id and b in by_id:
                out.append(Turn(circ.id, a, b, by_id[b].departure_s, circ.min_turnaround_s))
    return out
