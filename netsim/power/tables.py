"""The power network as data: element tables in SI units, before compilation.

Every element kind is one table (a frozen dataclass of equal-length columns).
The solver never sees the scenario data model: ``netsim.power.from_scenario`` (for a
scenario and for a snapshot) builds these tables, ``netsim.power.topology`` compiles them.

Units: metres, ohms, ohms per metre, volts, amperes, watts, joules.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "OCV_CONSTANT",
    "OCV_SQRT",
    "OCV_TABLE",
    "ConductorTable",
    "FeedTable",
    "GapTable",
    "NetworkTables",
    "StorageTable",
    "TieTable",
    "f64",
    "i64",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def f64(a: object) -> FloatArray:
    """``a`` as a C-contiguous float64 array (itself if it is one): a compiled kernel's input."""
    return np.ascontiguousarray(a, np.float64)


def i64(a: object) -> IntArray:
    """``a`` as a C-contiguous int64 array (itself if it is one): a compiled kernel's input."""
    return np.ascontiguousarray(a, np.int64)


#: open-circuit voltage laws of stationary storage
OCV_CONSTANT = 0  # no SOC dynamics: a passive Thevenin source
OCV_TABLE = 1  # battery: OCV(SOC) piecewise linear
OCV_SQRT = 2  # supercapacitor: OCV = v_max * sqrt(SOC)


def _f(values: object) -> FloatArray:
    return np.asarray(values, dtype=np.float64).reshape(-1)


@dataclass(frozen=True)
class ConductorTable:
    """One row per electrified track: a catenary and a rail return."""

    ids: tuple[str, ...]
    length_m: FloatArray
    catenary_ohm_per_m: FloatArray
    rail_ohm_per_m: FloatArray  # 0: ideal return (all rail nodes merged exactly)


@dataclass(frozen=True)
class FeedTable:
    """Substations: a Thevenin source between busbars tied to the listed conductors."""

    ids: tuple[str, ...]
    position_m: FloatArray
    conductors: tuple[tuple[int, ...], ...]
    no_load_voltage_v: FloatArray
    internal_resistance_ohm: FloatArray
    reversible: BoolArray
    max_current_a: FloatArray  # inf: no limit (delivering)
    max_return_current_a: FloatArray  # inf: no limit (reversible, returning)
    #: reversible only: the inverter returns power above this line voltage (rectifying below
    #: the no-load voltage, idle between); NaN or None: it returns above the no-load voltage
    inverter_voltage_v: FloatArray | None = None

    def inverter_threshold(self) -> FloatArray:
        """Per substation: the inverter's threshold, NaN where there is none."""
        if self.inverter_voltage_v is None:
            return np.full(len(self.ids), np.nan)
        return np.where(self.reversible, self.inverter_voltage_v, np.nan)


@dataclass(frozen=True)
class TieTable:
    """Paralleling posts / cross-bonds: tie catenaries (and rails) at one chainage.

    A resistance is the resistance of each conductor's connection to the post's
    busbar; 0 merges the nodes exactly.
    """

    ids: tuple[str, ...]
    position_m: FloatArray
    conductors: tuple[tuple[int, ...], ...]
    catenary_resistance_ohm: FloatArray
    rail_resistance_ohm: FloatArray
    bond_rails: BoolArray


@dataclass(frozen=True)
class GapTable:
    """Section gaps: the catenary of a conductor is split at a chainage."""

    conductor: IntArray
    position_m: FloatArray


@dataclass(frozen=True)
class StorageTable:
    """Stationary storage at feed points (see docs/power.md for the two control modes)."""

    ids: tuple[str, ...]
    position_m: FloatArray
    conductors: tuple[tuple[int, ...], ...]
    series_resistance_ohm: FloatArray
    parallel_resistance_ohm: FloatArray  # inf: no self-discharge
    converter: BoolArray  # False: passive Thevenin; True: converter-controlled
    ocv_kind: IntArray  # OCV_CONSTANT / OCV_TABLE / OCV_SQRT
    open_circuit_voltage_v: FloatArray  # OCV_CONSTANT: the voltage; OCV_SQRT: v at SOC 1
    ocv_soc: tuple[FloatArray, ...]  # OCV_TABLE breakpoints (SOC 0..1), else empty
    ocv_voltage_v: tuple[FloatArray, ...]
    capacity_j: FloatArray  # E_max; inf for OCV_CONSTANT
    initial_soc: FloatArray
    soc_min: FloatArray
    soc_max: FloatArray
    efficiency: FloatArray  # one-way efficiency eta (charge and discharge)
    max_charge_power_w: FloatArray
    max_discharge_power_w: FloatArray
    max_charge_current_a: FloatArray
    max_discharge_current_a: FloatArray
    charge_above_v: FloatArray  # converter: start charging above this line voltage
    discharge_below_v: FloatArray  # converter: start discharging below this line voltage

    @staticmethod
    def empty() -> StorageTable:
        e = np.zeros(0)
        return StorageTable(
            (),
            e,
            (),
            e,
            e,
            np.zeros(0, bool),
            np.zeros(0, np.int64),
            e,
            (),
            (),
            e,
            e,
            e,
            e,
            e,
            e,
            e,
            e,
            e,
            e,
            e,
        )


@dataclass(frozen=True)
class NetworkTables:
    """Everything fixed about a power network (trains are inserted per step)."""

    conductors: ConductorTable
    substations: FeedTable
    ties: TieTable
    gaps: GapTable = field(default_factory=lambda: GapTable(np.zeros(0, np.int64), np.zeros(0)))
    storage: StorageTable = field(default_factory=StorageTable.empty)
