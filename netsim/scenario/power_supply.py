"""Power supply: conductors per track, substations, paralleling posts, gaps, storage.

Positions are line chainages (m). Resistances are per km of single track. A
substation's positive busbar feeds the catenary and its negative busbar the rail of
every track it lists; a paralleling post ties the listed tracks' catenaries (and
rails) together. This is the one schema of power elements: a scenario's
``power_supply`` and the snapshot of ``netsim power solve`` (which adds tracks and
trains) both use it, and :mod:`netsim.power.from_scenario` compiles it for the solver.
Substations, storage units and paralleling posts with ``in_service: false`` are left
out of the compiled network (an outage is data).
"""

from __future__ import annotations

from typing import Literal, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.quantities import (
    Chainage,
    Current,
    Efficiency,
    Energy,
    Fraction,
    Power,
    Resistance,
    ResistanceOrZero,
    ResistancePerKm,
    ResistancePerKmOrZero,
    Voltage,
    VoltageOrZero,
)
from netsim.scenario.line import Id
from netsim.scenario.tables import (
    CurrentLimitTable,
    check_columns,
    check_increasing,
    check_inverter,
)

__all__ = [
    "SET_POINTS",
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
    catenary_resistance_ohm_per_km: ResistancePerKm = Field(
        description="contact wire + messenger + feeders in parallel, Ω/km"
    )
    rail_resistance_ohm_per_km: ResistancePerKmOrZero = Field(
        description="running rails of this track as return, Ω/km (0 = ideal return)"
    )


class Substation(StrictModel):
    id: Id
    name: str | None = None
    chainage_m: Chainage
    tracks: list[Id] = Field(min_length=1)
    no_load_voltage_v: Voltage
    internal_resistance_ohm: Resistance = Field(description="Thevenin resistance, Ω")
    type: Literal["diode", "reversible"] = Field(
        default="diode", description="diode rectifier (no return to grid) or reversible"
    )
    current_limit_a: Current | None = Field(
        default=None, description="output (delivering) current limit, A; none: no limit"
    )
    return_current_limit_a: Current | None = Field(
        default=None, description="reversible only: limit of the current returned, A"
    )
    power_rating_w: Power | None = Field(default=None, description="rated output, W")
    inverter_voltage_v: Voltage | None = Field(
        default=None,
        description="reversible only: returns power above this line voltage (idle between "
        "no_load_voltage_v and it); default: returns above no_load_voltage_v",
    )
    in_service: bool = Field(default=True, description="false: out of service, does not feed")

    @model_validator(mode="after")
    def _inverter(self) -> Self:
        reversible = self.type == "reversible"
        check_inverter(
            self.inverter_voltage_v, self.no_load_voltage_v, reversible, "type: reversible"
        )
        if self.return_current_limit_a is not None and not reversible:
            raise ValueError("return_current_limit_a needs type: reversible")
        return self


class ParallelingPost(StrictModel):
    id: Id
    chainage_m: Chainage
    tracks: list[Id] = Field(min_length=2)
    resistance_ohm: ResistanceOrZero = Field(
        default=0.0, description="catenary tie, per track to the post's busbar, Ω; 0 = solid"
    )
    rail_resistance_ohm: ResistanceOrZero = Field(
        default=0.0, description="rail tie, per track to the post's busbar, Ω; 0 = solid"
    )
    bond_rails: bool = Field(default=True, description="false: the rails are not tied")
    in_service: bool = Field(default=True, description="false: out of service, does not tie")


class SectionGap(StrictModel):
    id: Id
    chainage_m: Chainage
    track: Id


class PassiveControl(StrictModel):
    """Storage connected directly: current follows the line voltage (seed 000)."""

    mode: Literal["passive"]


#: a converter's set points, the fields of ``ConverterControl`` that live control may
#: change during a run (``netsim.engine.supply``, ``netsim.service.control``)
SET_POINTS = ("charge_above_v", "discharge_below_v")


class ConverterControl(StrictModel):
    """Converter-controlled storage: charge above one voltage, discharge below another."""

    mode: Literal["converter"]
    charge_above_v: Voltage
    discharge_below_v: Voltage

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
    voltage_v: list[Voltage]

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.soc, self.voltage_v, ("soc", "voltage_v"))
        check_increasing(self.soc, "soc values", "")
        return self


class Storage(StrictModel):
    """Stationary storage: ideal source E(SOC) + series R, parallel R across the source.

    ``thevenin``: a constant E (``open_circuit_voltage_v``), no SOC dynamics. Power and
    current limits: ``max_power_w`` / ``max_current_a`` for both directions, overridden
    per direction by ``max_charge_*`` / ``max_discharge_*``.
    """

    id: Id
    chainage_m: Chainage
    tracks: list[Id] = Field(min_length=1)
    technology: Literal["battery", "supercapacitor", "thevenin"]
    capacity_kwh: Energy | None = Field(
        default=None, description="stored energy at SOC 1, kWh; battery, supercapacitor"
    )
    open_circuit_voltage: OcvTable | None = Field(default=None, description="battery only: E(SOC)")
    open_circuit_voltage_v: Voltage | None = Field(
        default=None, description="thevenin only: the constant E, V"
    )
    rated_voltage_v: Voltage | None = Field(
        default=None, description="supercapacitor only: E at full charge; E = rated·√SOC"
    )
    series_resistance_ohm: Resistance
    parallel_resistance_ohm: Resistance | None = Field(
        default=None, description="self-discharge across the ideal source; absent = none"
    )
    max_power_w: Power | None = Field(default=None, description="both directions, W")
    max_charge_power_w: Power | None = Field(default=None, description="W; max_power_w")
    max_discharge_power_w: Power | None = Field(default=None, description="W; max_power_w")
    max_current_a: Current | None = Field(default=None, description="both directions, A")
    max_charge_current_a: Current | None = Field(default=None, description="A; max_current_a")
    max_discharge_current_a: Current | None = Field(default=None, description="A; max_current_a")
    efficiency: Efficiency = Field(
        default=0.95, description="η of seed 000 eq. 9, applied to charging energy"
    )
    soc_initial: Fraction = Field(
        default=0.5, description="outside the window it can only charge (below) / discharge"
    )
    soc_min: Fraction = 0.05
    soc_max: Fraction = 0.95
    control: PassiveControl | ConverterControl = Field(
        default_factory=lambda: PassiveControl(mode="passive"), discriminator="mode"
    )
    in_service: bool = Field(default=True, description="false: out of service, absent")

    @model_validator(mode="after")
    def _check(self) -> Self:
        tech = self.technology
        if tech == "battery" and self.open_circuit_voltage is None:
            raise ValueError("a battery needs open_circuit_voltage (soc/voltage_v table)")
        if tech == "supercapacitor" and self.rated_voltage_v is None:
            raise ValueError("a supercapacitor needs rated_voltage_v")
        if tech != "thevenin" and self.capacity_kwh is None:
            raise ValueError(f"a {tech} needs capacity_kwh")
        passive = self.control.mode == "passive"
        if tech == "thevenin" and passive and self.open_circuit_voltage_v is None:
            raise ValueError("a passive thevenin storage needs open_circuit_voltage_v")
        if not self.soc_min < self.soc_max:
            raise ValueError(f"soc_min ({self.soc_min:g}) must be < soc_max ({self.soc_max:g})")
        return self


class PowerSupply(StrictModel):
    """Conductors and elements, and the voltage limits trains get unless they have their own.

    Defaults of the limits follow EN 50163 by the line's nominal voltage (resolved in
    :func:`netsim.power.from_scenario.voltage_limits`)."""

    max_voltage_v: Voltage | None = Field(
        default=None,
        description="regeneration limit for trains without their own; "
        "default EN 50163 Umax2 (3900 V at 3 kV)",
    )
    min_voltage_v: Voltage | None = Field(
        default=None,
        description="full traction power at and above; default EN 50163 Umin1 (2000 V at 3 kV)",
    )
    zero_power_voltage_v: VoltageOrZero | None = Field(
        default=None,
        description="no traction power at and below; default nominal / 3 (1000 V at 3 kV)",
    )
    low_voltage_limitation: bool = Field(
        default=True, description="false: trains are pure constant-power loads"
    )
    traction_current_limitation: CurrentLimitTable | None = Field(
        default=None,
        description="table for trains without their own, instead of the min/zero ramp",
    )
    conductors: list[Conductor] = Field(min_length=1)
    substations: list[Substation] = Field(min_length=1)
    paralleling_posts: list[ParallelingPost] = Field(default_factory=list)
    section_gaps: list[SectionGap] = Field(default_factory=list)
    storage: list[Storage] = Field(default_factory=list)

    @model_validator(mode="after")
    def _one_rule(self) -> Self:
        ramp = self.min_voltage_v is not None or self.zero_power_voltage_v is not None
        if self.traction_current_limitation is not None and ramp:
            raise ValueError(
                "give either traction_current_limitation or min_voltage_v/zero_power_voltage_v"
            )
        if self.traction_current_limitation is not None and not self.low_voltage_limitation:
            raise ValueError(
                "traction_current_limitation given, but low_voltage_limitation is false"
            )
        return self
