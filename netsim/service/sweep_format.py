"""The sweep file (``netsim sweep SWEEP``): a base document and the parameters to vary.

    name: tiny-braking-power
    study: timetable            # timetable | n-1 | braking-curve | braking-manoeuvre
    scenario: ../tiny.yaml      # the base (braking-curve: case: a braking case file)
    window: {from: "08:00", until: "08:15"}
    parameters:                 # the runs are the cartesian product of these axes
      - path: rolling_stock.emu.braking.electric.max_power_w
        values: [1.0e6, 2.0e6]
      - path: power_supply.substations.SSE_A.no_load_voltage_v
        range: {from: 3400, to: 3800, step: 200}     # both ends included
      - zip:                    # varied together, one value of each per run
          - {path: ..., values: [...]}
          - {path: ..., values: [...]}

``braking-manoeuvre`` (seed 000) adds ``manoeuvre:`` (rolling stock, track, span between
two substations, start chainage) and takes two parameters that are not fields of the
scenario, ``braking_request`` (0 < r <= 1) and ``braking_position`` (0..1 of the span).
``n-1`` adds one axis in front: the base, then each substation in service in the base
out of service in turn. The models here only say what the file may contain; the plan
(:mod:`netsim.service.sweep_plan`) applies every run's values to the base and validates
each variant before any run starts.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.scenario.timetable import TimeOfDay

__all__ = ["MAX_RUNS", "Axis", "ManoeuvreSpec", "Parameter", "Range", "Span", "Sweep", "Window"]

#: most runs one sweep may expand to (docs/sweeps.md)
MAX_RUNS = 10_000
#: a range's bounds and step: any field's range is narrower (netsim.quantities)
_BOUND = 1.0e12

Number = Annotated[float, Field(ge=-_BOUND, le=_BOUND, allow_inf_nan=False)]
Scalar = Annotated[
    bool | int | float | str, Field(union_mode="left_to_right", description="a field's value")
]


class Range(StrictModel):
    """``from``, ``from + step``, … up to ``to`` (included when it falls on a step)."""

    start: Number = Field(alias="from", description="first value")
    to: Number = Field(description="last value (included when it falls on a step)")
    step: Annotated[float, Field(gt=0, le=_BOUND)] = Field(description="increment, > 0")

    @model_validator(mode="after")
    def _not_empty(self) -> Self:
        if self.to < self.start:
            raise ValueError(f"empty range: 'to' ({self.to:g}) is below 'from' ({self.start:g})")
        if (self.to - self.start) / self.step >= MAX_RUNS:
            raise ValueError(f"the range has more than {MAX_RUNS:,} values")
        return self

    def values(self) -> list[float | int]:
        n = math.floor((self.to - self.start) / self.step * (1 + 1e-12)) + 1
        out = [self.start + k * self.step for k in range(n)]
        if all(float(x).is_integer() for x in (self.start, self.step)):
            return [round(x) for x in out]  # an integer field stays an integer
        return [round(x, 12) for x in out]


class Parameter(StrictModel):
    """One field by path, with its values listed or as a range."""

    path: str = Field(min_length=1, max_length=300, description="dotted path of the field")
    values: list[Scalar] | None = Field(
        default=None, min_length=1, max_length=MAX_RUNS, description="the values, in order"
    )
    range: Range | None = None

    @model_validator(mode="after")
    def _one_source(self) -> Self:
        if (self.values is None) == (self.range is None):
            raise ValueError("give either 'values' or 'range' (exactly one)")
        return self

    def expand(self) -> list[bool | int | float | str]:
        if self.values is not None:
            return list(self.values)
        assert self.range is not None
        return list(self.range.values())


class Axis(StrictModel):
    """One axis of the product: a parameter (``path`` with ``values`` or ``range``), or
    ``zip``: parameters varied together, the k-th run of the axis taking the k-th value of
    each."""

    path: str | None = Field(default=None, min_length=1, max_length=300)
    values: list[Scalar] | None = Field(default=None, min_length=1, max_length=MAX_RUNS)
    range: Range | None = None
    zip: list[Parameter] | None = Field(default=None, min_length=2, max_length=50)

    @model_validator(mode="after")
    def _one_kind(self) -> Self:
        if self.zip is None:
            if self.path is None:
                raise ValueError("an axis needs 'path' (a parameter) or 'zip' (several)")
            if (self.values is None) == (self.range is None):
                raise ValueError("give either 'values' or 'range' (exactly one)")
            return self
        if self.path is not None or self.values is not None or self.range is not None:
            raise ValueError("an axis is either a parameter (path:) or zip:, not both")
        lengths = [len(p.expand()) for p in self.zip]
        if len(set(lengths)) > 1:
            raise ValueError(f"zipped parameters need as many values each, got {lengths}")
        return self

    def members(self) -> list[Parameter]:
        """The parameters of this axis (one, or the zipped ones)."""
        if self.zip is not None:
            return list(self.zip)
        assert self.path is not None
        return [Parameter(path=self.path, values=self.values, range=self.range)]


class Window(StrictModel):
    """The simulated part of the day (default: the scenario's ``simulation``)."""

    start: TimeOfDay = Field(alias="from", description="start, 'HH:MM[:SS]'")
    until: TimeOfDay = Field(description="end, 'HH:MM[:SS]'")

    @model_validator(mode="after")
    def _order(self) -> Self:
        if self.until <= self.start:
            raise ValueError("'until' must be after 'from'")
        return self


class Span(StrictModel):
    """The span between two substations (by id), in the direction of travel."""

    start: str = Field(alias="from", min_length=1, max_length=100, description="substation id")
    to: str = Field(min_length=1, max_length=100, description="substation id")


class ManoeuvreSpec(StrictModel):
    """The braking-manoeuvre study (seed 000): one train, full traction to a speed, coast,
    brake from ``braking_position`` of the span with ``braking_request`` (both parameters
    of the sweep, by those names) until standstill (:mod:`netsim.service.manoeuvre`)."""

    rolling_stock: str = Field(min_length=1, max_length=100, description="rolling stock id")
    track: str = Field(min_length=1, max_length=100, description="track id")
    span: Span
    start_m: Annotated[float, Field(ge=0, le=1e7)] = Field(description="start chainage, m")
    target_speed_m_per_s: Annotated[float, Field(gt=0, le=150)] = 70.0
    max_duration_s: Annotated[float, Field(gt=0, le=86_400)] = 3600.0
    reversible_substations: bool = Field(
        default=True,
        description="true: every substation takes regeneration back (seed 000's 'real "
        "voltage generators'); false: the scenario's own types",
    )


class Sweep(StrictModel):
    name: str = Field(min_length=1, max_length=200)
    description: str | None = None
    study: Literal["timetable", "n-1", "braking-curve", "braking-manoeuvre"] = Field(
        default="timetable",
        description="timetable: coupled runs of the scenario; n-1: the same, the base and "
        "each substation out in turn; braking-curve: the braking calculator on a case; "
        "braking-manoeuvre: one train braking in a span (seed 000), no SUMO",
    )
    scenario: str | None = Field(default=None, description="base scenario, relative path")
    case: str | None = Field(default=None, description="base braking case (braking-curve)")
    window: Window | None = None
    step_s: Annotated[float, Field(ge=0.01, le=10)] | None = None
    power: bool = Field(default=True, description="false: ideal supply (the baseline)")
    manoeuvre: ManoeuvreSpec | None = Field(default=None, description="braking-manoeuvre")
    parameters: list[Axis] = Field(default_factory=list, max_length=50)

    @model_validator(mode="after")
    def _base(self) -> Self:
        if self.study == "braking-curve":
            if self.case is None or self.scenario is not None:
                raise ValueError("a braking-curve study names a 'case:' (and no scenario)")
        elif self.scenario is None or self.case is not None:
            raise ValueError(f"a {self.study} study names a 'scenario:' (and no case)")
        if (self.study == "braking-manoeuvre") != (self.manoeuvre is not None):
            raise ValueError("'manoeuvre:' goes with study: braking-manoeuvre (and only there)")
        if self.study == "braking-manoeuvre" and not self.power:
            raise ValueError("a braking-manoeuvre study needs the power network (power: true)")
        if self.study == "n-1" and not self.power:
            raise ValueError("an n-1 study needs the power network (power: true)")
        return self

    @property
    def base(self) -> str:
        base = self.scenario if self.scenario is not None else self.case
        assert base is not None
        return base
