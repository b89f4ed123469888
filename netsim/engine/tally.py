"""What the summary needs that no ledger keeps: arrivals, voltage excursions, trip times."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.engine.stops import AT_STOP_M, StopPlan
from netsim.jit import njit

__all__ = ["Tally", "tally_step"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


class Tally:
    def __init__(self, model: RunModel, stops: StopPlan) -> None:
        n = len(model.vehicle_ids)
        # a voltage held at a limit equal to Umax2 is not above it: one part in 1e9 of slack
        self.umin1, self.umax2 = model.umin1_v, model.umax2_v * (1.0 + 1e-9)
        self.entered_s = np.full(n, np.nan)
        self.left_s = np.full(n, np.nan)
        #: ``tally_step``'s arrays: the line's highest pantograph voltage and how many slots
        #: are below Umin1 and above Umax2 now; the two limits; per slot (rows: below,
        #: above) the time, the count of excursions and whether in one now
        self.excursions = (
            np.array([-np.inf, 0.0, 0.0]),
            np.array([self.umin1, self.umax2]),
            np.zeros((2, n)),
            np.zeros((2, n), np.int64),
            np.zeros((2, n), np.bool_),
        )
        _, _, seconds, counts, _ = self.excursions
        self.below_s, self.above_s = seconds  # (rows: views)
        self.below_count, self.above_count = counts
        self.stops = stops

    def entered(self, slots: IntArray, time_s: float) -> None:
        self.entered_s[slots] = time_s

    def left(self, slots: IntArray, time_s: float) -> None:
        self.left_s[slots] = time_s
        plan = self.stops
        for k in slots:
            i = int(plan.target[k])
            last = plan.chainage[k].size - 1
            # SUMO removes a train at the end of its route, at its last stop
            if i == last and np.isnan(plan.arrived_s[k][i]):
                plan.arrived_s[k][i] = time_s

    def arrivals(self, began: IntArray, position_m: FloatArray, time_s: float) -> None:
        """Trains whose SUMO stop began this step, at the stop they aimed at, arrived there
        (a stop that begins elsewhere, e.g. at the origin before departure, is not one)."""
        plan = self.stops
        for k in began:
            i = int(plan.target[k])
            near = i >= 0 and abs(position_m[k] - plan.chainage[k][i]) <= AT_STOP_M
            if near and np.isnan(plan.arrived_s[k][i]):
                plan.arrived_s[k][i] = time_s

    @property
    def max_voltage_v(self) -> float:
        """The line's highest pantograph voltage so far (−inf before any)."""
        return float(self.excursions[0][0])

    def step(self, act: IntArray, voltage_v: FloatArray, dt_s: float) -> None:
        """A step of the running trains ``act`` at pantograph voltages ``voltage_v``
        (:func:`tally_step`; the fused step's call makes it itself)."""
        tally_step(act, voltage_v, dt_s, *self.excursions)


@njit(cache=True)
def tally_step(  # noqa: PLR0917 (numba: positional)
    act: Any,
    v: Any,
    dt: float,
    state: Any,
    limits: Any,
    seconds: Any,
    counts: Any,
    now: Any,
) -> None:
    """The voltage excursions of one step of the running trains ``act`` (slots) at
    pantograph voltages ``v`` (``Tally.excursions``): the line's highest voltage
    (``state[0]``), and for below Umin1 (row 0 of ``seconds``, ``counts``, ``now``) and
    above Umax2 (row 1; ``limits`` the two voltages) each slot's time, its count of
    excursions begun, and whether it is in one now. A slot's excursion ends when it runs
    at a voltage inside the limits, not when it leaves (``state[1]``, ``state[2]``: how
    many slots are in one now; excursions are rare: the per-train part only while one
    runs or ends)."""
    m = act.shape[0]
    lo, hi = np.inf, -np.inf
    for k in range(m):
        lo = min(lo, v[k])
        hi = max(hi, v[k])
    state[0] = max(state[0], hi)
    for row in range(2):
        beyond = lo < limits[0] if row == 0 else hi > limits[1]
        if not (beyond or state[1 + row] > 0):
            continue
        for k in range(m):
            s = act[k]
            out = v[k] < limits[0] if row == 0 else v[k] > limits[1]
            if out:
                seconds[row, s] += dt
                if not now[row, s]:
                    counts[row, s] += 1
            now[row, s] = out
        state[1 + row] = np.count_nonzero(now[row])
