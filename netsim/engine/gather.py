"""The step record's train columns, gathered from the step's blocks in one compiled call.

After the motion, the record of a step holds, for each running train (slot ``act[k]``),
the row values of ``TRAIN_COLUMNS``: where the solver saw it (chainage and speed SUMO
reported), the step's mean acceleration (the state's), the efforts as applied (the plan's,
after the line's answer) and the solve's answer for it. One call instead of a fancy index
per column (each a few microseconds of numpy's overhead, and the step runs tens of
thousands of times a run). Every ``@njit`` function used is in this file (numba's cache
notices changes to it only).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from netsim.engine.record import TRAIN_COLUMNS
from netsim.traffic import kernel

__all__ = ["gather_trains"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_LAYOUT = (
    "chainage_m",
    "speed_m_per_s",
    "acceleration_m_per_s2",
    "traction_n",
    "electric_brake_n",
    "pneumatic_brake_n",
    "requested_power_w",
    "pantograph_power_w",
    "pantograph_voltage_v",
    "current_a",
    "curtailed_power_w",
)
if TRAIN_COLUMNS != _LAYOUT:
    raise ImportError("engine.gather: TRAIN_COLUMNS changed; update the kernel's rows")
_ACC = kernel.STATE_ROWS.index("acceleration_m_per_s2")
_PLAN = np.array(
    [kernel.PLAN_ROWS.index(r) for r in ("traction_mean_n", "electric_brake_mean_n",
                                         "pneumatic_brake_mean_n")],
    dtype=np.intp,
)  # fmt: skip


@njit(cache=True)
def _gather(  # noqa: PLR0917 (numba: positional)
    out: Any, act: Any, chain: Any, speed: Any, st: Any, acc_row: int, plan: Any,
    plan_rows: Any, demand: Any, power: Any, voltage: Any, current: Any, curtailed: Any,
) -> None:  # fmt: skip
    for k in range(act.shape[0]):
        i = act[k]
        out[0, k] = chain[k]
        out[1, k] = speed[k]
        out[2, k] = st[acc_row, i]
        out[3, k] = plan[plan_rows[0], i]
        out[4, k] = plan[plan_rows[1], i]
        out[5, k] = plan[plan_rows[2], i]
        out[6, k] = demand[k]
        out[7, k] = power[k]
        out[8, k] = voltage[k]
        out[9, k] = current[k]
        out[10, k] = curtailed[k]


def gather_trains(
    out: FloatArray,
    act: IntArray,
    *,
    chainage_m: FloatArray,
    speed_m_per_s: FloatArray,
    state_values: FloatArray,
    plan_values: FloatArray,
    requested_power_w: FloatArray,
    pantograph_power_w: FloatArray,
    pantograph_voltage_v: FloatArray,
    current_a: FloatArray,
    curtailed_power_w: FloatArray,
) -> FloatArray:
    """Fill ``out`` ((len(TRAIN_COLUMNS), m), rows ``TRAIN_COLUMNS``) for the slots ``act``:
    the per-train arrays are of the running trains (entry k: slot act[k]); the state's
    acceleration and the plan's efforts are read at the slots."""
    _gather(
        out, act, chainage_m, speed_m_per_s, state_values, _ACC, plan_values, _PLAN,
        requested_power_w, pantograph_power_w, pantograph_voltage_v, current_a,
        curtailed_power_w,
    )  # fmt: skip
    return out
