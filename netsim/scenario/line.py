"""Infrastructure: stations, tracks, gradient, curves, speed limits, signals, crossovers.

Chainage (``*_m``) is measured along the line from its origin and increases in
the *up* direction. A gradient is positive uphill for a train running up; a
train running down sees it with the opposite sign.
"""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.quantities import Chainage, Length, Speed, TrainLength, Voltage

__all__ = [
    "DEFAULT_PLATFORM_LENGTH_M",
    "Crossover",
    "Curve",
    "Electrification",
    "Gradient",
    "Line",
    "Platform",
    "Signals",
    "SpeedLimit",
    "Station",
    "Track",
]

Id = Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.:+-]+$")]
#: a platform whose length is not given (and a station without platforms) is this long, m
DEFAULT_PLATFORM_LENGTH_M = 400.0


class Electrification(StrictModel):
    system: Literal["dc"] = Field(default="dc", description="only DC is modelled")
    nominal_voltage_v: Voltage = Field(description="e.g. 3000, 1500 or 750")


class Track(StrictModel):
    id: Id
    direction: Literal["up", "down", "both"] = Field(
        description="normal running direction: up = increasing chainage"
    )
    name: str | None = None


class Platform(StrictModel):
    track: Id
    stop_position_m: Chainage = Field(description="chainage where the train's head stops, m")
    length_m: TrainLength = DEFAULT_PLATFORM_LENGTH_M


class Station(StrictModel):
    id: Id
    name: str
    chainage_m: Chainage
    platforms: list[Platform] = Field(
        default_factory=list,
        description="stop positions by track; default: the station chainage on every track",
    )
    turnback: bool = Field(default=False, description="trains may reverse here")


class _Range(StrictModel):
    from_m: Chainage
    to_m: Chainage

    @model_validator(mode="after")
    def _order(self) -> Self:
        if self.to_m <= self.from_m:
            raise ValueError(f"to_m ({self.to_m:g}) must be greater than from_m ({self.from_m:g})")
        return self


class Gradient(_Range):
    gradient_permille: Annotated[float, Field(ge=-80, le=80)] = Field(
        description="‰, positive uphill in the up direction"
    )


class Curve(_Range):
    radius_m: Annotated[float, Field(ge=50, le=1e5)] = Field(
        description="m; at least 50 m, above 100 km a curve is straight"
    )


class SpeedLimit(_Range):
    """A permitted speed over a chainage range. Limits may overlap: where several cover
    a point of a track, the lowest applies (list the line speed, then lower limits)."""

    speed_kmh: Speed
    tracks: list[Id] | None = Field(default=None, description="default: every track")


class Signals(StrictModel):
    """Block signals: a regular block length, or explicit positions per track."""

    block_length_m: Length | None = None
    positions_m: dict[Id, list[Chainage]] | None = None

    @model_validator(mode="after")
    def _one(self) -> Self:
        if (self.block_length_m is None) == (self.positions_m is None):
            raise ValueError("give exactly one of block_length_m or positions_m")
        return self


class Crossover(StrictModel):
    id: Id
    chainage_m: Chainage
    from_track: Id
    to_track: Id
    speed_kmh: Speed = 60.0

    @model_validator(mode="after")
    def _distinct(self) -> Self:
        if self.from_track == self.to_track:
            raise ValueError("from_track and to_track must differ")
        return self


class Line(StrictModel):
    id: Id
    name: str | None = None
    length_m: Length
    electrification: Electrification
    tracks: list[Track] = Field(min_length=1)
    stations: list[Station] = Field(min_length=2)
    gradients: list[Gradient] = Field(default_factory=list, description="unlisted: level")
    curves: list[Curve] = Field(default_factory=list, description="unlisted: straight")
    speed_limits: list[SpeedLimit] = Field(min_length=1)
    signals: Signals
    crossovers: list[Crossover] = Field(default_factory=list)

    def track_ids(self) -> list[str]:
        return [t.id for t in self.tracks]

    def station(self, station_id: str) -> Station | None:
        return next((s for s in self.stations if s.id == station_id), None)
