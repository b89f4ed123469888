"""Seed 001's braking-distance method: preparation distance + 10 km/h interval sums.

Each interval [v1 → v2] is braked at the constant deceleration that the specific
forces evaluated at one speed of the interval give (``evaluate_at``: the upper speed
v1 by default, which is what Table 2 does; or the mean or lower speed):

    ΔS = 500·(v1² − v2²) / (ξ·(1000·φ·ϑ + w + i))      m, v in km/h   (eq. 9)
    Δt = 2·ΔS / (v1 + v2)                               s, v in m/s

Δt follows from the same constant deceleration (ΔS is then exactly the mean speed of
the interval times Δt). The preparation phase is eq. (7)–(8), see ``preparation``.
"""

from __future__ import annotations

import math

import numpy as np

from netsim.traffic.braking.case import (
    BrakingCase,
    case_friction,
    case_resistance,
    specific_force_n_per_kn,
)
from netsim.traffic.braking.curves import FloatArray
from netsim.traffic.braking.motion import G_M_PER_S2, mean_deceleration_m_per_s2, xi_interval
from netsim.traffic.braking.preparation import preparation_distance_m, preparation_time_s
from netsim.traffic.braking.result import BrakingResult, IntervalTable

__all__ = [
    "braking_interval",
    "case_preparation_time_s",
    "interval_distances_m",
    "interval_edges_kmh",
]


def interval_edges_kmh(from_kmh: float, to_kmh: float, step_kmh: float) -> FloatArray:
    """Speeds from ``from_kmh`` down to ``to_kmh`` in steps; the last interval may be shorter."""
    count = max(1, math.ceil((from_kmh - to_kmh) / step_kmh - 1e-9))
    edges = from_kmh - step_kmh * np.arange(count + 1, dtype=np.float64)
    edges[-1] = to_kmh
    return edges


def interval_distances_m(
    upper_kmh: FloatArray, lower_kmh: FloatArray, force_n_per_kn: FloatArray, *, xi: float
) -> FloatArray:
    """Eq. (9): distance of each interval braked at the constant specific force given."""
    return np.asarray(
        500.0 * (upper_kmh**2 - lower_kmh**2) / (xi * force_n_per_kn), dtype=np.float64
    )


def case_preparation_time_s(case: BrakingCase) -> float:
    """t_h of the case: the override, or the empirical formula with φ at the initial speed."""
    if not case.include_preparation:
        return 0.0
    if case.preparation_time_s is not None:
        return float(case.preparation_time_s)
    phi = float(case_friction(case)(np.array([case.from_kmh]))[0])
    return preparation_time_s(
        case.brake_type,
        gradient_permille=case.gradient_permille,
        specific_brake_force_n_per_kn=1000.0 * phi * case.braking_ratio,
        axles=case.axles,
        auto_stop=case.auto_stop,
    )


def _evaluation_speeds(upper: FloatArray, lower: FloatArray, evaluate_at: str) -> FloatArray:
    if evaluate_at == "upper":
        return upper
    if evaluate_at == "lower":
        return lower
    return np.asarray(0.5 * (upper + lower), dtype=np.float64)


def braking_interval(case: BrakingCase) -> BrakingResult:
    """Braking distance and time of ``case`` by the interval method."""
    edges = interval_edges_kmh(case.from_kmh, case.to_kmh, case.step_kmh)
    upper, lower = edges[:-1], edges[1:]
    speeds = _evaluation_speeds(upper, lower, case.evaluate_at)
    friction, resistance = case_friction(case), case_resistance(case)
    phi, w = friction(speeds), resistance(speeds)
    force = specific_force_n_per_kn(speeds, case, friction=friction, resistance=resistance)
    if np.any(force <= 0.0):
        raise ValueError("the net braking force is not positive: the train cannot stop")
    xi = xi_interval(case.rotating_mass_factor, case.xi)
    distance = interval_distances_m(upper, lower, force, xi=xi)
    time = 2.0 * distance / ((upper + lower) / 3.6)
    t_prep = case_preparation_time_s(case)
    s_prep = preparation_distance_m(case.from_kmh, t_prep)
    actual = float(distance.sum())
    brake_j = float(np.sum(phi * case.braking_ratio * distance)) * case.mass_t * 1e3 * G_M_PER_S2
    return BrakingResult(
        method="interval",
        rotating_mass_factor=case.rotating_mass_factor,
        xi=xi,
        initial_speed_kmh=case.from_kmh,
        final_speed_kmh=case.to_kmh,
        intervals=IntervalTable(upper, lower, phi, w, distance, time),
        preparation_distance_m=s_prep,
        preparation_time_s=t_prep,
        actual_distance_m=actual,
        total_distance_m=actual + s_prep,
        total_time_s=float(time.sum()) + t_prep,
        mean_deceleration_m_per_s2=mean_deceleration_m_per_s2(
            initial_speed_kmh=case.from_kmh,
            final_speed_kmh=case.to_kmh,
            actual_distance_m=actual,
            gradient_permille=case.gradient_permille,
            rotating_mass_factor=case.rotating_mass_factor,
        ),
        brake_energy_mj=brake_j / 1e6,
    )
