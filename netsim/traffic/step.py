"""The train physics of a coupled step, in one compiled call on each side of the solve.

``plan_step`` is the sequence ``observe`` → ``drive`` → brakes held at a stop →
``prepare_efforts``, and the trains' line demand; ``move_step`` is
``apply_line_response`` → ``advance``, and the trains' new speeds (each stage documented
in its module). The engine calls them every step (``netsim.engine.loop``); the separate
functions remain the library's API. ``netsim.traffic.step_kernel`` has the compiled
sequences.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel, step_kernel
from netsim.traffic.driver import DriverState
from netsim.traffic.efforts import EffortPlan, ElectricalSplit, StepContext, electrical_args
from netsim.traffic.envelope import SpeedEnvelopes
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, TrainState

__all__ = ["HOLD_BRAKE", "move_args", "move_step", "plan_args", "plan_step"]

FloatArray = NDArray[np.float64]
#: the brake request of a train SUMO holds (at a stop, before its departure): the engine's
#: ``hold_brake``
HOLD_BRAKE = 1.0


def plan_step(  # noqa: PLR0917 (the stages' inputs, as observe, drive take them)
    fleet: Fleet,
    state: TrainState,
    profile: LineProfile,
    driver: DriverState,
    envelopes: SpeedEnvelopes,
    commands: Commands,
    *,
    dt_s: float,
    trains: NDArray[np.intp],
    stopped: NDArray[np.bool_],
    hold_brake: float,
) -> tuple[StepContext, EffortPlan, FloatArray]:
    """The step's context and effort plan of ``trains`` (slots), as ``observe``, ``drive``
    (into ``commands``), holding the trains ``stopped`` (``stopped[k]`` is ``trains[k]``'s:
    no traction, brake request ``hold_brake``) and ``prepare_efforts`` give them; and the
    line demand of each train of ``trains``, W (> 0 drawing, < 0 offering regeneration)."""
    ctx = StepContext(np.zeros((len(kernel.CTX_ROWS), fleet.n)))
    values = np.zeros((len(kernel.PLAN_ROWS), fleet.n))
    demand = np.empty(trains.size)
    dt = float(dt_s)
    step_kernel.plan(
        *plan_args(fleet, state, profile, driver, envelopes, commands, dt_s=dt, trains=trains,
                   stopped=stopped, hold_brake=hold_brake, ctx=ctx.values, plan=values,
                   demand=demand)
    )  # fmt: skip
    return ctx, EffortPlan(dt_s=dt, values=values, electrical=ElectricalSplit(values)), demand


def plan_args(  # noqa: PLR0917
    fleet: Fleet,
    state: TrainState,
    profile: LineProfile,
    driver: DriverState,
    envelopes: SpeedEnvelopes,
    commands: Commands,
    *,
    dt_s: float,
    trains: NDArray[np.intp],
    stopped: NDArray[np.bool_],
    hold_brake: float,
    ctx: FloatArray,
    plan: FloatArray,
    demand: FloatArray,
) -> tuple[Any, ...]:
    """``step_kernel.plan``'s arguments (its outputs: the context block ``ctx``, the plan's
    block ``plan``, one row per ``kernel.CTX_ROWS`` and ``PLAN_ROWS``, a column per slot,
    and ``demand``, an entry per train of ``trains``)."""
    table, n_current, inv_current, has_const, has_storage = electrical_args(fleet)
    dt = float(dt_s)
    return (
        ctx, plan, demand, trains, state.values, dt, fleet.per_train,
        fleet.speed_tables, fleet.row_offsets, fleet.n_speed, 1.0 / fleet.speed_step_m_per_s,
        profile.elevation_table, profile.curve_table, profile.has_curves, commands.fractions,
        commands.emergency, driver.mode, driver.envelope_row, driver.values,
        driver.active_slots, envelopes.node_values, 1.0 / envelopes.step_m,
        envelopes.index_shift, envelopes.n_nodes, fleet.lag_coefficients(dt), stopped,
        float(hold_brake), table, n_current, inv_current, has_const, has_storage,
    )  # fmt: skip


def move_args(
    fleet: Fleet,
    state: TrainState,
    plan: FloatArray,
    ctx: FloatArray,
    *,
    trains: NDArray[np.intp],
    speed: FloatArray,
    dt_s: float,
) -> tuple[Any, ...]:
    """``step_kernel.move``'s arguments but the line's answer (``step_kernel.move_line``
    takes them with it; ``speed``, an entry per train of ``trains``, is its output)."""
    table, n_current, inv_current, has_const, has_storage = electrical_args(fleet)
    return (
        speed, trains, plan, ctx, state.values, state.energy.values, fleet.per_train,
        fleet.row_offsets, table, n_current, inv_current, has_const, has_storage, float(dt_s),
    )  # fmt: skip


def move_step(
    fleet: Fleet,
    state: TrainState,
    plan: EffortPlan,
    ctx: StepContext,
    *,
    trains: NDArray[np.intp],
    line: tuple[FloatArray, FloatArray] | None,
) -> FloatArray:
    """``apply_line_response`` with the line's answer ``line`` = (pantograph voltage, power
    delivered: > 0 drawn, < 0 regeneration accepted; an entry per train of ``trains``), or
    none (an ideal supply: None), then ``advance``: the speed each train of ``trains`` ends
    the step with, m/s."""
    speed = np.empty(trains.size)
    voltage, power = (np.ascontiguousarray(a, np.float64) for a in line or (_NONE, _NONE))
    args = move_args(fleet, state, plan.values, ctx.values, trains=trains, speed=speed,
                     dt_s=plan.dt_s)  # fmt: skip
    full: tuple[Any, ...] = (*args[:7], line is not None, voltage, power, *args[7:])
    step_kernel.move(*full)
    if line is not None:
        plan.line_limited = True
    state.time_s += float(plan.dt_s)
    return speed


_NONE = np.zeros(0)
