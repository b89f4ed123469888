"""From the state and the driver's requests to the efforts and electrical power of one step.

``observe`` evaluates everything that depends only on the state at the start of the
step (limits at the current speed, resistance, gradient); the driver reads it, then
``prepare_efforts`` turns requests into applied efforts through the first-order lag,
blends the braking effort and computes what each train asks of the line.

Both are thin wrappers around the compiled ``kernel`` (the implementation): a
``StepContext`` and an ``EffortPlan`` are each one (rows, n) block of values, and their
named quantities are row views of it (writes go through).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, Rows, TrainState

__all__ = ["EffortPlan", "ElectricalSplit", "StepContext", "observe", "prepare_efforts"]

FloatArray = NDArray[np.float64]


def _ctx(name: str, count: int = 1) -> Rows:
    return Rows(kernel.CTX_ROWS, name, count)


def _plan(name: str, count: int = 1) -> Rows:
    return Rows(kernel.PLAN_ROWS, name, count)


@dataclass(frozen=True, slots=True)
class StepContext:
    """Start-of-step quantities shared by the driver and the physics (all N or W per train),
    rows ``kernel.CTX_ROWS`` of ``values``."""

    values: FloatArray

    traction_max_n = _ctx("traction_max_n")
    brake_max_service_n = _ctx("brake_max_service_n")
    brake_max_emergency_n = _ctx("brake_max_emergency_n")
    electric_brake_max_n = _ctx("electric_brake_max_n")
    mechanical_efficiency = _ctx("mechanical_efficiency")
    speed_m_per_s = _ctx("speed_m_per_s")
    resistance_n = _ctx("resistance_n")  # Davis at the start speed
    grade_force_n = _ctx("grade_force_n")  # m·g·i_mean, > 0 uphill
    curve_force_n = _ctx("curve_force_n")  # m·g·c_mean, ≥ 0
    passive_n = _ctx("passive_n")  # resistance + grade + curve: decelerates a coasting train
    mean_elevation_m = _ctx("mean_elevation_m")

    effort_max_n = _ctx("traction_max_n", 2)  # (2, n): traction, service braking maximum


def observe(
    fleet: Fleet,
    state: TrainState,
    profile: LineProfile,
    *,
    dt_s: float = 0.0,
    trains: NDArray[np.intp] | None = None,
) -> StepContext:
    """Start-of-step limits and forces. The gradient and curve terms are read with the
    head at the mid-step position predicted from the current speed (x + d·v·dt/2), which
    makes the gradient work second-order accurate across gradient changes; ``dt_s = 0``
    reads them where the train is. Speed-dependent limits (P/v, adhesion) are read at the
    mid-step speed extrapolated with the last step's acceleration, for the same reason.
    ``trains``: the slots to evaluate (all if None; the others' columns are 0)."""
    ctx = StepContext(np.zeros((len(kernel.CTX_ROWS), fleet.n)))
    kernel.observe(
        ctx.values, fleet.trains_or_all(trains), state.values, float(dt_s), fleet.per_train,
        fleet.speed_tables, fleet.row_offsets, fleet.n_speed, 1.0 / fleet.speed_step_m_per_s,
        profile.elevation_table, profile.curve_table, profile.has_curves,
    )  # fmt: skip
    return ctx


@dataclass(frozen=True, slots=True)
class ElectricalSplit:
    """Electrical powers of one step, W (all ≥ 0 except ``storage_w``: > 0 discharging);
    rows of the plan's ``values``."""

    values: FloatArray

    motor_w = _plan("motor_w")  # drawn by the traction converters
    generated_w = _plan("generated_w")  # returned by the converters while braking
    storage_w = _plan("storage_w")
    line_draw_w = _plan("line_draw_w")
    regen_offered_w = _plan("regen_offered_w")
    electrical_efficiency_traction = _plan("electrical_efficiency_traction")
    electrical_efficiency_brake = _plan("electrical_efficiency_brake")
    traction_chain = _plan("traction_chain")  # 1/(η_m·η_e): pantograph per wheel, traction
    brake_chain = _plan("brake_chain")  # η_m·η_e: pantograph per wheel, electric braking


@dataclass(slots=True)
class EffortPlan:
    """Efforts of one step (means over the step and end values after the lag), and the
    electrical demand (rows ``kernel.PLAN_ROWS`` of ``values``); ``apply_line_response``
    may reduce traction and electric braking."""

    dt_s: float
    values: FloatArray
    electrical: ElectricalSplit
    line_limited: bool = False  # set by apply_line_response

    traction_mean_n = _plan("traction_mean_n")
    brake_mean_n = _plan("brake_mean_n")
    electric_brake_mean_n = _plan("electric_brake_mean_n")
    pneumatic_brake_mean_n = _plan("pneumatic_brake_mean_n")
    pneumatic_max_n = _plan("pneumatic_max_n")
    accepted_regen_w = _plan("accepted_regen_w")  # what the line takes at most (inf: ideal)

    efforts_mean_n = _plan("traction_mean_n", 2)  # (2, n): traction, total brake; step means
    efforts_end_n = _plan("traction_end_n", 2)  # (2, n): the same at the end of the step


def electrical_args(fleet: Fleet) -> tuple[Any, ...]:
    """The kernel arguments of the power chain (efficiency tables, storage)."""
    return (
        fleet.electrical_efficiency,
        fleet.n_current,
        1.0 / fleet.current_step_a,
        fleet.electrical_efficiency_constant is not None,
        fleet.any_storage,
    )


def prepare_efforts(
    fleet: Fleet,
    state: TrainState,
    ctx: StepContext,
    commands: Commands,
    *,
    dt_s: float,
    trains: NDArray[np.intp] | None = None,
) -> EffortPlan:
    """Requested fractions (clipped to 0..1) → effort targets → lagged efforts → blending
    → electrical demand.

    Traction and braking efforts follow their targets with the first-order lag of
    time constant τ (seed 000), integrated exactly over the step; the applied effort
    never exceeds the limit at this speed (adhesion, P/v, table). Blending, after the
    lag: electric_first (all electric up to its effort/power limit, the rest pneumatic),
    proportional (both brakes at the same fraction of their own maximum), pneumatic_only
    (compiled with a zero electric limit). The power chain: seed 000 eq. 6,
    W_e = W_aux + W_storage + W_line, P_motor = P_wheel/(η_m·η_e) in traction and
    P_gen = P_wheel·η_m·η_e in braking, η_e at the current estimated from the last
    pantograph voltage; on-board storage first, within its power and charge limits.
    ``trains``: the slots to plan (all if None; the others' columns are 0).
    """
    values = np.zeros((len(kernel.PLAN_ROWS), fleet.n))
    table, n_current, inv_step, has_const, has_storage = electrical_args(fleet)
    kernel.prepare(
        values, fleet.trains_or_all(trains), ctx.values, commands.fractions,
        commands.emergency, state.values, fleet.per_train, fleet.lag_coefficients(dt_s), table,
        fleet.row_offsets, n_current, inv_step, has_const, has_storage, float(dt_s),
    )  # fmt: skip
    return EffortPlan(dt_s=dt_s, values=values, electrical=ElectricalSplit(values))
