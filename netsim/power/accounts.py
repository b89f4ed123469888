"""Per-train and per-substation accounts of a run (beside the totals of the energy ledger).

Trains are accounted by a stable index (the engine's fleet index); each solve passes the
index of every row of its result. Regeneration accepted by the line is attributed per
section with the ledger's rule (other trains' traction first, then storage charging, then
the grid, then line losses) and split among the section's regenerating trains pro rata to
what each put into the line; the regeneration used by traction is split among the section's
consuming trains pro rata to their traction.

Substation loading: peak and RMS current (the thermal figure for rectifiers and feeders,
``sqrt(integral of i^2 dt / duration)``), peak power. Train voltages: the lowest pantograph
voltage seen while fed, and the *mean useful voltage* (EN 50388 principle: the pantograph
voltage averaged over the time the train draws traction power).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.power.tables import BoolArray, FloatArray, IntArray

__all__ = ["SubstationAccounts", "TrainAccounts", "section_shares"]


def section_shares(
    comp: IntArray, values: FloatArray, per_section: NDArray[Any], totals: NDArray[Any]
) -> FloatArray:
    """Each row's pro-rata share ``values / totals[comp] * per_section[comp]`` (0 where the
    section total is 0; ``comp`` = n_sections for rows outside every section)."""
    tot = np.append(totals, 0.0)[comp]
    alloc = np.append(per_section, 0.0)[comp]
    out: FloatArray = np.divide(values * alloc, tot, out=np.zeros(values.size), where=tot > 0.0)
    return out


@dataclass
class TrainAccounts:
    """Per train (by fleet index), joules unless named otherwise."""

    traction_j: FloatArray
    regen_line_j: FloatArray  # accepted by the line
    regen_burned_j: FloatArray  # burned on board at the voltage limit
    regen_onboard_j: FloatArray  # absorbed by on-board storage
    regen_to_trains_j: FloatArray  # of regen_line_j: used by other trains' traction
    regen_to_storage_j: FloatArray
    regen_to_grid_j: FloatArray
    regen_to_losses_j: FloatArray
    traction_from_regen_j: FloatArray  # of traction_j: supplied by other trains' regeneration
    unserved_traction_j: FloatArray
    min_voltage_v: FloatArray  # lowest pantograph voltage while fed (inf: never fed)
    useful_voltage_vs: FloatArray = field(repr=False)  # integral of u dt while in traction
    traction_time_s: FloatArray = field(repr=False)

    @classmethod
    def zeros(cls, n: int) -> TrainAccounts:
        def z() -> FloatArray:
            return np.zeros(n)

        return cls(z(), z(), z(), z(), z(), z(), z(), z(), z(), z(), np.full(n, np.inf), z(), z())

    @property
    def mean_useful_voltage_v(self) -> FloatArray:
        """Mean pantograph voltage while drawing traction power (NaN: never in traction)."""
        t = self.traction_time_s
        out: FloatArray = np.divide(
            self.useful_voltage_vs, t, out=np.full(t.size, np.nan), where=t > 0
        )
        return out

    def add(
        self,
        idx: IntArray,
        *,
        traction: FloatArray,
        requested: FloatArray,
        accepted: FloatArray,
        burned: FloatArray,
        onboard: FloatArray,
        unserved: FloatArray,
        voltage_v: FloatArray,
        fed: BoolArray,
        shares: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
        dt_s: float,
    ) -> None:
        """Accumulate one step's rows ``idx`` (distinct trains; ``shares``: to trains, storage,
        grid, losses, traction from regeneration, all in W per row)."""
        # rows are distinct trains (``idx`` has no repeats): plain fancy-index updates, not
        # the far slower unbuffered ``ufunc.at``
        self.traction_j[idx] += traction * dt_s
        self.regen_line_j[idx] += accepted * dt_s
        self.regen_burned_j[idx] += burned * dt_s
        self.regen_onboard_j[idx] += onboard * dt_s
        self.unserved_traction_j[idx] += unserved * dt_s
        for acc, share in zip(
            (
                self.regen_to_trains_j,
                self.regen_to_storage_j,
                self.regen_to_grid_j,
                self.regen_to_losses_j,
                self.traction_from_regen_j,
            ),
            shares,
            strict=True,
        ):
            acc[idx] += share * dt_s
        u_fed = np.where(fed, voltage_v, np.inf)
        self.min_voltage_v[idx] = np.minimum(self.min_voltage_v[idx], u_fed)
        drawing = fed & (requested > 0.0) & (traction > 0.0)
        self.useful_voltage_vs[idx] += np.where(drawing, voltage_v * dt_s, 0.0)
        self.traction_time_s[idx] += np.where(drawing, dt_s, 0.0)


@dataclass
class SubstationAccounts:
    """Per substation: loading over the run."""

    peak_current_a: FloatArray  # largest current delivered to the line
    peak_return_current_a: FloatArray  # largest current returned (reversible)
    peak_power_w: FloatArray
    current_squared_as: FloatArray = field(repr=False)  # integral of i^2 dt (A^2 s)
    duration_s: float = 0.0

    @classmethod
    def zeros(cls, n: int) -> SubstationAccounts:
        return cls(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))

    def add(self, current_a: FloatArray, power_w: FloatArray, dt_s: float) -> None:
        np.maximum(self.peak_current_a, current_a, out=self.peak_current_a)
        np.maximum(self.peak_return_current_a, -current_a, out=self.peak_return_current_a)
        np.maximum(self.peak_power_w, power_w, out=self.peak_power_w)
        self.current_squared_as += current_a * current_a * dt_s
        self.duration_s += dt_s

    @property
    def rms_current_a(self) -> FloatArray:
        """RMS current over the run (thermal loading of rectifiers and feeders)."""
        if self.duration_s <= 0.0:
            return np.zeros(self.current_squared_as.size)
        out: FloatArray = np.sqrt(self.current_squared_as / self.duration_s)
        return out
