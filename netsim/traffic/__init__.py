"""Traffic: train longitudinal dynamics and driving, compiled loops over all trains.

See docs/dynamics.md. The step, in the order the engine calls it::

    ctx = observe(fleet, state, profile, dt_s=dt)
    drive(fleet, state, ctx, driver, envelopes, dt_s=dt, out=commands)
    plan = prepare_efforts(fleet, state, ctx, commands, dt_s=dt)
    apply_line_response(fleet, state, plan, ctx, pantograph_voltage_v=..., accepted_regen_w=...)
    advance(fleet, state, plan, ctx)
"""

from netsim.traffic.driver import (
    SIGNAL_SLOT,
    STOP_SLOT,
    DriverAction,
    DriverMode,
    DriverState,
    drive,
    driver_actions,
    new_driver,
    reverse_trains,
    set_target,
)
from netsim.traffic.efforts import EffortPlan, StepContext, observe, prepare_efforts
from netsim.traffic.envelope import EnvelopeSpec, SpeedEnvelopes, build_envelopes
from netsim.traffic.fleet import Blending, Fleet, compile_fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile, profile_from_line
from netsim.traffic.motion import advance
from netsim.traffic.simulate import LineResponse, StepResult, step
from netsim.traffic.state import Commands, EnergyLedger, TrainState, new_state, sync_from_sumo

__all__ = [
    "SIGNAL_SLOT",
    "STOP_SLOT",
    "Blending",
    "Commands",
    "DriverAction",
    "DriverMode",
    "DriverState",
    "EffortPlan",
    "EnergyLedger",
    "EnvelopeSpec",
    "Fleet",
    "LineProfile",
    "LineResponse",
    "SpeedEnvelopes",
    "StepContext",
    "StepResult",
    "TrainState",
    "advance",
    "apply_line_response",
    "build_envelopes",
    "compile_fleet",
    "drive",
    "driver_actions",
    "new_driver",
    "new_state",
    "observe",
    "prepare_efforts",
    "profile_from_line",
    "reverse_trains",
    "set_target",
    "step",
    "sync_from_sumo",
]
