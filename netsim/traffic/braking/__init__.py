"""Braking distance calculator: the interval method of Abdullaev et al. (2024, the project's
seed 001) and a time-stepped simulation.

Public API::

    case = load_case("timetables/braking/kiss-table2-existing.yaml")
    result = solve(case)            # BrakingResult: intervals, distances, times
    print(format_table(case, result))
"""

from netsim.traffic.braking.case import BrakingCase, check_case, load_case
from netsim.traffic.braking.interval import braking_interval
from netsim.traffic.braking.methods import braking_simulation, solve
from netsim.traffic.braking.report import format_json, format_table
from netsim.traffic.braking.result import BrakingResult, IntervalTable

__all__ = [
    "BrakingCase",
    "BrakingResult",
    "IntervalTable",
    "braking_interval",
    "braking_simulation",
    "check_case",
    "format_json",
    "format_table",
    "load_case",
    "solve",
]
