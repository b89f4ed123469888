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
from numpy.typing import NDArray

if TYPE_CHECKING:
    from netsim.power.ledger import EnergyLedger

__all__ = ["TRAIN_COLUMNS", "StepRecord", "train_block", "train_fields"]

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


@dataclass(slots=True)
class StepRecord:
    time_s: float  # start of the step, seconds since midnight
    step_s: float
    # trains running in this step, in slot order (never changed in place: the same array
    # object while the running set stays the same, a new one when it changes)
    slot: IntArray
    track: IntArray
    chainage_m: FloatArray
    speed_m_per_s: FloatArray  # at the start of the step (what SUMO reported)
    acceleration_m_per_s2: FloatArray  # mean over the step
    traction_n: FloatArray  # mean applied over the step, at the wheel
    electric_brake_n: FloatArray
    pneumatic_brake_n: FloatArray
    requested_power_w: FloatArray  # asked of the line at the pantograph
    pantograph_power_w: FloatArray  # delivered (> 0) or accepted (< 0) by the line
    pantograph_voltage_v: FloatArray
    current_a: FloatArray
    curtailed_power_w: FloatArray  # regeneration refused by the line, burned on board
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
    # the train columns as one (len(TRAIN_COLUMNS), m) block, rows in TRAIN_COLUMNS order,
    # when the engine built the record (its named train fields are then row views of it);
    # new each step and never changed after it
    train_values: FloatArray | None = None


def train_fields(block: FloatArray) -> dict[str, Any]:
    """The record's train fields as row views of a (len(TRAIN_COLUMNS), m) block."""
    return dict(zip(TRAIN_COLUMNS, block, strict=True))


def train_block(r: StepRecord) -> FloatArray:
    """The (len(TRAIN_COLUMNS), m) block of the record's train columns, for a sink to keep:
    the engine's own (new each step, never changed after it), else one built from the
    fields. Do not write into it."""
    if r.train_values is not None:
        return r.train_values
    return np.array([getattr(r, name) for name in TRAIN_COLUMNS])
