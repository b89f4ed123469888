"""One step of driver + physics, in the order the engine runs it.

    ctx  = observe(fleet, state, profile)                       start-of-step quantities
    drive(fleet, state, ctx, driver, envelopes, dt_s, out=cmd)  requests (skip: own commands)
    plan = prepare_efforts(fleet, state, ctx, cmd, dt_s)        efforts + line demand
    line(plan) -> (voltage, accepted regen[, delivered])        power solver (optional)
    apply_line_response(fleet, state, plan, ctx, ...)           what the line allows
    advance(fleet, state, plan, ctx)                            motion + energy ledger

Without a ``line`` the supply is ideal: the voltage stays, all regeneration is accepted.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.driver import DriverState, drive
from netsim.traffic.efforts import EffortPlan, StepContext, observe, prepare_efforts
from netsim.traffic.envelope import SpeedEnvelopes
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.state import Commands, TrainState

__all__ = ["LineResponse", "StepResult", "step"]

FloatArray = NDArray[np.float64]
#: the power solver seen from the trains: plan → (pantograph voltage V, accepted regen W)
#: or (voltage, accepted regen, delivered power W)
LineResponse = Callable[[EffortPlan, TrainState], tuple[FloatArray, ...]]


@dataclass(slots=True)
class StepResult:
    context: StepContext
    plan: EffortPlan
    distance_m: FloatArray


def step(
    fleet: Fleet,
    state: TrainState,
    profile: LineProfile,
    *,
    dt_s: float,
    commands: Commands,
    driver: DriverState | None = None,
    envelopes: SpeedEnvelopes | None = None,
    line: LineResponse | None = None,
) -> StepResult:
    """Advance every train by ``dt_s``. With ``driver`` and ``envelopes`` the driver fills
    ``commands``; otherwise ``commands`` are used as given."""
    ctx = observe(fleet, state, profile, dt_s=dt_s)
    if driver is not None:
        if envelopes is None:
            raise ValueError("a driver needs envelopes")
        drive(fleet, state, ctx, driver, envelopes, dt_s=dt_s, out=commands)
    plan = prepare_efforts(fleet, state, ctx, commands, dt_s=dt_s)
    if line is not None:
        answer = line(plan, state)
        apply_line_response(
            fleet,
            state,
            plan,
            ctx,
            pantograph_voltage_v=answer[0],
            accepted_regen_w=answer[1],
            delivered_power_w=answer[2] if len(answer) > 2 else None,
        )
    distance = advance(fleet, state, plan, ctx)
    return StepResult(ctx, plan, distance)
