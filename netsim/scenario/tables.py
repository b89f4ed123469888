"""Tabulated characteristics shared by the scenario models (effort, efficiency, limits).

Tables are written as parallel columns whose names carry the unit, e.g.
``{speed_kmh: [0, 100, 300], force_kn: [370, 370, 83]}``; between points netsim
interpolates linearly and beyond the last point it holds the last value.
"""

from __future__ import annotations

import itertools
from typing import Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.quantities import (
    CurrentOrZero,
    Efficiency,
    ForceKn,
    Fraction,
    SpeedOrZero,
    VoltageOrZero,
)

__all__ = [
    "CurrentLimitTable",
    "EfficiencyByCurrent",
    "EfficiencyBySpeed",
    "EffortTable",
    "check_increasing",
]


def check_increasing(values: list[float], what: str, unit: str) -> None:
    """Raise ValueError naming the first value that does not strictly increase."""
    for before, after in itertools.pairwise(values):
        if after <= before:
            raise ValueError(f"{what} must increase ({after:g} {unit} after {before:g} {unit})")


def check_columns(a: list[float], b: list[float], names: tuple[str, str]) -> None:
    if len(a) != len(b):
        raise ValueError(
            f"{names[0]} and {names[1]} must have the same length ({len(a)} and {len(b)} given)"
        )
    if len(a) < 2:
        raise ValueError(f"a table needs at least 2 points ({len(a)} given)")


def check_inverter(
    inverter_v: float | None, no_load_v: float, reversible: bool, needs: str
) -> None:
    """A substation's inverter threshold: only on a reversible one, above its no-load voltage
    (``needs``: how the caller's format spells "reversible")."""
    if inverter_v is None:
        return
    if not reversible:
        raise ValueError(f"inverter_voltage_v needs {needs}")
    if inverter_v <= no_load_v:
        raise ValueError(
            f"inverter_voltage_v ({inverter_v:g} V) must be above no_load_voltage_v "
            f"({no_load_v:g} V)"
        )


class EffortTable(StrictModel):
    """Maximum effort at the wheel as a function of speed (traction or electric braking)."""

    speed_kmh: list[SpeedOrZero] = Field(
        description="speeds of the table points, strictly increasing, km/h"
    )
    force_kn: list[ForceKn] = Field(description="maximum effort at each speed, kN, >= 0")

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.speed_kmh, self.force_kn, ("speed_kmh", "force_kn"))
        check_increasing(self.speed_kmh, "speeds", "km/h")
        return self


class EfficiencyBySpeed(StrictModel):
    """Mechanical (gear) efficiency as a function of speed."""

    speed_kmh: list[SpeedOrZero]
    efficiency: list[Efficiency]

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.speed_kmh, self.efficiency, ("speed_kmh", "efficiency"))
        check_increasing(self.speed_kmh, "speeds", "km/h")
        return self


class EfficiencyByCurrent(StrictModel):
    """Electrical (converter + motor) efficiency as a function of line current."""

    current_a: list[CurrentOrZero]
    efficiency: list[Efficiency]

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.current_a, self.efficiency, ("current_a", "efficiency"))
        check_increasing(self.current_a, "currents", "A")
        return self


class CurrentLimitTable(StrictModel):
    """Traction current limitation: the share of full traction power allowed at a line voltage.

    EN 50388 states the principle (less current as the voltage falls); the breakpoints
    belong to the rolling stock. The limit is written as the share of the requested
    traction power the train may draw at that voltage; outside the table the end
    values hold (typically 0 below the lowest voltage, 1 above the highest).
    """

    voltage_v: list[VoltageOrZero] = Field(
        description="pantograph voltages, strictly increasing, V"
    )
    power_fraction: list[Fraction] = Field(description="share of full traction power, 0..1")

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.voltage_v, self.power_fraction, ("voltage_v", "power_fraction"))
        check_increasing(self.voltage_v, "voltages", "V")
        return self
