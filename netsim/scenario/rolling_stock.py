"""Rolling stock: everything netsim's train physics needs to know about one train type.

Forces follow seed 000 eq. 1–6 and seed 001 eq. 1–5: tabulated traction and
electric-brake efforts cut by maximum power and by adhesion, Davis running
resistance, rotating-mass factor (1+γ), a first-order lag on applied efforts,
mechanical and electrical efficiencies, auxiliaries and optional on-board storage.
"""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.quantities import (
    Deceleration,
    Duration,
    Energy,
    ForceN,
    Fraction,
    Mass,
    MassOrZero,
    Power,
    PowerOrZero,
    Speed,
    SpeedOrZero,
    TrainLength,
    Voltage,
)
from netsim.quantities import Efficiency as EfficiencyValue
from netsim.scenario.tables import (
    CurrentLimitTable,
    EfficiencyByCurrent,
    EfficiencyBySpeed,
    EffortTable,
    check_columns,
    check_increasing,
)

__all__ = [
    "Adhesion",
    "Braking",
    "DavisResistance",
    "OnboardStorage",
    "RollingStock",
    "Traction",
]


class DavisResistance(StrictModel):
    """Running resistance of the whole train R(v) = A + B·v + C·v², v in m/s, R in N."""

    a_n: ForceN = Field(description="constant term A, N")
    b_n_per_m_per_s: ForceN = Field(description="linear term B, N per m/s")
    c_n_per_m_per_s2: ForceN = Field(description="quadratic term C, N per (m/s)^2")


class MullerAdhesion(StrictModel):
    """Muller: μ(v) = μ0 / (1 + K·v_kmh) (seed 000 eq. 3)."""

    model: Literal["muller"]
    mu0: Annotated[float, Field(gt=0, le=1)] = Field(description="static friction factor μ0")
    k_per_kmh: Annotated[float, Field(ge=0, le=0.1)] = Field(
        description="Muller K, 1/(km/h); 0.005–0.011 in seed 000"
    )


class CurtiusKnifflerAdhesion(StrictModel):
    """Curtius–Kniffler: μ(v) = scale · (7.5/(v_kmh + 44) + 0.161)."""

    model: Literal["curtius_kniffler"]
    scale: Annotated[float, Field(gt=0, le=1.5)] = Field(
        default=1.0, description="multiplier for rail condition (1 = dry)"
    )


class TableAdhesion(StrictModel):
    """Tabulated μ(v), e.g. TSI limits."""

    model: Literal["table"]
    speed_kmh: list[SpeedOrZero]
    mu: list[Annotated[float, Field(gt=0, le=1)]]

    @model_validator(mode="after")
    def _check(self) -> Self:
        check_columns(self.speed_kmh, self.mu, ("speed_kmh", "mu"))
        check_increasing(self.speed_kmh, "speeds", "km/h")
        return self


Adhesion = Annotated[
    MullerAdhesion | CurtiusKnifflerAdhesion | TableAdhesion, Field(discriminator="model")
]


class Traction(StrictModel):
    """Traction: maximum effort at the wheel F(v), capped by power and adhesion."""

    effort: EffortTable
    max_power_w: Power = Field(description="maximum traction power at the wheel, W")
    motored_weight_share: Fraction = Field(
        description="k_m: share of the train's weight on motored axles (seed 000 eq. 1)"
    )


class ElectricBrake(StrictModel):
    effort: EffortTable
    max_power_w: Power = Field(description="maximum electric braking power at the wheel, W")
    rheostat_max_power_w: PowerOrZero | None = Field(
        default=None,
        description="on-board braking resistor rating (electrical side), W; absent: no resistor, "
        "so regeneration the line refuses cuts the electric brake and the pneumatic brake "
        "takes over",
    )


class PneumaticBrake(StrictModel):
    """Friction brake, given as the deceleration it alone gives the loaded train on the level."""

    service_deceleration_m_per_s2: Deceleration
    emergency_deceleration_m_per_s2: Deceleration

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.emergency_deceleration_m_per_s2 < self.service_deceleration_m_per_s2:
            raise ValueError(
                "emergency_deceleration_m_per_s2 must be >= service_deceleration_m_per_s2"
            )
        return self


class Braking(StrictModel):
    electric: ElectricBrake | None = Field(default=None, description="absent: no electric brake")
    pneumatic: PneumaticBrake
    blending: Literal["electric_first", "proportional", "pneumatic_only"] = Field(
        default="electric_first",
        description="how a braking request is shared; electric_first maximises regeneration "
        "(seed 000's choice)",
    )
    service_deceleration_m_per_s2: Deceleration = Field(
        default=0.6, description="deceleration the driver plans stops with (≤ what the brakes give)"
    )


class Efficiency(StrictModel):
    mechanical: EfficiencyBySpeed | EfficiencyValue = Field(
        default=0.97, description="gear efficiency: a constant or a table by speed"
    )
    electrical: EfficiencyByCurrent | EfficiencyValue = Field(
        default=0.90, description="converter + motor efficiency: a constant or a table by current"
    )


class OnboardStorage(StrictModel):
    capacity_kwh: Energy
    max_power_w: Power
    efficiency: EfficiencyValue = 0.95
    soc_min: Fraction = 0.1
    soc_max: Fraction = 0.9
    soc_initial: Fraction = 0.5

    @model_validator(mode="after")
    def _check(self) -> Self:
        if not self.soc_min < self.soc_max:
            raise ValueError(f"soc_min ({self.soc_min:g}) must be < soc_max ({self.soc_max:g})")
        if not self.soc_min <= self.soc_initial <= self.soc_max:
            raise ValueError("soc_initial must lie between soc_min and soc_max")
        return self


class RollingStock(StrictModel):
    """One train type (a unit; multiple units multiply mass, efforts and powers)."""

    name: str | None = None
    source: str | None = Field(default=None, description="where the numbers come from")
    tare_mass_t: Mass = Field(description="empty mass, t")
    load_mass_t: MassOrZero = Field(default=0.0, description="payload in service, t")
    length_m: TrainLength
    rotating_mass_factor: Annotated[float, Field(ge=1, le=2)] = Field(
        description="1 + γ: inertia of rotating parts as a share of the mass (seed 001 eq. 1)"
    )
    max_speed_kmh: Speed
    davis: DavisResistance
    traction: Traction
    braking: Braking
    adhesion: Adhesion
    effort_time_constant_s: Duration = Field(
        default=1.0, description="first-order lag on applied efforts, s (0 = instantaneous)"
    )
    efficiency: Efficiency = Field(default_factory=Efficiency)
    auxiliary_power_w: PowerOrZero = Field(default=0.0, description="auxiliaries, W, always drawn")
    max_regen_voltage_v: Voltage | None = Field(
        default=None,
        description="regeneration stops raising the line above this, V; "
        "default: the power supply's",
    )
    traction_current_limitation: CurrentLimitTable | None = Field(
        default=None,
        description="allowed share of traction power vs pantograph voltage; "
        "default: the power supply's rule",
    )
    onboard_storage: OnboardStorage | None = None

    @property
    def mass_kg(self) -> float:
        """Mass in service (tare + load), kg."""
        return (self.tare_mass_t + self.load_mass_t) * 1000.0

    @model_validator(mode="after")
    def _check(self) -> Self:
        top = self.traction.effort.speed_kmh[-1]
        if top < self.max_speed_kmh:
            raise ValueError(
                f"traction.effort must reach max_speed_kmh ({top:g} km/h < {self.max_speed_kmh:g})"
            )
        return self
