"""Solve a braking case by either method; the simulation's case glue lives here."""

from __future__ import annotations

import numpy as np

from netsim.traffic.braking.case import BrakingCase, case_friction, case_resistance
from netsim.traffic.braking.curves import Curve, FloatArray
from netsim.traffic.braking.interval import (
    braking_interval,
    case_preparation_time_s,
    interval_edges_kmh,
)
from netsim.traffic.braking.motion import (
    G_M_PER_S2,
    KMH_PER_H_PER_M_PER_S2,
    mean_deceleration_m_per_s2,
    simulation_kappa,
)
from netsim.traffic.braking.result import BrakingResult, IntervalTable
from netsim.traffic.braking.simulation import Acceleration, StopBatch, simulate_stops

__all__ = ["accelerations", "braking_simulation", "solve"]


def accelerations(
    case: BrakingCase, kappa: FloatArray | float, *, friction: Curve, resistance: Curve
) -> tuple[Acceleration, Acceleration]:
    """dv/dt (m/s², v in m/s, t since brake onset) with brakes acting and not yet acting.

    With ``simulation.brake_build_up_s`` > 0 the brake force rises linearly from zero at
    the onset to its full value after that time.
    """

    build_up_s = case.simulation.brake_build_up_s

    def off(v: FloatArray, t: FloatArray) -> FloatArray:
        vk = v * 3.6
        return np.asarray(-kappa * (resistance(vk) + case.gradient_permille), dtype=np.float64)

    def on(v: FloatArray, t: FloatArray) -> FloatArray:
        vk = v * 3.6
        share = np.clip(t / build_up_s, 0.0, 1.0) if build_up_s > 0 else 1.0
        brake = 1000.0 * case.braking_ratio * friction(vk) * share
        return np.asarray(
            -kappa * (brake + resistance(vk) + case.gradient_permille), dtype=np.float64
        )

    return on, off


def _interval_table(
    batch: StopBatch, case: BrakingCase, *, friction: Curve, resistance: Curve
) -> tuple[IntervalTable, float]:
    """Split the recorded trajectory at the case's speed steps; means are distance-weighted."""
    assert batch.time_s is not None and batch.distance_m is not None and batch.speed_kmh is not None
    t, x, v = batch.time_s[:, 0], batch.distance_m[:, 0], batch.speed_kmh[:, 0]
    onset = float(v[0])
    nominal = interval_edges_kmh(case.from_kmh, case.to_kmh, case.step_kmh)
    edges = np.concatenate([[onset], nominal[1:][nominal[1:] < onset]])
    t_e = np.interp(-edges, -v, t)
    x_e = np.interp(-edges, -v, x)
    dx = np.diff(x)
    phi, w = friction(v), resistance(v)
    cum_phi = np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * dx)])
    cum_w = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * dx)])
    dist = np.diff(x_e)
    mean_phi = np.diff(np.interp(x_e, x, cum_phi)) / dist
    mean_w = np.diff(np.interp(x_e, x, cum_w)) / dist
    table = IntervalTable(edges[:-1], edges[1:], mean_phi, mean_w, dist, np.diff(t_e))
    return table, float(cum_phi[-1])


def braking_simulation(case: BrakingCase) -> BrakingResult:
    """Braking distance and time of ``case`` by time-stepped simulation."""
    friction, resistance = case_friction(case), case_resistance(case)
    kappa = simulation_kappa(case.rotating_mass_factor, case.xi)
    on, off = accelerations(case, kappa, friction=friction, resistance=resistance)
    t_prep = case_preparation_time_s(case)
    batch = simulate_stops(
        np.array([case.from_kmh]),
        preparation_time_s=np.array([t_prep]),
        final_speed_kmh=case.to_kmh,
        accel_on=on,
        accel_off=off,
        time_step_s=case.simulation.time_step_s,
        record=True,
    )
    table, phi_distance = _interval_table(batch, case, friction=friction, resistance=resistance)
    actual = float(batch.braking_distance_m[0])
    s_prep = float(batch.preparation_distance_m[0])
    onset = float(batch.onset_speed_kmh[0])
    brake_j = case.braking_ratio * phi_distance * case.mass_t * 1e3 * G_M_PER_S2
    return BrakingResult(
        method="simulation",
        rotating_mass_factor=case.rotating_mass_factor,
        xi=kappa * KMH_PER_H_PER_M_PER_S2,
        initial_speed_kmh=case.from_kmh,
        final_speed_kmh=case.to_kmh,
        intervals=table,
        preparation_distance_m=s_prep,
        preparation_time_s=t_prep,
        actual_distance_m=actual,
        total_distance_m=actual + s_prep,
        total_time_s=float(batch.braking_time_s[0]) + t_prep,
        mean_deceleration_m_per_s2=mean_deceleration_m_per_s2(
            initial_speed_kmh=onset,
            final_speed_kmh=case.to_kmh,
            actual_distance_m=actual,
            gradient_permille=case.gradient_permille,
            rotating_mass_factor=case.rotating_mass_factor,
        ),
        brake_energy_mj=brake_j / 1e6,
    )


def solve(case: BrakingCase) -> BrakingResult:
    """Run the case's ``method``."""
    if case.method == "simulation":
        return braking_simulation(case)
    return braking_interval(case)
