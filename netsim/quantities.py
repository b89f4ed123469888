"""Physical quantities of the input formats: one finite, bounded type per kind of number.

Every float a user writes (scenario, snapshot, braking case, and the formats that come
later) is one of these types, so that NaN, ±inf and absurd magnitudes are rejected where
the value is read, naming the field, and the JSON Schema (``netsim schema``) states the
range as ``minimum``/``maximum``. The bounds are generous but physical: a value outside
them is a typo or a unit error, never a railway. They are listed, with the reason for
each, in docs/scenario.md ("Ranges").

``StrictModel`` (:mod:`netsim.loading`) also rejects non-finite numbers in every float
field (``allow_inf_nan=False``), so a plain ``float`` field never lets NaN through; the
types here add the range.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field

__all__ = [
    "MAX_CURRENT_A",
    "MAX_DECELERATION_M_PER_S2",
    "MAX_DURATION_S",
    "MAX_ENERGY_KWH",
    "MAX_FORCE_KN",
    "MAX_FORCE_N",
    "MAX_LENGTH_M",
    "MAX_MASS_T",
    "MAX_POWER_W",
    "MAX_RESISTANCE_OHM",
    "MAX_RESISTANCE_OHM_PER_KM",
    "MAX_SPEED_KMH",
    "MAX_TRAIN_LENGTH_M",
    "MAX_VOLTAGE_V",
    "Chainage",
    "Current",
    "CurrentOrZero",
    "Deceleration",
    "Duration",
    "Efficiency",
    "Energy",
    "ForceKn",
    "ForceN",
    "Fraction",
    "Length",
    "Mass",
    "MassOrZero",
    "Minutes",
    "Power",
    "PowerOrZero",
    "Resistance",
    "ResistanceOrZero",
    "ResistancePerKm",
    "ResistancePerKmOrZero",
    "SignedPower",
    "Speed",
    "SpeedOrZero",
    "TrainLength",
    "Voltage",
    "VoltageOrZero",
]

#: longer than any railway line (the Trans-Siberian is 9289 km, but no DC feeding section
#: or simulated corridor approaches 5000 km)
MAX_LENGTH_M = 5.0e6
#: a train or a platform: the longest heavy-haul trains run 3–4 km
MAX_TRAIN_LENGTH_M = 5000.0
#: the rail speed record is 575 km/h (maglev 603 km/h)
MAX_SPEED_KMH = 1000.0
#: heavy-haul freight trains reach 40 000 t
MAX_MASS_T = 50_000.0
#: DC traction is 600 V – 3 kV (EN 50163 Umax3 at 3 kV: 5.07 kV); 50 kV covers any AC
#: figure typed by mistake without overflowing the solver
MAX_VOLTAGE_V = 50_000.0
#: a substation group or a multiple-unit train: tens of MW
MAX_POWER_W = 1.0e8
#: DC short-circuit currents reach tens of kA
MAX_CURRENT_A = 1.0e5
#: a lumped resistance (substation, storage, tie, self-discharge path)
MAX_RESISTANCE_OHM = 1.0e6
#: catenary and rail: 0.01–0.2 Ω/km
MAX_RESISTANCE_OHM_PER_KM = 10.0
#: two days (the timetable's clock runs to 47:59:59)
MAX_DURATION_S = 48 * 3600.0
#: a stationary storage plant: up to 1 GWh
MAX_ENERGY_KWH = 1.0e6
#: tabulated efforts at the wheel: a heavy-haul train with several locomotives has ~3 MN
MAX_FORCE_KN = 10_000.0
#: Davis coefficients (N, N per m/s, N per (m/s)²): ~1 N/kN of a 50 000 t train is 0.5 MN
MAX_FORCE_N = 1.0e7
#: a deceleration: 1 g (magnetic track brakes reach ~2.5 m/s²)
MAX_DECELERATION_M_PER_S2 = 10.0


def _bounded(*, gt: float | None = None, ge: float | None = None, le: float | None = None) -> Any:
    return Field(gt=gt, ge=ge, le=le, allow_inf_nan=False)


Length = Annotated[float, _bounded(gt=0, le=MAX_LENGTH_M)]
"""A length along the line (line, track, block), m."""
Chainage = Annotated[float, _bounded(ge=0, le=MAX_LENGTH_M)]
"""A position along the line from its origin, m."""
TrainLength = Annotated[float, _bounded(gt=0, le=MAX_TRAIN_LENGTH_M)]
"""The length of a train or of a platform, m."""
Speed = Annotated[float, _bounded(gt=0, le=MAX_SPEED_KMH)]
"""A speed, km/h."""
SpeedOrZero = Annotated[float, _bounded(ge=0, le=MAX_SPEED_KMH)]
"""A speed that may be 0 (table points, the end of a braking), km/h."""
Mass = Annotated[float, _bounded(gt=0, le=MAX_MASS_T)]
"""A mass, t."""
MassOrZero = Annotated[float, _bounded(ge=0, le=MAX_MASS_T)]
"""A mass that may be 0 (payload), t."""
Voltage = Annotated[float, _bounded(gt=0, le=MAX_VOLTAGE_V)]
"""A voltage, V."""
VoltageOrZero = Annotated[float, _bounded(ge=0, le=MAX_VOLTAGE_V)]
"""A voltage that may be 0 (table points, a threshold), V."""
Power = Annotated[float, _bounded(gt=0, le=MAX_POWER_W)]
"""A power rating or limit, W."""
PowerOrZero = Annotated[float, _bounded(ge=0, le=MAX_POWER_W)]
"""A power that may be 0 (auxiliaries, a resistor rating), W."""
SignedPower = Annotated[float, _bounded(ge=-MAX_POWER_W, le=MAX_POWER_W)]
"""A signed power (docs/units.md: > 0 drawn by a train), W."""
Current = Annotated[float, _bounded(gt=0, le=MAX_CURRENT_A)]
"""A current limit, A."""
CurrentOrZero = Annotated[float, _bounded(ge=0, le=MAX_CURRENT_A)]
"""A current that may be 0 (table points), A."""
Resistance = Annotated[float, _bounded(gt=0, le=MAX_RESISTANCE_OHM)]
"""A lumped resistance, Ω."""
ResistanceOrZero = Annotated[float, _bounded(ge=0, le=MAX_RESISTANCE_OHM)]
"""A lumped resistance that may be 0 (a solid tie), Ω."""
ResistancePerKm = Annotated[float, _bounded(gt=0, le=MAX_RESISTANCE_OHM_PER_KM)]
"""A conductor resistance, Ω/km."""
ResistancePerKmOrZero = Annotated[float, _bounded(ge=0, le=MAX_RESISTANCE_OHM_PER_KM)]
"""A conductor resistance that may be 0 (an ideal return), Ω/km."""
Duration = Annotated[float, _bounded(ge=0, le=MAX_DURATION_S)]
"""A duration (dwell, turnaround, time constant), s."""
Minutes = Annotated[float, _bounded(ge=0.5, le=24 * 60.0)]
"""A timetable period, min: at least 30 s (no railway runs closer), at most a day."""
Energy = Annotated[float, _bounded(gt=0, le=MAX_ENERGY_KWH)]
"""A stored energy, kWh."""
ForceKn = Annotated[float, _bounded(ge=0, le=MAX_FORCE_KN)]
"""An effort at the wheel, kN."""
ForceN = Annotated[float, _bounded(ge=0, le=MAX_FORCE_N)]
"""A running-resistance coefficient (N, N per m/s, N per (m/s)²)."""
Deceleration = Annotated[float, _bounded(gt=0, le=MAX_DECELERATION_M_PER_S2)]
"""A deceleration, m/s²."""
Fraction = Annotated[float, _bounded(ge=0, le=1)]
"""A share 0..1 (state of charge, power fraction)."""
Efficiency = Annotated[float, _bounded(gt=0, le=1)]
"""An efficiency in (0, 1]."""
