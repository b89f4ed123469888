"""Cross-field checks of a validated scenario: references, order, coverage, consistency.

Field-level checks live in the models; what needs more than one field — a station
that does not exist, ranges that overlap, a circulation that does not connect —
is checked here. Every problem is collected, none stops the others.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from typing import Protocol

from netsim.errors import Problem
from netsim.loading import Document, PathKey, format_path
from netsim.scenario.line import Line
from netsim.scenario.model import Scenario
from netsim.scenario.plausibility import check_platforms, check_rolling_stock, check_window
from netsim.scenario.power_checks import check_power_supply, check_train_limits
from netsim.scenario.schedule import Trip, expand_trips
from netsim.scenario.timetable import Stop, format_time

__all__ = ["check_scenario"]


class _Collector:
    def __init__(self, locate: Callable[[PathKey], Document]) -> None:
        self.locate = locate
        self.problems: list[Problem] = []

    def add(self, path: PathKey, message: str) -> None:
        doc = self.locate(path)
        self.problems.append(Problem(doc.file, format_path(path), message, doc.line_of(path)))

    def warn(self, path: PathKey, message: str) -> None:
        doc = self.locate(path)
        self.problems.append(
            Problem(doc.file, format_path(path), message, doc.line_of(path), "warning")
        )

    @property
    def errors(self) -> list[Problem]:
        return [p for p in self.problems if not p.is_warning]


def _duplicates(ids: Iterable[str]) -> set[str]:
    return {i for i, n in Counter(ids).items() if n > 1}


def _unique(c: _Collector, base: PathKey, ids: Sequence[str], what: str) -> None:
    dup = _duplicates(ids)
    for i, ident in enumerate(ids):
        if ident in dup:
            c.add((*base, i, "id"), f"duplicate {what} id '{ident}'")


def _track_refs(c: _Collector, path: PathKey, tracks: Sequence[str], known: set[str]) -> None:
    for i, t in enumerate(tracks):
        if t not in known:
            c.add((*path, i), f"unknown track '{t}' (tracks are: {', '.join(sorted(known))})")


def _track_ref(c: _Collector, path: PathKey, track: str, known: set[str]) -> None:
    if track not in known:
        c.add(path, f"unknown track '{track}' (tracks are: {', '.join(sorted(known))})")


def _within(c: _Collector, path: PathKey, value: float, length: float) -> None:
    if value > length:
        c.add(path, f"{value:g} m is beyond the end of the line ({length:g} m)")


class _Span(Protocol):
    @property
    def from_m(self) -> float: ...
    @property
    def to_m(self) -> float: ...


def _check_ranges(c: _Collector, name: str, ranges: Sequence[_Span], length: float) -> None:
    last_to, last_i = -1.0, -1
    for i, r in enumerate(ranges):
        frm, to = r.from_m, r.to_m
        _within(c, ("line", name, i, "to_m"), to, length)
        if frm < last_to:
            c.add(
                ("line", name, i, "from_m"),
                f"ranges must be in order and not overlap ({frm:g} m starts before "
                f"{name}[{last_i}] ends at {last_to:g} m)",
            )
        last_to, last_i = to, i


def _check_line(c: _Collector, line: Line) -> None:
    tracks = set(line.track_ids())
    _unique(c, ("line", "tracks"), [t.id for t in line.tracks], "track")
    _unique(c, ("line", "stations"), [s.id for s in line.stations], "station")
    _unique(c, ("line", "crossovers"), [x.id for x in line.crossovers], "crossover")
    for i, (a, b) in enumerate(zip(line.stations, line.stations[1:], strict=False)):
        if b.chainage_m <= a.chainage_m:
            c.add(
                ("line", "stations", i + 1, "chainage_m"),
                f"stations must be in order of increasing chainage ('{b.id}' at "
                f"{b.chainage_m:g} m after '{a.id}' at {a.chainage_m:g} m)",
            )
    for i, s in enumerate(line.stations):
        _within(c, ("line", "stations", i, "chainage_m"), s.chainage_m, line.length_m)
        for j, p in enumerate(s.platforms):
            _track_ref(c, ("line", "stations", i, "platforms", j, "track"), p.track, tracks)
            if not 0 <= p.stop_position_m <= line.length_m:
                c.add(
                    ("line", "stations", i, "platforms", j, "stop_position_m"),
                    f"stop position {p.stop_position_m:g} m is outside the line "
                    f"(0–{line.length_m:g} m)",
                )
    _check_ranges(c, "gradients", line.gradients, line.length_m)
    _check_ranges(c, "curves", line.curves, line.length_m)
    _check_speed_limits(c, line, tracks)
    if line.signals.positions_m is not None:
        for track, positions in line.signals.positions_m.items():
            if track not in tracks:
                c.add(("line", "signals", "positions_m", track), f"unknown track '{track}'")
            for j, (x0, x1) in enumerate(itertools.pairwise(positions)):
                if x1 <= x0:
                    c.add(
                        ("line", "signals", "positions_m", track, j + 1),
                        f"signal positions must increase ({x1:g} m after {x0:g} m)",
                    )
            for j, x in enumerate(positions):
                _within(c, ("line", "signals", "positions_m", track, j), x, line.length_m)
    for i, xo in enumerate(line.crossovers):
        _track_ref(c, ("line", "crossovers", i, "from_track"), xo.from_track, tracks)
        _track_ref(c, ("line", "crossovers", i, "to_track"), xo.to_track, tracks)
        _within(c, ("line", "crossovers", i, "chainage_m"), xo.chainage_m, line.length_m)


def _check_speed_limits(c: _Collector, line: Line, tracks: set[str]) -> None:
    for i, lim in enumerate(line.speed_limits):
        _within(c, ("line", "speed_limits", i, "to_m"), lim.to_m, line.length_m)
        if lim.tracks is not None:
            _track_refs(c, ("line", "speed_limits", i, "tracks"), lim.tracks, tracks)
    for track in sorted(tracks):
        spans = sorted(
            (lim.from_m, lim.to_m)
            for lim in line.speed_limits
            if lim.tracks is None or track in lim.tracks
        )
        reach = 0.0
        for frm, to in spans:
            if frm > reach:
                break
            reach = max(reach, to)
        if reach < line.length_m:
            c.add(
                ("line", "speed_limits"),
                f"speed limits of track '{track}' do not cover the line: nothing given from "
                f"{reach:g} m (the line is {line.length_m:g} m long)",
            )


def _check_power(c: _Collector, sc: Scenario) -> None:
    lengths = dict.fromkeys(sc.line.track_ids(), sc.line.length_m)
    nominal = sc.line.electrification.nominal_voltage_v
    check_power_supply(c.add, sc.power_supply, lengths, nominal, warn=c.warn)


def _check_rolling_stock(c: _Collector, sc: Scenario) -> None:
    nominal = sc.line.electrification.nominal_voltage_v
    for rs_id, rs in sc.rolling_stock.items():
        check_train_limits(
            c.add, c.warn, ("rolling_stock", rs_id),
            max_field="max_regen_voltage_v", max_v=rs.max_regen_voltage_v,
            table=rs.traction_current_limitation, ps=sc.power_supply, nominal=nominal,
        )  # fmt: skip
        check_rolling_stock(c.warn, ("rolling_stock", rs_id), rs)


def _check_services(c: _Collector, sc: Scenario) -> None:
    line = sc.line
    stations = {s.id: s for s in line.stations}
    tracks = {t.id: t for t in line.tracks}
    for i, sv in enumerate(sc.timetable.services):
        base = ("timetable", "services", i)
        if sv.rolling_stock not in sc.rolling_stock:
            known = ", ".join(sorted(sc.rolling_stock))
            c.add(
                (*base, "rolling_stock"),
                f"unknown rolling stock '{sv.rolling_stock}' (known: {known})",
            )
        chain = []
        for j, st in enumerate(sv.route):
            if st not in stations:
                c.add((*base, "route", j), f"unknown station '{st}'")
            else:
                chain.append(stations[st].chainage_m)
        if len(chain) == len(sv.route):
            up = chain[-1] > chain[0]
            steps = itertools.pairwise(chain)
            if not all((b > a) if up else (b < a) for a, b in steps):
                c.add(
                    (*base, "route"),
                    "route must run in one direction along the line "
                    "(station chainages must all increase or all decrease)",
                )
            direction = "up" if up else "down"
            if sv.track is not None and sv.track in tracks:
                allowed = tracks[sv.track].direction
                if allowed not in ("both", direction):
                    c.add(
                        (*base, "track"),
                        f"track '{sv.track}' runs {allowed}, the service runs {direction}",
                    )
            elif sv.track is None and not any(
                t.direction in ("both", direction) for t in line.tracks
            ):
                c.add((*base, "track"), f"no track runs {direction}; name one")
        if sv.track is not None and sv.track not in tracks:
            c.add((*base, "track"), f"unknown track '{sv.track}'")
        _check_stops(c, base, sv.route, sv.departure, sv.stops)


def _check_stops(
    c: _Collector, base: PathKey, route: Sequence[str], departure: float, stops: Sequence[Stop]
) -> None:
    position = {st: k for k, st in enumerate(route)}
    last_index, last_time = -1, departure
    for j, stop in enumerate(stops):
        station = stop.station
        if station not in position:
            c.add((*base, "stops", j, "station"), f"station '{station}' is not on the route")
            continue
        if station == route[0] and stop.departure is not None and stop.departure != departure:
            c.add(
                (*base, "stops", j, "departure"),
                f"the first station's departure ({format_time(stop.departure)}) differs from "
                f"the service's departure ({format_time(departure)})",
            )
        if position[station] <= last_index:
            c.add((*base, "stops", j, "station"), "stops must follow the order of the route")
        last_index = position[station]
        for key, t in (("arrival", stop.arrival), ("departure", stop.departure)):
            if t is None:
                continue
            if t < last_time:
                c.add((*base, "stops", j, key), "times must not decrease along the route")
            last_time = t


def _check_circulations(c: _Collector, sc: Scenario, trips: Sequence[Trip]) -> None:
    by_id = {t.id: t for t in trips}
    stations = {s.id: s for s in sc.line.stations}
    used: dict[str, str] = {}
    for i, circ in enumerate(sc.timetable.circulations):
        base = ("timetable", "circulations", i)
        for j, sid in enumerate(circ.services):
            if sid not in by_id:
                c.add((*base, "services", j), f"unknown service '{sid}'")
            elif sid in used:
                c.add(
                    (*base, "services", j),
                    f"service '{sid}' is already in circulation '{used[sid]}'",
                )
            else:
                used[sid] = circ.id
        pairs = zip(circ.services, circ.services[1:], strict=False)
        for j, (a_id, b_id) in enumerate(pairs):
            a, b = by_id.get(a_id), by_id.get(b_id)
            if a is None or b is None:
                continue
            where = (*base, "services", j + 1)
            if a.route[-1] != b.route[0]:
                c.add(
                    where, f"'{b_id}' starts at '{b.route[0]}' but '{a_id}' ends at '{a.route[-1]}'"
                )
                continue
            if a.rolling_stock != b.rolling_stock:
                c.add(where, f"'{a_id}' and '{b_id}' use different rolling stock")
            terminus = stations.get(a.route[-1])
            if terminus is not None and a.direction != b.direction and not terminus.turnback:
                c.add(where, f"reversing at '{terminus.id}', which has no turnback")
            arrival = a.arrival_s if a.arrival_s is not None else a.departure_s
            if b.departure_s < arrival + circ.min_turnaround_s:
                c.add(
                    where,
                    f"'{b_id}' departs at {format_time(b.departure_s)}, but '{a_id}' arrives "
                    f"at {format_time(arrival)} and needs min_turnaround_s = "
                    f"{circ.min_turnaround_s:g} s to turn",
                )


def check_scenario(sc: Scenario, locate: Callable[[PathKey], Document]) -> list[Problem]:
    """Every cross-field problem of a scenario whose fields are individually valid: errors,
    then (once the references hold) warnings (``Problem.is_warning``)."""
    c = _Collector(locate)
    _check_line(c, sc.line)
    _check_power(c, sc)
    _check_rolling_stock(c, sc)
    _check_services(c, sc)
    if not c.errors:
        trips = expand_trips(sc.timetable, sc.line)
        dup = _duplicates(t.id for t in trips)
        for d in sorted(dup):
            c.add(
                ("timetable", "services"), f"service id '{d}' occurs twice after expanding repeats"
            )
        _check_circulations(c, sc, trips)
        check_window(c.warn, sc, trips)
        check_platforms(c.warn, sc)
    return c.problems
