"""Braking distance and time against initial speed, for several rotating-mass factors.

Seed 001's Fig. 3–4. Every point is the case itself with a different ``from_kmh`` and
``rotating_mass_factor``, solved by the case's method (the simulation runs all
points of one factor as one vectorised batch).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.traffic.braking.case import BrakingCase, case_friction, case_resistance
from netsim.traffic.braking.curves import FloatArray
from netsim.traffic.braking.interval import braking_interval, case_preparation_time_s
from netsim.traffic.braking.methods import accelerations
from netsim.traffic.braking.motion import simulation_kappa
from netsim.traffic.braking.simulation import simulate_stops

__all__ = ["Sweep", "sweep_initial_speed", "sweep_speeds_kmh"]


@dataclass(frozen=True, slots=True)
class Sweep:
    """``distance_m[f, k]`` and ``time_s[f, k]`` for factor f and initial speed k (total values)."""

    speeds_kmh: FloatArray
    rotating_mass_factors: tuple[float, ...]
    distance_m: FloatArray
    time_s: FloatArray


def sweep_speeds_kmh(case: BrakingCase) -> FloatArray:
    """Initial speeds from ``plot.min_kmh`` up to the case's ``from_kmh`` (always included)."""
    low = case.plot.min_kmh
    if low <= case.to_kmh:
        low = case.to_kmh + case.plot.step_kmh
    speeds = np.arange(low, case.from_kmh, case.plot.step_kmh, dtype=np.float64)
    return np.append(speeds[speeds < case.from_kmh - 1e-9], case.from_kmh)


def _simulated(case: BrakingCase, speeds: FloatArray) -> tuple[FloatArray, FloatArray]:
    friction, resistance = case_friction(case), case_resistance(case)
    kappa = simulation_kappa(case.rotating_mass_factor, case.xi)
    on, off = accelerations(case, kappa, friction=friction, resistance=resistance)
    t_prep = np.array(
        [case_preparation_time_s(case.model_copy(update={"from_kmh": v})) for v in speeds]
    )
    batch = simulate_stops(
        speeds,
        preparation_time_s=t_prep,
        final_speed_kmh=case.to_kmh,
        accel_on=on,
        accel_off=off,
        time_step_s=case.simulation.time_step_s,
    )
    return batch.braking_distance_m + batch.preparation_distance_m, batch.braking_time_s + t_prep


def sweep_initial_speed(case: BrakingCase, factors: tuple[float, ...]) -> Sweep:
    """Total braking distance and time for every factor in ``factors`` and speed of the sweep."""
    speeds = sweep_speeds_kmh(case)
    distance = np.empty((len(factors), len(speeds)))
    time = np.empty_like(distance)
    for f, factor in enumerate(factors):
        variant = case.model_copy(update={"rotating_mass_factor": factor})
        if case.method == "simulation":
            distance[f], time[f] = _simulated(variant, speeds)
            continue
        for k, v in enumerate(speeds):
            result = braking_interval(variant.model_copy(update={"from_kmh": float(v)}))
            distance[f, k], time[f, k] = result.total_distance_m, result.total_time_s
    return Sweep(speeds, factors, distance, time)
