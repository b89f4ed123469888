"""Voltage coupling: what the line's answer means for the efforts a train can apply.

The engine calls, each step: ``observe`` → driver → ``prepare_efforts`` (gives each
train's demand: ``plan.electrical.line_draw_w`` and ``regen_offered_w``) → power
solver → :func:`apply_line_response` → ``advance``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel
from netsim.traffic.efforts import EffortPlan, StepContext, electrical_args
from netsim.traffic.fleet import Fleet
from netsim.traffic.state import TrainState

__all__ = ["apply_line_response"]

FloatArray = NDArray[np.float64]


def apply_line_response(
    fleet: Fleet,
    state: TrainState,
    plan: EffortPlan,
    ctx: StepContext,
    *,
    pantograph_voltage_v: FloatArray,
    accepted_regen_w: FloatArray,
    delivered_power_w: FloatArray | None = None,
    trains: NDArray[np.intp] | None = None,
) -> FloatArray:
    """Reduce ``plan`` in place to what the line allows; return the power burned on board, W.

    ``trains``: the slots the line answered for (all if None); the voltage, accepted,
    delivered and burned arrays hold one entry per train of ``trains``, in its order.

    - Traction: if ``delivered_power_w`` is given, cut so that the pantograph draw falls to
      it (the power the line delivered), the shortfall taken from the traction motors
      alone (auxiliaries and on-board storage keep their share of the pantograph power).
      The low-voltage limitation is the power solver's (``netsim.power.limitation``): what
      it delivers already holds it; the trains do not apply it a second time.
    - Regeneration the line refused (offered − accepted) is burned in the on-board
      rheostat up to its rating; beyond that the electric brake is cut and the pneumatic
      brake tops up by the same effort, so the train still brakes as requested (as far
      as the pneumatic brake's maximum allows).
    - The electrical demand is recomputed for the reduced efforts (``plan.electrical``
      is updated in place).
    The voltage is kept in ``state`` for next step's electrical-efficiency estimate.
    """
    voltage = np.asarray(pantograph_voltage_v, dtype=np.float64)
    accepted = np.asarray(accepted_regen_w, dtype=np.float64)
    has_delivered = delivered_power_w is not None
    delivered = np.asarray(delivered_power_w, dtype=np.float64) if has_delivered else voltage
    which = fleet.trains_or_all(trains)
    burned = np.empty(which.size)
    table, n_current, inv_step, has_const, has_storage = electrical_args(fleet)
    kernel.line_response(
        burned, which, plan.values, ctx.values, state.values, voltage, accepted, delivered,
        has_delivered, fleet.per_train, fleet.row_offsets, table, n_current, inv_step,
        has_const, has_storage, float(plan.dt_s),
    )  # fmt: skip
    plan.line_limited = True
    return burned
