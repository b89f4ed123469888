"""The narrow interface between the recording sink and Rerun, and its in-memory twin.

A ``Recorder`` takes columns: every call carries many time steps (``times_s``: the
``sim_time`` timeline, seconds since the scenario's start) of one or more entities, never
one value. ``RerunRecorder`` (``netsim.service.rerun_recorder``) writes them to an
``.rrd`` file; ``MemoryRecorder`` keeps them for the tests of the batching logic.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from netsim.service.line_map import Layer, LineMap

if TYPE_CHECKING:
    from netsim.engine.model import RunModel

__all__ = ["MemoryRecorder", "PointsColumn", "Recorder", "ScalarsColumn", "StripsColumn"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
ColorArray = NDArray[np.uint8]


class Recorder(Protocol):
    def begin(self, run: RunModel, line_map: LineMap) -> None:
        """The run starts (the recorder writes its layout)."""

    def static(self, path: str, layer: Layer) -> None:
        """Log ``layer`` (points or line strips) once, for every time."""

    def scalars(self, paths: Sequence[str], times_s: FloatArray, values: FloatArray) -> None:
        """Time series: ``values[k]`` (one per time) of entity ``paths[k]``."""

    def points(
        self,
        path: str,
        times_s: FloatArray,
        *,
        lengths: IntArray,
        positions: FloatArray,
        colors: ColorArray,
        labels: Sequence[str],
    ) -> None:
        """Moving points: ``lengths[i]`` rows of ``positions`` (n, 2), ``colors`` (n, 4)
        and ``labels`` at ``times_s[i]``."""

    def strips(self, path: str, times_s: FloatArray, strips: FloatArray) -> None:
        """One line strip per time: ``strips[i]`` (n_points, 2) at ``times_s[i]``."""

    def close(self) -> None:
        """Everything written (the file complete)."""


@dataclass
class ScalarsColumn:
    times_s: FloatArray
    values: FloatArray


@dataclass
class PointsColumn:
    times_s: FloatArray
    lengths: IntArray
    positions: FloatArray
    colors: ColorArray
    labels: list[str]


@dataclass
class StripsColumn:
    times_s: FloatArray
    strips: FloatArray


@dataclass
class MemoryRecorder:
    """Every call kept, by entity path, in the order made (``calls`` counts them)."""

    statics: dict[str, Layer] = field(default_factory=dict)
    series: dict[str, list[ScalarsColumn]] = field(default_factory=dict)
    moving: dict[str, list[PointsColumn]] = field(default_factory=dict)
    lines: dict[str, list[StripsColumn]] = field(default_factory=dict)
    calls: int = 0
    begun: bool = False
    closed: bool = False

    def begin(self, run: RunModel, line_map: LineMap) -> None:
        self.begun = True

    def static(self, path: str, layer: Layer) -> None:
        self.calls += 1
        self.statics[path] = layer

    def scalars(self, paths: Sequence[str], times_s: FloatArray, values: FloatArray) -> None:
        self.calls += 1
        if len(paths) != values.shape[0] or values.shape[1] != times_s.size:
            raise ValueError(f"{len(paths)} paths, values {values.shape}, {times_s.size} times")
        for k, p in enumerate(paths):
            self.series.setdefault(p, []).append(ScalarsColumn(times_s.copy(), values[k].copy()))

    def points(
        self,
        path: str,
        times_s: FloatArray,
        *,
        lengths: IntArray,
        positions: FloatArray,
        colors: ColorArray,
        labels: Sequence[str],
    ) -> None:
        self.calls += 1
        n = int(lengths.sum())
        if (
            lengths.size != times_s.size
            or not positions.shape[0] == colors.shape[0] == len(labels) == n
        ):
            raise ValueError("points: lengths, positions, colors and labels disagree")
        self.moving.setdefault(path, []).append(
            PointsColumn(
                times_s.copy(), lengths.copy(), positions.copy(), colors.copy(), list(labels)
            )
        )

    def strips(self, path: str, times_s: FloatArray, strips: FloatArray) -> None:
        self.calls += 1
        if strips.shape[0] != times_s.size:
            raise ValueError(f"{strips.shape[0]} strips for {times_s.size} times")
        self.lines.setdefault(path, []).append(StripsColumn(times_s.copy(), strips.copy()))

    def close(self) -> None:
        self.closed = True

    # ---- reading back (tests) -------------------------------------------------------
    def series_of(self, path: str) -> tuple[FloatArray, FloatArray]:
        """All times and values logged for ``path``, concatenated."""
        cols = self.series.get(path, [])
        if not cols:
            return np.zeros(0), np.zeros(0)
        return np.concatenate([c.times_s for c in cols]), np.concatenate([c.values for c in cols])
