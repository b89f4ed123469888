"""Mutable per-train state (structure of arrays), driver commands and the energy ledger."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel
from netsim.traffic.fleet import Fleet

__all__ = ["Commands", "EnergyLedger", "TrainState", "new_state", "sync_from_sumo"]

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


@dataclass(slots=True)
class TrainState:
    """What changes from step to step. Position is the chainage of the train's head."""

    time_s: float
    position_m: FloatArray
    direction: FloatArray  # +1 up (chainage increasing), −1 down
    speed_m_per_s: FloatArray
    acceleration_m_per_s2: FloatArray  # mean over the last step
    efforts_n: FloatArray  # shape (2, n): applied traction, applied total brake (after lag)
    electric_brake_n: FloatArray  # last step's mean electric share
    pneumatic_brake_n: FloatArray
    storage_soc: FloatArray
    pantograph_voltage_v: FloatArray  # last voltage the line reported
    kinetic_initial_j: FloatArray
    energy: EnergyLedger

    @property
    def traction_n(self) -> FloatArray:
        out: FloatArray = self.efforts_n[0]
        return out

    @property
    def brake_n(self) -> FloatArray:
        out: FloatArray = self.efforts_n[1]
        return out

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
    speed = np.zeros(n) if speed_m_per_s is None else np.asarray(speed_m_per_s, float).copy()
    state = TrainState(
        time_s=0.0,
        position_m=np.asarray(position_m, dtype=np.float64).copy(),
        direction=np.ones(n) if direction is None else np.asarray(direction, float).copy(),
        speed_m_per_s=speed,
        acceleration_m_per_s2=np.zeros(n),
        efforts_n=np.zeros((2, n)),
        electric_brake_n=np.zeros(n),
        pneumatic_brake_n=np.zeros(n),
        storage_soc=fleet.storage_soc_initial.copy(),
        pantograph_voltage_v=np.full(n, pantograph_voltage_v),
        kinetic_initial_j=np.zeros(n),
        energy=EnergyLedger.zeros(n),
    )
    state.kinetic_initial_j = state.kinetic_energy_j(fleet)
    return state


def sync_from_sumo(
    fleet: Fleet, state: TrainState, *, speed_m_per_s: FloatArray, position_m: FloatArray
) -> None:
    """Replace speed and position by what SUMO reports (the truth, e.g. it braked for a signal).

    The kinetic-energy difference is booked in ``energy.correction_j`` (negative when SUMO
    slowed the train: braking netsim did not model), so the mechanical balance still closes.
    Gradient work for the position jump is not re-booked (positions agree to centimetres
    while SUMO follows netsim's speed).
    """
    kernel.sync(
        state.energy.values,
        state.speed_m_per_s,
        state.position_m,
        np.asarray(speed_m_per_s, dtype=np.float64),
        np.asarray(position_m, dtype=np.float64),
        fleet.per_train,
    )
