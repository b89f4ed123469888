"""Voltage coupling: what the line's answer means for the efforts a train can apply.

The engine calls, each step: ``observe`` → driver → ``prepare_efforts`` (gives each
train's demand: ``plan.electrical.line_draw_w`` and ``regen_offered_w``) → power
solver → :func:`apply_line_response` → ``advance``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.efforts import EffortPlan, StepContext, electrical_split
from netsim.traffic.fleet import Fleet
from netsim.traffic.forces import grid_lookup
from netsim.traffic.state import TrainState

__all__ = ["apply_line_response", "traction_power_fraction"]

FloatArray = NDArray[np.float64]


def traction_power_fraction(fleet: Fleet, pantograph_voltage_v: FloatArray) -> FloatArray:
    """Share of the requested traction power allowed at this voltage (current limitation)."""
    return grid_lookup(
        fleet.traction_power_fraction,
        fleet.voltage_row_offset,
        fleet.n_voltage,
        fleet.voltage_step_v,
        pantograph_voltage_v,
    )


def apply_line_response(
    fleet: Fleet,
    state: TrainState,
    plan: EffortPlan,
    ctx: StepContext,
    *,
    pantograph_voltage_v: FloatArray,
    accepted_regen_w: FloatArray,
    delivered_power_w: FloatArray | None = None,
) -> FloatArray:
    """Reduce ``plan`` in place to what the line allows; return the power burned on board, W.

    - Traction: scaled by the current-limitation share at ``pantograph_voltage_v`` and,
      if given, so that the pantograph draw falls to ``delivered_power_w`` (the power the
      line delivered), the shortfall taken from the traction motors alone.
    - Regeneration the line refused (offered − accepted) is burned in the on-board
      rheostat up to its rating; beyond that the electric brake is cut and the pneumatic
      brake tops up by the same effort, so the train still brakes as requested (as far
      as the pneumatic brake's maximum allows).
    The voltage is kept in ``state`` for next step's electrical-efficiency estimate.
    """
    np.copyto(state.pantograph_voltage_v, pantograph_voltage_v)
    elec = plan.electrical
    share = traction_power_fraction(fleet, pantograph_voltage_v)
    if delivered_power_w is not None:
        # the shortfall is taken from traction alone (auxiliaries and on-board storage keep
        # their share of the pantograph power): share of the motor power still delivered
        shortfall = np.maximum(elec.line_draw_w - delivered_power_w, 0.0)
        ratio = np.divide(
            elec.motor_w - shortfall,
            elec.motor_w,
            out=np.ones_like(share),
            where=elec.motor_w > 0,
        )
        share = np.minimum(share, np.clip(ratio, 0.0, 1.0))
    plan.efforts_mean_n[0] *= share
    plan.efforts_end_n[0] *= share

    offered = elec.regen_offered_w
    accepted = np.clip(accepted_regen_w, 0.0, offered)
    refused = offered - accepted
    burned = np.minimum(refused, fleet.rheostat_max_power_w)
    cut_w = refused - burned
    per_newton_w = ctx.speed_m_per_s * ctx.mechanical_efficiency * elec.electrical_efficiency_brake
    cut_n = np.divide(cut_w, per_newton_w, out=np.zeros_like(cut_w), where=per_newton_w > 0)
    cut_n = np.minimum(cut_n, plan.electric_brake_mean_n)
    room_n = np.maximum(plan.pneumatic_max_n - plan.pneumatic_brake_mean_n, 0.0)
    plan.electric_brake_mean_n -= cut_n
    plan.pneumatic_brake_mean_n += np.minimum(cut_n, room_n)
    np.add(plan.electric_brake_mean_n, plan.pneumatic_brake_mean_n, out=plan.efforts_mean_n[1])

    v = ctx.speed_m_per_s
    plan.electrical = electrical_split(
        fleet,
        state,
        wheel_traction_w=plan.traction_mean_n * v,
        wheel_electric_brake_w=plan.electric_brake_mean_n * v,
        mechanical_efficiency=ctx.mechanical_efficiency,
        dt_s=plan.dt_s,
    )
    plan.accepted_regen_w = accepted
    plan.line_limited = True
    return burned
