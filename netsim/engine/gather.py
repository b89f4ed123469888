"""The step record's train columns, gathered from the step's blocks in one compiled call.

After the motion, the record of a step holds, for each running train (slot ``act[k]``),
a value for each of ``TRAIN_COLUMNS``: where the solver saw it (chainage and speed SUMO
reported), the step's mean acceleration (the state's), the efforts as applied (the plan's,
after the line's answer) and the solve's answer for it. One call instead of a fancy index
per column (each a few microseconds of numpy's overhead, and the step runs tens of
thousands of times a run). The kernel knows no column by name: the rows it fills come in
as arrays built here from ``TRAIN_COLUMNS`` (numba's cache would not notice a change of
the layout written into the compiled code).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.record import TRAIN_COLUMNS
from netsim.jit import njit
from netsim.traffic import kernel

__all__ = ["gather_args", "gather_line", "gather_trains"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: the kernel's inputs, in the order it takes them: arrays of the running trains first,
#: then one row of the state's block and three of the plan's, read at the trains' slots
_ARRAYS = ("chainage_m", "speed_m_per_s", "requested_power_w", "pantograph_power_w",
           "pantograph_voltage_v", "current_a", "curtailed_power_w")  # fmt: skip
_FROM_STATE = {"acceleration_m_per_s2": "acceleration_m_per_s2"}
_FROM_PLAN = {"traction_n": "traction_mean_n", "electric_brake_n": "electric_brake_mean_n",
              "pneumatic_brake_n": "pneumatic_brake_mean_n"}  # fmt: skip
if sorted((*_ARRAYS, *_FROM_STATE, *_FROM_PLAN)) != sorted(TRAIN_COLUMNS):
    raise ImportError("engine.gather: the kernel's inputs are not TRAIN_COLUMNS")
#: the record's row of each input
_DEST = np.array([TRAIN_COLUMNS.index(n) for n in (*_ARRAYS, *_FROM_STATE, *_FROM_PLAN)])
_STATE_SRC = np.array([kernel.STATE_ROWS.index(r) for r in _FROM_STATE.values()])
_PLAN_SRC = np.array([kernel.PLAN_ROWS.index(r) for r in _FROM_PLAN.values()])


@njit(cache=True)
def _gather(  # noqa: PLR0917 (numba: positional)
    out: Any, act: Any, dest: Any, a0: Any, a1: Any, a2: Any, a3: Any, a4: Any, a5: Any,
    a6: Any, st: Any, st_src: Any, plan: Any, plan_src: Any,
) -> None:  # fmt: skip
    ns = st_src.shape[0]
    for k in range(act.shape[0]):
        i = act[k]
        out[dest[0], k] = a0[k]
        out[dest[1], k] = a1[k]
        out[dest[2], k] = a2[k]
        out[dest[3], k] = a3[k]
        out[dest[4], k] = a4[k]
        out[dest[5], k] = a5[k]
        out[dest[6], k] = a6[k]
        for j in range(ns):
            out[dest[7 + j], k] = st[st_src[j], i]
        for j in range(plan_src.shape[0]):
            out[dest[7 + ns + j], k] = plan[plan_src[j], i]


def gather_args(
    act: IntArray,
    *,
    chainage_m: FloatArray,
    speed_m_per_s: FloatArray,
    state_values: FloatArray,
    plan_values: FloatArray,
) -> tuple[Any, ...]:
    """:func:`gather_line`'s arguments but the line's answer (the running trains' arrays and
    blocks as :func:`gather_trains` takes them): a compiled step gathers the record's block
    itself (``netsim.engine.steady_step``)."""
    return (act, _DEST, chainage_m, speed_m_per_s, state_values, _STATE_SRC, plan_values,
            _PLAN_SRC)  # fmt: skip


@njit(cache=True)
def gather_line(  # noqa: PLR0917 (numba: positional)
    args: Any, requested: Any, power: Any, voltage: Any, current: Any, curtailed: Any
) -> Any:
    """A new record block of the running trains (``gather_trains``' ``out``, filled) from
    :func:`gather_args`' ``args`` and the step's demand and line answer."""
    act, dest, chain, speed, st, st_src, plan, plan_src = args
    out = np.empty((dest.shape[0], act.shape[0]))
    _gather(
        out, act, dest, chain, speed, requested, power, voltage, current, curtailed, st,
        st_src, plan, plan_src,
    )  # fmt: skip
    return out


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
        out, act, _DEST, chainage_m, speed_m_per_s, requested_power_w, pantograph_power_w,
        pantograph_voltage_v, current_a, curtailed_power_w, state_values, _STATE_SRC,
        plan_values, _PLAN_SRC,
    )  # fmt: skip
    return out
