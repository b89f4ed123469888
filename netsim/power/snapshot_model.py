"""The snapshot file format (``netsim power solve SNAPSHOT``): pydantic models.

Every key, unit and default is documented in docs/power.md ("Snapshot format").
Cross-references (conductor ids, positions within conductor lengths, unique ids)
are checked in :mod:`netsim.power.snapshot`, after the per-field validation here.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Literal

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.scenario.tables import CurrentLimitTable, check_inverter

__all__ = ["Snapshot"]

Pos = Field(ge=0.0)
Ohm = Field(ge=0.0)
PosOhm = Field(gt=0.0)
Volt = Field(gt=0.0)


def _one_limitation_rule(item: Train | Snapshot) -> None:
    """A table or a ramp (``min_voltage_v``/``zero_power_voltage_v``), not both."""
    ramp = item.min_voltage_v is not None or item.zero_power_voltage_v is not None
    if item.traction_current_limitation is not None and ramp:
        raise ValueError(
            "give either traction_current_limitation or min_voltage_v/zero_power_voltage_v"
        )


class Conductor(StrictModel):
    id: str
    length_m: float = Field(gt=0.0)
    catenary_ohm_per_km: float = Field(gt=0.0)
    rail_ohm_per_km: float = Ohm


class Substation(StrictModel):
    id: str
    position_m: float = Pos
    conductors: list[str] = Field(min_length=1)
    no_load_voltage_v: float = Volt
    internal_resistance_ohm: float = PosOhm
    reversible: bool = False
    max_current_a: float | None = Field(default=None, gt=0.0)
    max_return_current_a: float | None = Field(default=None, gt=0.0)
    inverter_voltage_v: float | None = Field(default=None, gt=0.0)

    @model_validator(mode="after")
    def _inverter(self) -> Substation:
        check_inverter(self.inverter_voltage_v, self.no_load_voltage_v, self.reversible,
                       "reversible: true")  # fmt: skip
        return self


class ParallelingPost(StrictModel):
    id: str
    position_m: float = Pos
    conductors: list[str] = Field(min_length=1)
    resistance_ohm: float = Field(default=0.0, ge=0.0)
    rail_resistance_ohm: float = Field(default=0.0, ge=0.0)
    bond_rails: bool = True


class SectionGap(StrictModel):
    conductor: str
    position_m: float = Pos


class OcvPoint(StrictModel):
    soc: float = Field(ge=0.0, le=1.0)
    voltage_v: float = Volt


class Storage(StrictModel):
    id: str
    position_m: float = Pos
    conductors: list[str] = Field(min_length=1)
    series_resistance_ohm: float = PosOhm
    open_circuit_voltage_v: float | None = Field(default=None, gt=0.0)
    model: Literal["thevenin", "battery", "supercapacitor"] = "thevenin"
    ocv_table: list[OcvPoint] | None = None
    max_voltage_v: float | None = Field(default=None, gt=0.0)
    capacity_kwh: float | None = Field(default=None, gt=0.0)
    initial_soc: float = Field(default=0.5, ge=0.0, le=1.0)
    soc_min: float = Field(default=0.0, ge=0.0, le=1.0)
    soc_max: float = Field(default=1.0, ge=0.0, le=1.0)
    parallel_resistance_ohm: float | None = Field(default=None, gt=0.0)
    efficiency: float = Field(default=1.0, gt=0.0, le=1.0)
    control: Literal["passive", "converter"] = "passive"
    charge_above_v: float | None = Field(default=None, gt=0.0)
    discharge_below_v: float | None = Field(default=None, gt=0.0)
    max_charge_power_w: float | None = Field(default=None, gt=0.0)
    max_discharge_power_w: float | None = Field(default=None, gt=0.0)
    max_charge_current_a: float | None = Field(default=None, gt=0.0)
    max_discharge_current_a: float | None = Field(default=None, gt=0.0)

    @model_validator(mode="after")
    def _consistent(self) -> Storage:
        if (
            self.model == "thevenin"
            and self.control == "passive"
            and self.open_circuit_voltage_v is None
        ):
            raise ValueError("a thevenin storage needs open_circuit_voltage_v")
        if self.model == "battery":
            if not self.ocv_table or len(self.ocv_table) < 2:
                raise ValueError("a battery needs ocv_table with at least two points")
            socs = [p.soc for p in self.ocv_table]
            if any(b <= a for a, b in pairwise(socs)):
                raise ValueError("ocv_table soc values must increase")
        if self.model == "supercapacitor" and self.max_voltage_v is None:
            raise ValueError("a supercapacitor needs max_voltage_v (its voltage at SOC 1)")
        if self.model != "thevenin" and self.capacity_kwh is None:
            raise ValueError(f"a {self.model} needs capacity_kwh")
        if self.soc_min > self.soc_max:
            raise ValueError(f"soc_min ({self.soc_min}) must not exceed soc_max ({self.soc_max})")
        if self.control == "converter":
            if self.charge_above_v is None or self.discharge_below_v is None:
                raise ValueError("converter control needs charge_above_v and discharge_below_v")
            if self.discharge_below_v > self.charge_above_v:
                raise ValueError("discharge_below_v must not exceed charge_above_v")
        return self


class Train(StrictModel):
    id: str
    conductor: str
    position_m: float = Pos
    power_w: float
    max_voltage_v: float | None = Field(default=None, gt=0.0)
    min_voltage_v: float | None = Field(default=None, ge=0.0)
    zero_power_voltage_v: float | None = Field(default=None, ge=0.0)
    traction_current_limitation: CurrentLimitTable | None = None
    onboard_storage_max_w: float = Field(default=0.0, ge=0.0)

    @model_validator(mode="after")
    def _one_rule(self) -> Train:
        _one_limitation_rule(self)
        return self


class Snapshot(StrictModel):
    nominal_voltage_v: float = Volt
    max_voltage_v: float | None = Field(default=None, gt=0.0)
    min_voltage_v: float | None = Field(default=None, ge=0.0)
    zero_power_voltage_v: float | None = Field(default=None, ge=0.0)
    low_voltage_limitation: bool = True
    traction_current_limitation: CurrentLimitTable | None = None
    conductors: list[Conductor] = Field(min_length=1)
    substations: list[Substation] = Field(default_factory=list)
    paralleling_posts: list[ParallelingPost] = Field(default_factory=list)
    section_gaps: list[SectionGap] = Field(default_factory=list)
    storage: list[Storage] = Field(default_factory=list)
    trains: list[Train] = Field(default_factory=list)

    @model_validator(mode="after")
    def _one_rule(self) -> Snapshot:
        _one_limitation_rule(self)
        return self

    @property
    def max_v(self) -> float:
        return (
            self.max_voltage_v if self.max_voltage_v is not None else 1.3 * self.nominal_voltage_v
        )

    @property
    def min_v(self) -> float:
        return (
            self.min_voltage_v
            if self.min_voltage_v is not None
            else 2.0 / 3.0 * self.nominal_voltage_v
        )

    @property
    def zero_v(self) -> float:
        if self.zero_power_voltage_v is not None:
            return self.zero_power_voltage_v
        return self.nominal_voltage_v / 3.0
