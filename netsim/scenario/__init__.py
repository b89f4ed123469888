"""Scenario files: the railway (line, rolling stock, power supply, timetable) as data.

``load_scenario(path)`` reads a YAML scenario with its includes, validates every
field and cross-reference and returns a frozen :class:`Scenario`, or raises
:class:`~netsim.errors.InputError` listing every problem with file, line and field.
"""

from __future__ import annotations

from typing import Any

from netsim.scenario.load import load_scenario
from netsim.scenario.model import Scenario, Simulation
from netsim.scenario.schedule import Trip, TripStop, expand_trips
from netsim.scenario.timetable import format_time, parse_time

__all__ = [
    "Scenario",
    "Simulation",
    "Trip",
    "TripStop",
    "describe",
    "expand_trips",
    "format_time",
    "load_scenario",
    "parse_time",
    "scenario_json_schema",
    "summary",
]


def scenario_json_schema() -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of the scenario format."""
    schema = Scenario.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "netsim scenario"
    return schema


def summary(sc: Scenario) -> str:
    """One line: what the scenario contains."""
    trips = expand_trips(sc.timetable, sc.line)
    ps = sc.power_supply
    return (
        f"{sc.line.length_m / 1000:.1f} km, {len(sc.line.tracks)} track(s), "
        f"{len(sc.line.stations)} stations, {len(ps.substations)} substations, "
        f"{len(ps.storage)} storage, {len(sc.rolling_stock)} rolling stock, {len(trips)} trips"
    )


def describe(sc: Scenario) -> str:
    """A few lines for a person: the line, its supply, its fleet and its day."""
    trips = expand_trips(sc.timetable, sc.line)
    ps = sc.power_supply
    first = format_time(min(t.departure_s for t in trips))
    last = format_time(max(t.departure_s for t in trips))
    up = sum(t.direction == "up" for t in trips)
    fleet = ", ".join(
        f"{k} ({(rs.tare_mass_t + rs.load_mass_t):g} t, {rs.max_speed_kmh:g} km/h)"
        for k, rs in sc.rolling_stock.items()
    )
    return "\n".join(
        [
            f"{sc.name}: {sc.line.name or sc.line.id}",
            f"  line     {sc.line.length_m / 1000:.1f} km, tracks "
            f"{', '.join(sc.line.track_ids())}, {len(sc.line.stations)} stations, "
            f"{sc.line.electrification.nominal_voltage_v:g} V DC",
            f"  supply   {len(ps.substations)} substations, {len(ps.paralleling_posts)} "
            f"paralleling posts, {len(ps.storage)} storage units",
            f"  fleet    {fleet}",
            f"  services {len(trips)} trips ({up} up, {len(trips) - up} down), departures "
            f"{first}–{last}; {len(sc.timetable.circulations)} circulations",
        ]
    )
