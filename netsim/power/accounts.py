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

from netsim.power.ledger_kernel import N_TRAIN_ROWS, TRAIN_ROWS
from netsim.power.tables import FloatArray

__all__ = ["SubstationAccounts", "TrainAccounts"]


@dataclass
class TrainAccounts:
    """Per train (by fleet index), joules unless named otherwise. Every field is a row view
    of ``values`` (rows :data:`netsim.power.ledger_kernel.TRAIN_ROWS`), which the ledger's
    kernel updates in place."""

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
    values: FloatArray = field(repr=False, default_factory=lambda: np.zeros((N_TRAIN_ROWS, 0)))

    @classmethod
    def zeros(cls, n: int) -> TrainAccounts:
        values = np.zeros((N_TRAIN_ROWS, n))
        values[TRAIN_ROWS.index("min_voltage_v")] = np.inf
        rows: dict[str, Any] = {name: values[k] for k, name in enumerate(TRAIN_ROWS)}
        return cls(**rows, values=values)

    @property
    def mean_useful_voltage_v(self) -> FloatArray:
        """Mean pantograph voltage while drawing traction power (NaN: never in traction)."""
        t = self.traction_time_s
        out: FloatArray = np.divide(
            self.useful_voltage_vs, t, out=np.full(t.size, np.nan), where=t > 0
        )
        return out


@dataclass
class SubstationAccounts:
    """Per substation: loading over the run (rows of ``values``: peak current, peak return
    current, peak power, ∫i² dt; updated in place by the ledger's kernel)."""

    values: FloatArray  # shape (4, n_substations)
    duration_s: float = 0.0

    @classmethod
    def zeros(cls, n: int) -> SubstationAccounts:
        return cls(np.zeros((4, n)))

    @property
    def peak_current_a(self) -> FloatArray:
        """Largest current delivered to the line."""
        out: FloatArray = self.values[0]
        return out

    @property
    def peak_return_current_a(self) -> FloatArray:
        """Largest current returned (reversible)."""
        out: FloatArray = self.values[1]
        return out

    @property
    def peak_power_w(self) -> FloatArray:
        out: FloatArray = self.values[2]
        return out

    @property
    def current_squared_as(self) -> FloatArray:
        """Integral of i² dt, A² s."""
        out: FloatArray = self.values[3]
        return out

    @property
    def rms_current_a(self) -> FloatArray:
        """RMS current over the run (thermal loading of rectifiers and feeders)."""
        if self.duration_s <= 0.0:
            return np.zeros(self.values.shape[1])
        out: FloatArray = np.sqrt(self.current_squared_as / self.duration_s)
        return out
