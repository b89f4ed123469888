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

from netsim.traffic import kernel
from netsim.traffic.efforts import EffortPlan, StepContext
from netsim.traffic.fleet import Fleet
from netsim.traffic.state import TrainState

__all__ = ["advance"]

FloatArray = NDArray[np.float64]


def advance(
    fleet: Fleet,
    state: TrainState,
    plan: EffortPlan,
    ctx: StepContext,
    *,
    trains: NDArray[np.intp] | None = None,
) -> FloatArray:
    """Move every train (or the slots ``trains``) by ``plan.dt_s``; update state and
    ledger (in place, see ``kernel.advance``); return the distance, m (0 for a train not
    moved).

    The electrical side is booked from the mechanical work actually done in the step
    (not from the start-of-step power the line was told), with the plan's efficiencies;
    regeneration the line did not accept (``plan.accepted_regen_w`` × dt, after
    ``apply_line_response``) is rheostat; on-board storage covers demand first.
    """
    dt = float(plan.dt_s)
    ds = np.zeros(fleet.n)
    kernel.advance(
        ds, fleet.trains_or_all(trains), state.energy.values, state.values, plan.values,
        ctx.values, fleet.per_train, plan.line_limited, fleet.any_storage, dt,
    )  # fmt: skip
    state.time_s += dt
    return ds
