"""What the summary needs that no ledger keeps: arrivals, voltage excursions, trip times."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.engine.record import StepRecord
from netsim.engine.stops import StopPlan
from netsim.traffic.driver import STOP_SLOT, DriverState
from netsim.traffic.state import TrainState

__all__ = ["ARRIVED_M", "Tally"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
#: a train standing this close to a stop point has arrived there
ARRIVED_M = 2.0
_STANDING_M_PER_S = 0.05


class Tally:
    def __init__(self, model: RunModel) -> None:
        n = len(model.vehicle_ids)
        self.umin1, self.umax2 = model.umin1_v, model.umax2_v
        self.entered_s = np.full(n, np.nan)
        self.left_s = np.full(n, np.nan)
        self.below_s = np.zeros(n)
        self.above_s = np.zeros(n)
        self.below_count = np.zeros(n, np.int64)
        self.above_count = np.zeros(n, np.int64)
        self._below = np.zeros(n, bool)
        self._above = np.zeros(n, bool)
        self.max_voltage_v = np.full(n, -np.inf)
        self.min_voltage_v = np.full(n, np.inf)
        self.steps = 0
        self.train_steps = 0
        self.stops: StopPlan | None = None

    def entered(self, slots: IntArray, time_s: float) -> None:
        self.entered_s[slots] = time_s

    def left(self, slots: IntArray, time_s: float, state: TrainState) -> None:
        self.left_s[slots] = time_s
        plan = self.stops
        if plan is None:
            return
        for k in slots:
            i = int(plan.target[k])
            last = plan.chainage[k].size - 1
            # SUMO removes a train at the end of its route, at its last stop
            if i == last and np.isnan(plan.arrived_s[k][i]):
                plan.arrived_s[k][i] = time_s

    def arrivals(
        self,
        act: IntArray,
        state: TrainState,
        plan: StopPlan,
        driver: DriverState,
        time_s: float,
    ) -> None:
        self.stops = plan
        aim = driver.target_position_m[STOP_SLOT, act]
        dist = np.abs(aim - state.position_m[act])
        standing = state.speed_m_per_s[act] <= _STANDING_M_PER_S
        at = np.flatnonzero((dist < ARRIVED_M) & standing)
        for j in at:
            k = int(act[j])
            i = int(plan.target[k])
            if i >= 0 and np.isnan(plan.arrived_s[k][i]):
                plan.arrived_s[k][i] = time_s

    def step(self, rec: StepRecord, dt_s: float) -> None:
        act, v = rec.slot, rec.pantograph_voltage_v
        below, above = v < self.umin1, v > self.umax2
        self.below_s[act] += np.where(below, dt_s, 0.0)
        self.above_s[act] += np.where(above, dt_s, 0.0)
        self.below_count[act] += below & ~self._below[act]
        self.above_count[act] += above & ~self._above[act]
        self._below[act], self._above[act] = below, above
        np.maximum.at(self.max_voltage_v, act, v)
        np.minimum.at(self.min_voltage_v, act, v)
        self.steps += 1
        self.train_steps += act.size
