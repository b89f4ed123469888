"""The one record between traffic and power, and what each step hands to the sinks.

``StepRecord`` holds, for the trains running in one step (rows in slot order) and for
every substation and storage unit, the values of that step's power solve: the position
the solver used, the power it was asked for and what it delivered, the voltage it gave.
Sign convention (docs/units.md): train power and current > 0 drawn from the line, < 0
regeneration accepted by it; substation power > 0 delivered to the line; storage power
> 0 discharging into the line.

``slot``, ``track`` and the source arrays may be views into buffers the loop reuses: a
sink that keeps them must copy. The train columns are rows of ``train_values``, a new
block every step that nothing changes afterwards: a sink may keep it (``train_block``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from netsim.power.ledger import EnergyLedger

__all__ = ["TRAIN_COLUMNS", "StepRecord", "train_block", "train_columns"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: the trains' value columns (trains.parquet's, the live service's): the StepRecord fields
#: of the same names, and the rows of ``StepRecord.train_values``
TRAIN_COLUMNS = (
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


class _Column:
    """A train column of a record: a row view of its ``train_values`` (made when read)."""

    __slots__ = ("row",)

    def __init__(self, name: str) -> None:
        self.row = TRAIN_COLUMNS.index(name)

    def __get__(self, obj: Any, owner: Any = None) -> FloatArray:
        out: FloatArray = obj.train_values[self.row]
        return out


@dataclass(slots=True)
class StepRecord:
    time_s: float  # start of the step, seconds since midnight
    step_s: float
    # trains running in this step, in slot order (never changed in place: the same array
    # object while the running set stays the same, a new one when it changes)
    slot: IntArray
    track: IntArray
    # the train columns as one (len(TRAIN_COLUMNS), m) block, rows in TRAIN_COLUMNS order
    # (the named columns below are row views of it: ``train_columns`` builds one from
    # them); new each step and never changed after it
    train_values: FloatArray
    # sources
    substation_voltage_v: FloatArray
    substation_current_a: FloatArray
    substation_power_w: FloatArray
    storage_power_w: FloatArray
    storage_soc: FloatArray
    # the solve
    status: str  # "ok", "voltage_collapse", "not_converged", "ideal"
    load_factor: float  # < 1: demand scaled by the solver (collapse)
    # voltage profile along each track, only on profile steps (else None)
    profile_chainage_m: FloatArray | None = None
    profile_voltage_v: FloatArray | None = None  # shape (n_tracks, n_points)
    # the run's power ledger up to and including this step (a live object: read it in
    # ``Sink.step``, do not keep it); None with an ideal supply
    ledger: EnergyLedger | None = None

    # the trains' columns (TRAIN_COLUMNS), rows of ``train_values``
    chainage_m = _Column("chainage_m")
    speed_m_per_s = _Column("speed_m_per_s")  # at the start of the step (what SUMO reported)
    acceleration_m_per_s2 = _Column("acceleration_m_per_s2")  # mean over the step
    traction_n = _Column("traction_n")  # mean applied over the step, at the wheel
    electric_brake_n = _Column("electric_brake_n")
    pneumatic_brake_n = _Column("pneumatic_brake_n")
    requested_power_w = _Column("requested_power_w")  # asked of the line at the pantograph
    pantograph_power_w = _Column("pantograph_power_w")  # delivered (> 0) or accepted (< 0)
    pantograph_voltage_v = _Column("pantograph_voltage_v")
    current_a = _Column("current_a")
    curtailed_power_w = _Column("curtailed_power_w")  # regeneration refused, burned on board


def train_columns(**columns: ArrayLike) -> FloatArray:
    """A record's ``train_values`` from its columns by name (every one of
    ``TRAIN_COLUMNS``, each an entry per train)."""
    if sorted(columns) != sorted(TRAIN_COLUMNS):
        missing = sorted(set(TRAIN_COLUMNS) - set(columns))
        extra = sorted(set(columns) - set(TRAIN_COLUMNS))
        raise ValueError(f"train columns: missing {missing}, unknown {extra}")
    return np.array([np.asarray(columns[name], np.float64) for name in TRAIN_COLUMNS])


def train_block(r: StepRecord) -> FloatArray:
    """The (len(TRAIN_COLUMNS), m) block of the record's train columns, for a sink to keep
    (new each step, never changed after it). Do not write into it."""
    return r.train_values
