"""The train physics of a coupled step before the power solve, in one compiled call.

``plan_step`` is the sequence ``observe`` → ``drive`` → brakes held at a stop →
``prepare_efforts`` (each documented in its module), and the trains' line demand; the
engine calls it every step (``netsim.engine.loop``), the separate functions remain the
library's API. ``netsim.traffic.plan_kernel`` has the compiled sequence.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel, plan_kernel
from netsim.traffic.driver import DriverState
from netsim.traffic.efforts import EffortPlan, ElectricalSplit, StepContext, electrical_args
from netsim.traffic.envelope import SpeedEnvelopes
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, TrainState

__all__ = ["plan_step"]

FloatArray = NDArray[np.float64]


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
    table, n_current, inv_current, has_const, has_storage = electrical_args(fleet)
    dt = float(dt_s)
    plan_kernel.plan(
        ctx.values, values, demand, trains, state.values, dt, fleet.per_train,
        fleet.speed_tables, fleet.row_offsets, fleet.n_speed, 1.0 / fleet.speed_step_m_per_s,
        profile.elevation_table, profile.curve_table, profile.has_curves, commands.fractions,
        commands.emergency, driver.mode, driver.envelope_row, driver.values,
        driver.active_slots, envelopes.node_values, 1.0 / envelopes.step_m,
        envelopes.index_shift, envelopes.n_nodes, fleet.lag_coefficients(dt), stopped,
        float(hold_brake), table, n_current, inv_current, has_const, has_storage,
    )  # fmt: skip
    return ctx, EffortPlan(dt_s=dt, values=values, electrical=ElectricalSplit(values)), demand
