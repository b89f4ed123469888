"""The snapshot file format (``netsim power solve SNAPSHOT``): pydantic models.

A snapshot is a scenario's power-supply section (the one schema,
:class:`netsim.scenario.power_supply.PowerSupply`, inline or from an ``include:``d part)
plus the tracks it spans (``tracks:`` with their lengths and ``nominal_voltage_v``, or a
scenario's ``line:`` section) and the trains at that instant. Every key is documented
in docs/power.md ("Snapshot format"); cross-references are checked in
:mod:`netsim.power.snapshot`.
"""

from __future__ import annotations

from typing import Self

from pydantic import Field, model_validator

from netsim.loading import StrictModel
from netsim.quantities import Chainage, Length, PowerOrZero, SignedPower, Voltage
from netsim.scenario.line import Id, Line
from netsim.scenario.power_supply import PowerSupply
from netsim.scenario.tables import CurrentLimitTable

__all__ = ["Snapshot", "SnapshotTrack", "SnapshotTrain"]


class SnapshotTrack(StrictModel):
    id: Id
    length_m: Length = Field(description="the track's length from chainage 0, m")


class SnapshotTrain(StrictModel):
    id: Id
    track: Id
    chainage_m: Chainage
    power_w: SignedPower = Field(
        description="at the pantograph, W; > 0 consuming, < 0 regenerating"
    )
    max_voltage_v: Voltage | None = Field(
        default=None, description="regeneration limit, V; default: power_supply's"
    )
    traction_current_limitation: CurrentLimitTable | None = Field(
        default=None, description="its own limitation table; default: power_supply's rule"
    )
    onboard_storage_max_w: PowerOrZero = Field(
        default=0.0, description="regeneration absorbed on board before the line, W"
    )


class Snapshot(StrictModel):
    """One instant: a power supply, the tracks it spans and the trains on them."""

    description: str | None = None
    include: list[str] = Field(default_factory=list, description="relative paths of parts")
    nominal_voltage_v: Voltage | None = Field(
        default=None, description="with tracks: the line's nominal voltage, V"
    )
    tracks: list[SnapshotTrack] | None = Field(default=None, min_length=1)
    line: Line | None = Field(default=None, description="a scenario's line instead of tracks")
    power_supply: PowerSupply
    trains: list[SnapshotTrain] = Field(default_factory=list)

    @model_validator(mode="after")
    def _tracks_or_line(self) -> Self:
        if (self.tracks is None) == (self.line is None):
            raise ValueError("give either tracks (with nominal_voltage_v) or a line section")
        if self.tracks is not None and self.nominal_voltage_v is None:
            raise ValueError("tracks need nominal_voltage_v")
        if self.line is not None and self.nominal_voltage_v is not None:
            raise ValueError("nominal_voltage_v comes from line.electrification; do not repeat it")
        return self

    @property
    def nominal_v(self) -> float:
        if self.line is not None:
            return self.line.electrification.nominal_voltage_v
        assert self.nominal_voltage_v is not None  # checked above
        return self.nominal_voltage_v

    def track_lengths(self) -> dict[str, float]:
        """Length (m) by track id; a line's tracks all span it."""
        if self.line is not None:
            return dict.fromkeys(self.line.track_ids(), self.line.length_m)
        return {t.id: t.length_m for t in self.tracks or []}
