"""Text table (laid out like Table 2 of Abdullaev et al. 2024) and JSON of a braking result.

Output names the interval method by its paper (:data:`INTERVAL_METHOD`), never by the
project's internal number for it ("seed 001").
"""

from __future__ import annotations

import json

from netsim.text import fixed
from netsim.traffic.braking.case import BrakingCase
from netsim.traffic.braking.result import BrakingResult

__all__ = [
    "INTERVAL_METHOD",
    "format_comparison",
    "format_comparison_json",
    "format_json",
    "format_table",
]

#: the paper of the interval method, its friction and resistance formulas and Table 2
INTERVAL_METHOD = "Abdullaev, Huseynov, Elyazov & Abdullaev (2024), EUREKA: Physics and Engineering"
_INTERVAL_SHORT = "Abdullaev et al. (2024)"

_EVALUATED = {
    "upper": "φ, w at the upper speed of each interval",
    "mean": "φ, w at the mean speed of each interval",
    "lower": "φ, w at the lower speed of each interval",
}


def _method_line(case: BrakingCase, result: BrakingResult) -> str:
    if result.method == "simulation":
        dt = case.simulation.time_step_s
        how = f"time-stepped RK4, dt = {dt:g} s; φ, w distance-weighted means"
    else:
        how = f"{_INTERVAL_SHORT}; {_EVALUATED[case.evaluate_at]}"
    return (
        f"method: {result.method} ({how}); 1+γ = {result.rotating_mass_factor:g}, "
        f"ξ = {result.xi:.2f} (km/h)/h per N/kN, ϑ = {case.braking_ratio:g}, "
        f"i = {case.gradient_permille:g} ‰"
    )


def format_table(case: BrakingCase, result: BrakingResult) -> str:
    """Per-interval table and totals, for a terminal."""
    lines = []
    if case.name:
        lines.append(case.name)
    lines.append(_method_line(case, result))
    lines.append("")
    lines.append(
        f"{'φ_kh':>7} {'w_os N/kN':>10} {'v_b km/h':>9} {'v_s km/h':>9} {'ΔS m':>9} {'Δt s':>7}"
    )
    for row in result.intervals.rows():
        lines.append(
            f"{row['friction']:7.4f} {row['resistance_n_per_kn']:10.3f} {row['from_kmh']:9.1f} "
            f"{row['to_kmh']:9.1f} {row['distance_m']:9.3f} {row['time_s']:7.2f}"
        )
    if case.include_preparation:
        prep = (
            f"t_h = {result.preparation_time_s:.2f} s, S_i = {result.preparation_distance_m:.2f} m"
        )
    else:
        prep = "not included (include_preparation: false)"
    lines += [
        "",
        f"preparation                      {prep}",
        f"actual braking distance S_h      {result.actual_distance_m:10.2f} m",
        f"total braking distance S_t       {result.total_distance_m:10.2f} m",
        f"total braking time               {result.total_time_s:10.2f} s",
        f"mean deceleration (eq. 13)       {result.mean_deceleration_m_per_s2:10.3f} m/s²",
        f"energy absorbed by the brakes    {result.brake_energy_mj:10.1f} MJ",
    ]
    return "\n".join(lines)


def format_json(case: BrakingCase, result: BrakingResult) -> str:
    data = {"case": case.name, **result.to_json()}
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False)


_COMPARED = (
    ("preparation_distance_m", "preparation distance S_i", "m"),
    ("preparation_time_s", "preparation time t_h", "s"),
    ("actual_distance_m", "actual braking distance S_h", "m"),
    ("total_distance_m", "total braking distance S_t", "m"),
    ("total_time_s", "total braking time", "s"),
    ("mean_deceleration_m_per_s2", "mean deceleration (eq. 13)", "m/s²"),
    ("brake_energy_mj", "energy absorbed by the brakes", "MJ"),
)


def format_comparison(case: BrakingCase, interval: BrakingResult, simulated: BrakingResult) -> str:
    """Both methods side by side, with the simulation's difference to the interval method."""
    lines = [case.name] if case.name else []
    lines.append(f"{'':32} {'interval':>11} {'simulation':>11} {'difference':>11} {'':>8}")
    first = interval.to_json()
    second = simulated.to_json()
    for key, label, unit in _COMPARED:
        a, b = float(first[key]), float(second[key])
        rel = f"{fixed(100 * (b - a) / a, 2, sign=True):>7} %" if a else ""
        diff = fixed(b - a, 3, sign=True)
        lines.append(f"{label:32} {a:11.3f} {b:11.3f} {diff:>11} {unit:5} {rel}")
    return "\n".join(lines)


def format_comparison_json(
    case: BrakingCase, interval: BrakingResult, simulated: BrakingResult
) -> str:
    data = {"case": case.name, "interval": interval.to_json(), "simulation": simulated.to_json()}
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False)
