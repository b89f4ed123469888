"""Mutable per-train state (structure of arrays), driver commands and the energy ledger."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from netsim.traffic import kernel
from netsim.traffic.fleet import Fleet

__all__ = ["Commands", "EnergyLedger", "Rows", "TrainState", "new_state", "sync_from_sumo"]

FloatArray = NDArray[np.float64]


@dataclass(slots=True)
class EnergyLedger:
    """Energy per train since the start, J (all accounts ≥ 0 except the three noted).

    Mechanical (closes to round-off every step):
        ΔKE = traction_wheel − electric_brake_wheel − pneumatic_heat − resistance − gradient
              + correction
    Electrical, at the pantograph (closes to round-off every step):
        line_traction − regen_accepted + storage_discharge − storage_charge
            = traction_wheel − electric_brake_wheel + conversion_loss + auxiliaries + rheostat
    """

    traction_wheel_j: FloatArray
    electric_brake_wheel_j: FloatArray
    pneumatic_heat_j: FloatArray
    resistance_j: FloatArray  # Davis + curve
    gradient_j: FloatArray  # signed: > 0 climbing
    correction_j: FloatArray  # signed: kinetic energy imposed by SUMO (sync_from_sumo)
    line_traction_j: FloatArray  # drawn from the line at the pantograph
    regen_offered_j: FloatArray  # offered to the line
    regen_accepted_j: FloatArray
    rheostat_j: FloatArray  # burned in on-board resistors
    auxiliaries_j: FloatArray
    conversion_loss_j: FloatArray  # gear + converter/motor losses, both directions
    storage_charge_j: FloatArray  # into on-board storage (electrical side)
    storage_discharge_j: FloatArray  # out of on-board storage (electrical side)

    values: FloatArray  # shape (n_accounts, n), rows kernel.LEDGER_ROWS; every field a view

    @classmethod
    def zeros(cls, n: int) -> EnergyLedger:
        values = np.zeros((len(kernel.LEDGER_ROWS), n))
        rows: dict[str, FloatArray] = {name: values[i] for i, name in enumerate(kernel.LEDGER_ROWS)}
        return cls(**rows, values=values)

    def as_dict(self) -> dict[str, FloatArray]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "values"}

    def total_kwh(self) -> dict[str, float]:
        return {name: float(v.sum()) / 3.6e6 for name, v in self.as_dict().items()}


class Rows:
    """Rows ``start .. stop`` of the owner's ``values`` block, by name in a kernel layout:
    reading gives a view (writes through it go to the block), assigning copies into it."""

    __slots__ = ("index",)

    def __init__(self, layout: tuple[str, ...], name: str, count: int = 1) -> None:
        start = layout.index(name)
        self.index: int | slice = start if count == 1 else slice(start, start + count)

    def __get__(self, obj: Any, owner: Any = None) -> FloatArray:
        out: FloatArray = obj.values[self.index]
        return out

    def __set__(self, obj: Any, value: ArrayLike) -> None:
        obj.values[self.index] = value


def _state(name: str, count: int = 1) -> Rows:
    return Rows(kernel.STATE_ROWS, name, count)


@dataclass(slots=True)
class TrainState:
    """What changes from step to step. Position is the chainage of the train's head.

    The per-train quantities are rows of one block ``values`` (``kernel.STATE_ROWS``), so
    that the compiled step takes the state as one argument; assigning a quantity copies
    into its row."""

    time_s: float
    values: FloatArray
    energy: EnergyLedger

    position_m = _state("position_m")
    direction = _state("direction")  # +1 up (chainage increasing), −1 down
    speed_m_per_s = _state("speed_m_per_s")
    acceleration_m_per_s2 = _state("acceleration_m_per_s2")  # mean over the last step
    efforts_n = _state("traction_n", 2)  # (2, n): applied traction, total brake (after lag)
    traction_n = _state("traction_n")
    brake_n = _state("brake_n")
    electric_brake_n = _state("electric_brake_n")  # last step's mean electric share
    pneumatic_brake_n = _state("pneumatic_brake_n")
    storage_soc = _state("storage_soc")
    pantograph_voltage_v = _state("pantograph_voltage_v")  # last voltage the line reported
    kinetic_initial_j = _state("kinetic_initial_j")

    def kinetic_energy_j(self, fleet: Fleet) -> FloatArray:
        out: FloatArray = 0.5 * fleet.inertial_mass_kg * self.speed_m_per_s**2
        return out


@dataclass(slots=True)
class Commands:
    """Per-train requests for one step: fractions of the maximum effort at the current speed
    (traction; braking, of the service maximum or with ``emergency`` of the emergency one)."""

    fractions: FloatArray  # shape (2, n): traction, brake
    emergency: NDArray[np.bool_]

    @property
    def traction_fraction(self) -> FloatArray:
        out: FloatArray = self.fractions[0]
        return out

    @property
    def brake_fraction(self) -> FloatArray:
        out: FloatArray = self.fractions[1]
        return out

    @classmethod
    def zeros(cls, n: int) -> Commands:
        return cls(np.zeros((2, n)), np.zeros(n, dtype=bool))


def new_state(
    fleet: Fleet,
    *,
    position_m: FloatArray,
    direction: FloatArray | None = None,
    speed_m_per_s: FloatArray | None = None,
    pantograph_voltage_v: float = 3000.0,
) -> TrainState:
    n = fleet.n
    state = TrainState(
        time_s=0.0, values=np.zeros((len(kernel.STATE_ROWS), n)), energy=EnergyLedger.zeros(n)
    )
    state.position_m = np.asarray(position_m, dtype=np.float64)
    state.direction = 1.0 if direction is None else np.asarray(direction, float)
    if speed_m_per_s is not None:
        state.speed_m_per_s = np.asarray(speed_m_per_s, float)
    state.storage_soc = fleet.storage_soc_initial
    state.pantograph_voltage_v = pantograph_voltage_v
    state.kinetic_initial_j = state.kinetic_energy_j(fleet)
    return state


def sync_from_sumo(
    fleet: Fleet,
    state: TrainState,
    *,
    speed_m_per_s: FloatArray,
    position_m: FloatArray,
    trains: NDArray[np.intp] | None = None,
) -> None:
    """Replace speed and position by what SUMO reports (the truth, e.g. it braked for a signal):
    of every train, or of ``trains`` only (``speed_m_per_s[k]`` is that of ``trains[k]``).

    The kinetic-energy difference is booked in ``energy.correction_j`` (negative when SUMO
    slowed the train: braking netsim did not model), so the mechanical balance still closes.
    Gradient work for the position jump is not re-booked (positions agree to centimetres
    while SUMO follows netsim's speed).
    """
    kernel.sync(
        state.energy.values,
        state.values,
        np.asarray(fleet.trains_or_all(trains), dtype=np.intp),
        np.asarray(speed_m_per_s, dtype=np.float64),
        np.asarray(position_m, dtype=np.float64),
        fleet.per_train,
    )
