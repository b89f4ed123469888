"""Warnings: scenarios that can run but probably do not say what was meant.

A service that never departs inside the simulated window, a train longer than a platform it
stops at, a driver who plans stops with more deceleration than the brakes give: each is
reported through ``warn(path, message)`` and the scenario still loads (``netsim validate``
prints the warnings and exits 0). The list is in docs/scenario.md ("Checks across fields").
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

from netsim.loading import PathKey
from netsim.scenario.line import DEFAULT_PLATFORM_LENGTH_M, Line
from netsim.scenario.model import Scenario
from netsim.scenario.power_checks import Add
from netsim.scenario.rolling_stock import RollingStock
from netsim.scenario.schedule import Trip, running_track, service_direction
from netsim.scenario.timetable import Service, format_time

__all__ = ["check_platforms", "check_rolling_stock", "check_window"]


def check_rolling_stock(warn: Add, base: PathKey, rs: RollingStock) -> None:
    """Braking the driver cannot get, auxiliaries that outdraw the traction."""
    braking = rs.braking
    planned = braking.service_deceleration_m_per_s2
    pneumatic = braking.pneumatic.service_deceleration_m_per_s2
    if braking.electric is None and planned > pneumatic:
        warn(
            (*base, "braking", "service_deceleration_m_per_s2"),
            f"the driver plans stops at {planned:g} m/s², but without an electric brake the "
            f"pneumatic service brake gives {pneumatic:g} m/s²: trains will overrun their stops",
        )
    if rs.auxiliary_power_w > rs.traction.max_power_w:
        warn(
            (*base, "auxiliary_power_w"),
            f"{rs.auxiliary_power_w:g} W of auxiliaries is more than the traction power "
            f"({rs.traction.max_power_w:g} W): a unit mistake?",
        )


def check_window(warn: Add, sc: Scenario, trips: Sequence[Trip]) -> None:
    """Services none of whose trips departs inside the simulated window (the engine runs
    the trips that depart in [start, end))."""
    t0, t1 = sc.simulation.start, sc.simulation.end
    departures: dict[str, list[float]] = defaultdict(list)
    for t in trips:
        departures[t.service].append(t.departure_s)
    window = f"{format_time(t0)}–{format_time(t1)}"
    for i, sv in enumerate(sc.timetable.services):
        times = departures.get(sv.id, [])
        if not times or any(t0 <= t < t1 for t in times):
            continue
        first, last = format_time(min(times)), format_time(max(times))
        when = (
            f"departs at {first}"
            if len(times) == 1
            else f"{len(times)} trips depart {first}–{last}"
        )
        warn(
            ("timetable", "services", i),
            f"service '{sv.id}' never runs: it {when}, outside the simulated window {window}",
        )


def _stations_stopped_at(sv: Service) -> list[str]:
    """First and last station and every timed stop, in route order (the engine's stops)."""
    timed = {s.station for s in sv.stops}
    last = len(sv.route) - 1
    return [st for k, st in enumerate(sv.route) if k in (0, last) or st in timed]


def _platform_length(line: Line, station: str, track: str) -> float | None:
    st = line.station(station)
    if st is None:
        return None
    given = next((p for p in st.platforms if p.track == track), None)
    return DEFAULT_PLATFORM_LENGTH_M if given is None else given.length_m


def check_platforms(warn: Add, sc: Scenario) -> None:
    """A train longer than the platform of a station it stops at (one warning per service)."""
    line = sc.line
    for i, sv in enumerate(sc.timetable.services):
        rs = sc.rolling_stock.get(sv.rolling_stock)
        k = running_track(line, sv.track, service_direction(sv, line))
        if rs is None or k is None:
            continue
        track = line.tracks[k].id
        length = rs.length_m * sv.units
        short = []
        for station in _stations_stopped_at(sv):
            platform = _platform_length(line, station, track)
            if platform is not None and length > platform:
                short.append(f"{station} ({platform:g} m)")
        if short:
            train = (
                f"{length:g} m"
                if sv.units == 1
                else f"{length:g} m ({sv.units} × {rs.length_m:g} m)"
            )
            warn(
                ("timetable", "services", i),
                f"service '{sv.id}': its {train} train is longer than the platform on track "
                f"'{track}' at {', '.join(short)}",
            )
