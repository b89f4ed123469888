"""The scenario: one railway (line, rolling stock, power supply, timetable) and a run window."""

from __future__ import annotations

from typing import Annotated, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.scenario.line import Id, Line
from netsim.scenario.power_supply import PowerSupply
from netsim.scenario.rolling_stock import RollingStock
from netsim.scenario.timetable import TimeOfDay, Timetable

__all__ = ["Scenario", "Simulation"]


class Simulation(StrictModel):
    start: TimeOfDay = Field(description="simulated time window start")
    end: TimeOfDay = Field(description="simulated time window end")
    step_s: Annotated[float, Field(ge=0.01, le=10)] = Field(default=1.0, description="time step, s")

    @model_validator(mode="after")
    def _order(self) -> Self:
        if self.end <= self.start:
            raise ValueError("end must be after start")
        return self


class Scenario(StrictModel):
    """A whole scenario. ``include`` lists files (relative to this one) that provide
    sections; each section comes from one file, except ``rolling_stock``, whose
    entries may be spread over several files."""

    name: str
    description: str | None = None
    include: list[str] = Field(default_factory=list, description="relative paths of parts")
    simulation: Simulation
    line: Line
    rolling_stock: dict[Id, RollingStock] = Field(min_length=1)
    power_supply: PowerSupply
    timetable: Timetable
