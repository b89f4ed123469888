"""Power supply: conductors per track, substations, paralleling posts, gaps, storage.

Positions are line chainages (m). Resistances are per km of single track. A
substation's positive busbar feeds the catenary and its negative busbar the rail of
every track it lists; a paralleling post ties the listed tracks' catenaries (and
rails) together.
"""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.scenario.line import Id
from netsim.scenario.tables import (
    Fraction,
    NonNegative,
    Positive,
    check_columns,
    check_increasing,
    check_inverter,
)

__all__ = [
    "Conductor",
    "ConverterControl",
    "ParallelingPost",
    "PassiveControl",
    "PowerSupply",
    "SectionGap",
    "Storage",
    "Substation",
]


class Conductor(StrictModel):
    track: Id
    catenary_resistance_ohm_per_km: Positive = Field(
        description="contact wire + messenger + feeders in parallel, Ω/km"
    )
    rail_resistance_ohm_per_km: NonNegative = Field(
        description="running rails of this track as return, Ω/km (0 = ideal return)"
    )


class Substation(StrictModel):
    id: Id
    name: str | None = None
    chainage_m: NonNegative
    tracks: list[Id] = Field(min_length=1)
    no_load_voltage_v: Positive
    internal_resistance_ohm: Positive = Field(description="Thevenin resistance, Ω")
    type: Literal["diode", "reversible"] = Field(
        default="diode", description="diode rectifier (no return to grid) or reversible"
    )
    current_limit_a: Positive | None = None
    power_rating_w: Positive | None = Field(default=None, description="rated output, W")
    inverter_voltage_v: Positive | None = Field(
        default=None,
        description="reversible only: returns power above this line voltage (idle between "
        "no_load_voltage_v and it); default: returns above no_load_voltage_v",
    )

    @model_validator(mode="after")
    def _inverter(self) -> Self:
        reversible = self.type == "reversible"
        check_inverter(
            self.inverter_voltage_v, self.no_load_voltage_v, reversible, "type: reversible"
        )
        return self


class ParallelingPost(StrictModel):
    id: Id
    chainage_m: NonNegative
    tracks: list[Id] = Field(min_length=2)
    resistance_ohm: NonNegative = Field(default=0.0, description="0 = solid tie")


class SectionGap(StrictModel):
    id: Id
    chainage_m: NonNegative
    track: Id


class PassiveControl(StrictModel):
    """Storage connected directly: current follows the line voltage (seed 000)."""

    mode: Literal["passive"]


class ConverterControl(StrictModel):
    """Converter-controlled storage: charge above one voltage, discharge below another."""

    mode: Literal["converter"]
    charge_above_v: Positive
    discharge_below_v: Positive

    @model_validator(mode="after")
    def _order(self) -> Self:
        if self.discharge_below_v >= self.charge_above_v:
            raise ValueError(
                f"discharge_below_v ({self.discharge_below_v:g} V) must be below "
                f"charge_above_v ({self.charge_above_v:g} V)"
            )
        return self


class OcvTable(StrictModel):
    """Battery open-circuit voltage as a function of state of charge."""

    soc: list[Fraction]
    voltage_v: list[Positive]

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.soc, self.voltage_v, ("soc", "voltage_v"))
        check_increasing(self.soc, "soc values", "")
        return self


class Storage(StrictModel):
    """Stationary storage: ideal source E(SOC) + series R, parallel R across the source."""

    id: Id
    chainage_m: NonNegative
    tracks: list[Id] = Field(min_length=1)
    technology: Literal["battery", "supercapacitor"]
    capacity_kwh: Positive
    open_circuit_voltage: OcvTable | None = Field(default=None, description="battery only: E(SOC)")
    rated_voltage_v: Positive | None = Field(
        default=None, description="supercapacitor only: E at full charge; E = rated·√SOC"
    )
    series_resistance_ohm: Positive
    parallel_resistance_ohm: Positive | None = Field(
        default=None, description="self-discharge across the ideal source; absent = none"
    )
    max_power_w: Positive
    max_current_a: Positive | None = None
    efficiency: Annotated[float, Field(gt=0, le=1)] = Field(
        default=0.95, description="η of seed 000 eq. 9, applied to charging energy"
    )
    soc_initial: Fraction = 0.5
    soc_min: Fraction = 0.05
    soc_max: Fraction = 0.95
    control: PassiveControl | ConverterControl = Field(
        default_factory=lambda: PassiveControl(mode="passive"), discriminator="mode"
    )

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.technology == "battery" and self.open_circuit_voltage is None:
            raise ValueError("a battery needs open_circuit_voltage (soc/voltage_v table)")
        if self.technology == "supercapacitor" and self.rated_voltage_v is None:
            raise ValueError("a supercapacitor needs rated_voltage_v")
        if not self.soc_min < self.soc_max:
            raise ValueError(f"soc_min ({self.soc_min:g}) must be < soc_max ({self.soc_max:g})")
        if not self.soc_min <= self.soc_initial <= self.soc_max:
            raise ValueError("soc_initial must lie between soc_min and soc_max")
        return self


class PowerSupply(StrictModel):
    max_voltage_v: Positive | None = Field(
        default=None,
        description="regeneration limit for trains without their own; "
        "default EN 50163 Umax2 (3900 V at 3 kV)",
    )
    min_voltage_v: Positive | None = Field(
        default=None, description="below this, traction current limitation; default Umin1"
    )
    conductors: list[Conductor] = Field(min_length=1)
    substations: list[Substation] = Field(min_length=1)
    paralleling_posts: list[ParallelingPost] = Field(default_factory=list)
    section_gaps: list[SectionGap] = Field(default_factory=list)
    storage: list[Storage] = Field(default_factory=list)
