"""SUMO demand of a timetable: one vType per rolling stock, one vehicle per trip.

Each trip is its own vehicle (id = trip id), running on one track from the platform
of its first station to that of its last. A circulation's unit turns at a terminus
(``circulation_turns``): the arriving trip ends as any trip does (it leaves SUMO a
second after coming to rest), and the unit turns off SUMO's tracks — terminus sidings
and platforms beyond one per track are not in the network, and a unit standing on a
running track through a long turn would block trains that the real terminus would not
— until its next trip's departure, and at least ``min_turnaround_s`` (the trip's first
``VehicleStop`` carries both). The traffic adapter reports that trip running from the
moment its unit arrived, at rest at its departure platform (netsim draws the unit's
auxiliaries there), and inserts it into SUMO when it is due (``vehicle.add`` on the
``<route id="turn:<trip>">`` written here, ``Deferred``; ``setBusStop`` for its stops,
which inside a ``<route>`` would count their ``until`` from the vehicle's departure). A
late arrival so delays the next trip by the turnaround, never less. The move through the
terminus throat is not driven.

* ``depart`` = the trip's departure (seconds since midnight, as SUMO's ``--begin``),
  ``departPos`` = the first stop point, no ``<stop>`` at the first station (the train
  simply starts there at its departure time).
* Every later timed stop is ``<stop trainStop=... arrival=... until=... duration=...>``
  (``until`` only where the timetable gives a departure); stations of the route that
  are not in the trip's stops are passed. The last stop has ``arrival`` and
  ``duration`` (its dwell, at least one second) and ``arrivalPos`` is the platform's
  start, so the vehicle leaves the simulation when that stop ends wherever on the
  platform SUMO accepted it as stopped.
* vType: ``carFollowModel="Krauss"`` with ``sigma=0``, generous ``accel`` (3 m/s²) and a
  short reaction time, so that netsim's own physics, imposed with ``setSpeed``, is not
  limited by SUMO's. Not ``Rail``: SUMO 1.28 aborts a Rail-model vehicle under
  ``--step-method.ballistic`` ("Anything else than semi implicit euler update is not
  yet implemented"), and ballistic stepping is what matches netsim's integration.
  ``decel`` = the larger of the pneumatic emergency deceleration and 1.5 × the service
  deceleration: with speedMode 31 a ``setSpeed`` cannot brake harder than ``decel`` in
  one step, and SUMO plans its own stop approach with it — at the service deceleration
  SUMO's stop curve lay above netsim's gradient-aware braking curve on rising track and
  braked trains early (measured on the metro). SUMO's braking for red signals uses it
  too, harder than a driver would: netsim books what SUMO takes away as a correction.
  ``emergencyDecel`` = ``decel`` × 1.25.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from netsim.scenario.line import Line
from netsim.scenario.rolling_stock import RollingStock
from netsim.scenario.schedule import Trip, Turn, running_track
from netsim.traffic.sumo.network import SumoNetwork

__all__ = [
    "Deferred",
    "VehicleInfo",
    "VehicleStop",
    "stop_times",
    "trip_track",
    "turn_release_s",
    "write_routes",
]

GENEROUS_POWER_KW = 40_000.0
GENEROUS_TRACTION_KN = 1_500.0
GENEROUS_ACCEL_M_PER_S2 = 3.0
#: Krauss's reaction time: small, so that SUMO's safe speed is close to a pure braking curve
REACTION_TIME_S = 0.1
#: a last stop dwells at least this long so that SUMO reports the train as stopped
MIN_LAST_DWELL_S = 1.0


@dataclass(frozen=True, slots=True)
class VehicleStop:
    stop_id: str
    station: str
    chainage_m: float  # the stop point: where the head of the stopped train is
    arrival_s: float | None  # None at the first stop
    departure_s: float | None  # None at the last stop, unless the unit turns there
    dwell_s: float


@dataclass(frozen=True, slots=True)
class Deferred:
    """A trip that departs when its unit has turned: inserted by the traffic adapter once
    the trip ``follows`` has left the simulation (and not before its own departure)."""

    follows: str
    route_id: str
    type_id: str
    depart_pos_m: float
    arrival_pos_m: float


@dataclass(frozen=True, slots=True)
class VehicleInfo:
    id: str
    track: int
    direction: int  # +1 up, −1 down
    departure_s: float
    stops: tuple[VehicleStop, ...]  # first station, timed stops, last station
    unit: str | None = None  # the circulation whose unit runs this trip
    deferred: Deferred | None = None  # set: departs when its unit has turned


def trip_track(trip: Trip, line: Line) -> int:
    """``Trip.track``, else the first track of the trip's direction, else a two-way one."""
    k = running_track(line, trip.track, trip.direction)
    if k is None:
        raise ValueError(f"trip {trip.id}: no track runs {trip.direction} or both ways")
    return k


def _vehicle_stops(trip: Trip, network: SumoNetwork, track: int, d: int) -> list[VehicleStop]:
    timed = {s.station: s for s in trip.stops}
    first, last = trip.route[0], trip.route[-1]
    out = []
    for station in trip.route:
        s = timed.get(station)
        if s is None and station not in (first, last):
            continue
        place = network.stop(station, track, d)
        arrival = None if station == first or s is None else s.arrival_s
        departure = trip.departure_s if station == first else None
        if s is not None and station not in (first, last):
            departure = s.departure_s
        dwell = 0.0 if s is None else s.dwell_s
        out.append(VehicleStop(place.id, station, place.chainage_m, arrival, departure, dwell))
    return out


def _vtype(root: ET.Element, vid: str, stock: RollingStock, units: int) -> None:
    service = stock.braking.service_deceleration_m_per_s2
    decel = max(stock.braking.pneumatic.emergency_deceleration_m_per_s2, 1.5 * service)
    emergency = 1.25 * decel
    ET.SubElement(
        root,
        "vType",
        id=vid,
        vClass="rail_electric",
        carFollowModel="Krauss",
        length=f"{stock.length_m * units:g}",
        maxSpeed=f"{stock.max_speed_kmh / 3.6:.4f}",
        accel=f"{GENEROUS_ACCEL_M_PER_S2:g}",
        decel=f"{decel:g}",
        emergencyDecel=f"{emergency:g}",
        mass=f"{stock.mass_kg * units:g}",
        minGap="0",
        sigma="0",
        tau=f"{REACTION_TIME_S:g}",
    )


def _stop_element(
    vehicle: ET.Element, stop: VehicleStop, *, last: bool, network_stop_id: str
) -> None:
    attrs = {"trainStop": network_stop_id}
    if stop.arrival_s is not None:
        attrs["arrival"] = f"{stop.arrival_s:g}"
    duration, until = stop_times(stop, last=last)
    if until is not None:
        attrs["until"] = f"{until:g}"
    attrs["duration"] = f"{duration:g}"
    ET.SubElement(vehicle, "stop", attrs)


def turn_release_s(info: VehicleInfo, arrived_s: float) -> float:
    """When a turned trip (``info.deferred``) may leave, its unit having arrived at
    ``arrived_s``: its departure, and at least the turnaround after (its first stop)."""
    first = info.stops[0]
    departure = arrived_s if first.departure_s is None else first.departure_s
    return max(departure, arrived_s + first.dwell_s)


def stop_times(stop: VehicleStop, *, last: bool) -> tuple[float, float | None]:
    """SUMO's ``duration`` and ``until`` (None: none) of a stop (after the first, or the
    first of a trip whose unit has just turned)."""
    return (max(stop.dwell_s, MIN_LAST_DWELL_S) if last else stop.dwell_s), stop.departure_s


def _turned(stops: list[VehicleStop], turn: Turn) -> list[VehicleStop]:
    """The first stop of a trip whose unit has just turned: it stands there the turnaround
    at least and until its departure."""
    first = stops[0]
    return [replace(first, dwell_s=max(first.dwell_s, turn.min_turnaround_s)), *stops[1:]]


def write_routes(
    trips: Sequence[Trip],
    network: SumoNetwork,
    line: Line,
    rolling_stock: Mapping[str, RollingStock],
    path: Path,
    *,
    turns: Sequence[Turn] = (),
) -> dict[str, VehicleInfo]:
    """Write the route file of ``trips`` to ``path`` (``turns``: the circulations' turns
    between them); return what netsim needs per vehicle."""
    root = ET.Element("routes")
    kinds = sorted({(t.rolling_stock, t.units) for t in trips})
    for name, units in kinds:
        _vtype(root, f"{name}_x{units}", rolling_stock[name], units)
    turn_after = {t.arriving: t for t in turns}
    turn_before = {t.departing: t for t in turns}
    routes_first: list[ET.Element] = []
    out: dict[str, VehicleInfo] = {}
    for trip in sorted(trips, key=lambda t: (t.departure_s, t.id)):
        track = trip_track(trip, line)
        d = 1 if trip.direction == "up" else -1
        if (track, d) not in network.routes:
            raise ValueError(f"trip {trip.id}: track {network.tracks[track]} does not run {d:+d}")
        stops = _vehicle_stops(trip, network, track, d)
        after, before = turn_after.get(trip.id), turn_before.get(trip.id)
        if before is not None:
            stops = _turned(stops, before)
        first = network.stops[stops[0].station, track, d]
        last = network.stops[stops[-1].station, track, d]
        chain = network.routes[track, d]
        edges = chain[chain.index(first.edge) : chain.index(last.edge) + 1]
        if not edges:
            raise ValueError(f"trip {trip.id}: {last.station} is not beyond {first.station}")
        type_id = f"{trip.rolling_stock}_x{trip.units}"
        deferred = None
        if before is None:
            parent = ET.SubElement(
                root,
                "vehicle",
                id=trip.id,
                type=type_id,
                depart=f"{trip.departure_s:g}",
                departPos=f"{first.end_pos_m:.3f}",
                departSpeed="0",
                arrivalPos=f"{last.start_pos_m:.3f}",
            )
            ET.SubElement(parent, "route", edges=" ".join(edges))
            for i, stop in enumerate(stops[1:], start=1):
                _stop_element(parent, stop, last=i == len(stops) - 1, network_stop_id=stop.stop_id)
        else:
            deferred = Deferred(
                before.arriving, f"turn:{trip.id}", type_id, first.end_pos_m, last.start_pos_m
            )
            # no stops in the route: SUMO would count their until from the vehicle's
            # departure; and before every vehicle: SUMO reads a route file as time goes on
            # (``--route-steps``) and must have read this route whenever the unit is due
            route = ET.Element("route", id=deferred.route_id, edges=" ".join(edges))
            root.insert(len(kinds) + len(routes_first), route)
            routes_first.append(route)
        link = after or before
        unit = None if link is None else link.unit
        out[trip.id] = VehicleInfo(
            trip.id, track, d, trip.departure_s, tuple(stops), unit=unit, deferred=deferred
        )
    ET.indent(root)
    Path(path).write_bytes(ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n")
    return out
