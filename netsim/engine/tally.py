"""What the summary needs that no ledger keeps: arrivals, voltage excursions, trip times."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.engine.record import StepRecord
from netsim.engine.stops import AT_STOP_M, StopPlan

__all__ = ["Tally"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


class Tally:
    def __init__(self, model: RunModel, stops: StopPlan) -> None:
        n = len(model.vehicle_ids)
        # a voltage held at a limit equal to Umax2 is not above it: one part in 1e9 of slack
        self.umin1, self.umax2 = model.umin1_v, model.umax2_v * (1.0 + 1e-9)
        self.entered_s = np.full(n, np.nan)
        self.left_s = np.full(n, np.nan)
        self.below_s = np.zeros(n)
        self.above_s = np.zeros(n)
        self.below_count = np.zeros(n, np.int64)
        self.above_count = np.zeros(n, np.int64)
        self._below = np.zeros(n, bool)
        self._above = np.zeros(n, bool)
        self._n_below = self._n_above = 0  # slots now below Umin1 / above Umax2
        # the line's highest pantograph voltage (the lowest, per train, is the power
        # ledger's: ``EnergyLedger.trains.min_voltage_v``)
        self.max_voltage_v = -np.inf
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

    def step(self, rec: StepRecord, dt_s: float) -> None:
        act, v = rec.slot, rec.pantograph_voltage_v
        vs = v.tolist()  # min and max of a few dozen floats: faster than ndarray.min/max
        lo, hi = min(vs), max(vs)
        self.max_voltage_v = max(self.max_voltage_v, hi)
        # excursions are rare: the per-train bookkeeping only while one runs or ends
        if lo < self.umin1 or self._n_below:
            below = v < self.umin1
            self.below_s[act] += below * dt_s
            self.below_count[act] += below & ~self._below[act]
            self._below[act] = below
            self._n_below = int(self._below.sum())
        if hi > self.umax2 or self._n_above:
            above = v > self.umax2
            self.above_s[act] += above * dt_s
            self.above_count[act] += above & ~self._above[act]
            self._above[act] = above
            self._n_above = int(self._above.sum())
