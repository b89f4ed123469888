"""Integrate the equation of motion over one step and book the energy.

    m(1+γ)·dv/dt = F_T − F_B − R(v) − m·g·i_mean − m·g·c_mean       (seed 000 eq. 4)

Efforts are their exact means over the step (the lag is integrated analytically in
``prepare_efforts``), the gradient and curve terms are those ``observe`` read at the
predicted mid-step position (constant over the step), and the speed-dependent Davis
resistance is integrated with Heun's method (RK2). A
train that would reverse stops inside the step: the time of stop is interpolated with
the step's mean acceleration, so constant-deceleration stops are exact, and speeds
never go negative (a stopped train is held by its brakes).

The energy of every force is booked as (its step mean) × (distance of the step), the
same quantities the integrator used, so ΔKE equals the sum of the works to round-off.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.efforts import EffortPlan, StepContext
from netsim.traffic.fleet import Fleet
from netsim.traffic.forces import davis_resistance_n
from netsim.traffic.state import TrainState

__all__ = ["advance"]

FloatArray = NDArray[np.float64]


def advance(fleet: Fleet, state: TrainState, plan: EffortPlan, ctx: StepContext) -> FloatArray:
    """Move every train by ``plan.dt_s``; update state and ledger; return the distance, m."""
    dt = plan.dt_s
    m_inertial = fleet.inertial_mass_kg
    v0 = ctx.speed_m_per_s
    fixed = plan.traction_mean_n - plan.brake_mean_n - ctx.grade_force_n - ctx.curve_force_n
    r0 = ctx.resistance_n
    a0 = (fixed - r0) / m_inertial
    v_pred = np.maximum(v0 + a0 * dt, 0.0)
    r1 = davis_resistance_n(
        v_pred, fleet.davis_a_n, fleet.davis_b_n_per_m_per_s, fleet.davis_c_n_per_m_per_s2
    )
    r_mean = 0.5 * (r0 + r1)
    a_mean = (fixed - r_mean) / m_inertial
    v1 = v0 + a_mean * dt
    # a train that would reverse stops at t = v0/(−a_mean) inside the step
    t_move = np.where(v1 < 0.0, v0 / np.maximum(-a_mean, 1e-12), dt)
    v1 = np.maximum(v1, 0.0)
    ds = 0.5 * (v0 + v1) * t_move

    e = state.energy
    e.traction_wheel_j += plan.traction_mean_n * ds
    e.electric_brake_wheel_j += plan.electric_brake_mean_n * ds
    e.pneumatic_heat_j += plan.pneumatic_brake_mean_n * ds
    e.resistance_j += (r_mean + ctx.curve_force_n) * ds
    e.gradient_j += ctx.grade_force_n * ds
    _book_electrical(fleet, state, plan, ctx, ds)

    state.position_m += state.direction * ds
    state.acceleration_m_per_s2 = (v1 - v0) * (1.0 / dt)
    state.speed_m_per_s = v1
    state.efforts_n = plan.efforts_end_n
    state.electric_brake_n = plan.electric_brake_mean_n
    state.pneumatic_brake_n = plan.pneumatic_brake_mean_n
    state.time_s += dt
    return ds


def _book_electrical(
    fleet: Fleet, state: TrainState, plan: EffortPlan, ctx: StepContext, ds: FloatArray
) -> None:
    """Electrical side from the mechanical work actually done in the step (not from the
    start-of-step power the line was told): efficiencies as evaluated in the plan."""
    dt = plan.dt_s
    elec = plan.electrical
    wheel_t = plan.traction_mean_n * ds
    wheel_b = plan.electric_brake_mean_n * ds
    motor = wheel_t * elec.traction_chain
    generated = wheel_b * elec.brake_chain
    aux = fleet.auxiliary_power_w * dt
    net = motor - generated + aux
    e = state.energy
    if fleet.has_storage:
        storage = _storage_energy(fleet, state, net, dt)
        net = net - storage
        e.storage_discharge_j += np.maximum(storage, 0.0)
        e.storage_charge_j += np.maximum(-storage, 0.0)
    offered = np.maximum(-net, 0.0)
    e.line_traction_j += np.maximum(net, 0.0)
    e.regen_offered_j += offered
    if plan.line_limited:
        accepted = np.minimum(offered, plan.accepted_regen_w * dt)
        e.regen_accepted_j += accepted
        e.rheostat_j += offered - accepted
    else:
        e.regen_accepted_j += offered
    e.auxiliaries_j += aux
    e.conversion_loss_j += (motor - wheel_t) + (wheel_b - generated)


def _storage_energy(fleet: Fleet, state: TrainState, net_j: FloatArray, dt_s: float) -> FloatArray:
    """Storage energy of the step (electrical side, > 0 discharging) with the plan's policy;
    updates the state of charge."""
    cap = fleet.storage_capacity_j
    eff = fleet.storage_efficiency
    has = cap > 0
    available = np.maximum(state.storage_soc - fleet.storage_soc_min, 0.0) * cap * eff
    room = np.maximum(fleet.storage_soc_max - state.storage_soc, 0.0) * cap / eff
    limit = fleet.storage_max_power_w * dt_s
    discharge = np.minimum(np.minimum(np.maximum(net_j, 0.0), limit), available)
    charge = np.minimum(np.minimum(np.maximum(-net_j, 0.0), limit), room)
    safe_cap = np.where(has, cap, 1.0)
    state.storage_soc = state.storage_soc + np.where(
        has, (charge * eff - discharge / eff) / safe_cap, 0.0
    )
    out: FloatArray = discharge - charge
    return out
