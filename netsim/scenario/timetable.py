"""Timetable: services, repeating patterns and circulations.

Times are ``"HH:MM"`` or ``"HH:MM:SS"`` strings (up to 47:59:59 for services past
midnight) or seconds since midnight; inside netsim they are seconds.
"""

from __future__ import annotations

import functools
import re
from typing import Annotated, Any, Self

from pydantic import BeforeValidator, Field, WithJsonSchema, model_validator

from netsim.loading import StrictModel
from netsim.quantities import Duration, Minutes
from netsim.scenario.line import Id

__all__ = [
    "Circulation",
    "Repeat",
    "Service",
    "Stop",
    "TimeOfDay",
    "Timetable",
    "format_time",
    "parse_time",
]

_TIME = re.compile(r"^(\d{1,2}):([0-5]\d)(?::([0-5]\d(?:\.\d+)?))?$")
MAX_TIME_S = 48 * 3600.0


def parse_time(value: Any) -> float:
    """``"06:30"`` / ``"06:30:15"`` / seconds -> seconds since midnight."""
    if isinstance(value, str):
        return _parse_text(value)
    if isinstance(value, bool):
        raise ValueError(f"expected a time as 'HH:MM[:SS]' or seconds, got {value!r}")
    if isinstance(value, int | float):
        return _in_range(float(value), value)
    raise ValueError(f"expected a time as 'HH:MM[:SS]' or seconds, got {type(value).__name__}")


@functools.lru_cache(maxsize=4096)
def _parse_text(value: str) -> float:
    """Cached: a large timetable repeats the same few thousand times many times over."""
    m = _TIME.match(value.strip())
    if m is None:
        raise ValueError(f"expected a time as 'HH:MM' or 'HH:MM:SS', got {value!r}")
    return _in_range(int(m.group(1)) * 3600 + int(m.group(2)) * 60 + float(m.group(3) or 0), value)


def _in_range(seconds: float, value: Any) -> float:
    if not 0 <= seconds < MAX_TIME_S:
        raise ValueError(f"time must be between 00:00 and 47:59:59 ({value!r} given)")
    return seconds


def format_time(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


TimeOfDay = Annotated[
    float,
    BeforeValidator(parse_time),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "string", "pattern": _TIME.pattern},
                {"type": "number", "minimum": 0, "exclusiveMaximum": MAX_TIME_S},
            ],
            "description": "'HH:MM[:SS]' or seconds since midnight",
        }
    ),
]


class Stop(StrictModel):
    """A stop at a station of the route. The first stop has only a departure, the last
    only an arrival; intermediate stops give arrival and departure, or one of them and
    ``dwell_s``."""

    station: Id
    arrival: TimeOfDay | None = None
    departure: TimeOfDay | None = None
    dwell_s: Duration | None = None

    @model_validator(mode="after")
    def _times(self) -> Self:
        if self.arrival is None and self.departure is None and self.dwell_s is None:
            raise ValueError("a stop needs arrival, departure or dwell_s")
        if self.arrival is not None and self.departure is not None:
            if self.departure < self.arrival:
                raise ValueError("departure must not be before arrival")
            if self.dwell_s is not None and self.dwell_s > self.departure - self.arrival:
                raise ValueError("dwell_s must fit between arrival and departure")
        return self


class Repeat(StrictModel):
    """Repeat a service every ``every_min`` minutes, shifting all its times, until ``until``."""

    every_min: Minutes = Field(description="period, min (0.5 min to a day)")
    until: TimeOfDay = Field(description="last departure no later than this")
    number_step: int = Field(
        default=1, ge=1, le=10_000, description="added to a trailing number in the id for each copy"
    )


class Service(StrictModel):
    id: Id
    rolling_stock: Id
    units: int = Field(default=1, ge=1, le=4, description="units coupled (multiple traction)")
    track: Id | None = Field(
        default=None, description="running track; default: the track of the service's direction"
    )
    route: list[Id] = Field(min_length=2, description="station ids in running order")
    departure: TimeOfDay = Field(description="departure from the first station")
    stops: list[Stop] = Field(
        default_factory=list,
        description="timed stops; route stations not listed are passed without stopping "
        "(the first and last station are always stops)",
    )
    repeat: Repeat | None = None

    @model_validator(mode="after")
    def _check(self) -> Self:
        if len(set(self.route)) != len(self.route):
            raise ValueError("route must not visit a station twice (use a circulation)")
        if self.repeat is not None and self.repeat.until < self.departure:
            raise ValueError("repeat.until must not be before departure")
        return self


class Circulation(StrictModel):
    """One unit running several services in turn, reversing at the termini."""

    id: Id
    services: list[Id] = Field(min_length=2)
    min_turnaround_s: Duration = 300.0


class Timetable(StrictModel):
    services: list[Service] = Field(min_length=1)
    circulations: list[Circulation] = Field(default_factory=list)
