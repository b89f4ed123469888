"""Line geometry as data: gradients, curves and speed limits by chainage range.

Chainage increases in the "up" direction. The profile stores the cumulative
elevation h(x) (piecewise linear: gradients are constant per range) and the
cumulative equivalent curve gradient K(x) = ∫ 0.8/R dx (OSRD's 800/R ‰), so that
the gradient averaged over a train of length L with its head at x running in
direction d (+1 up, −1 down) is exact from two interpolations:

    i_mean = (h(x) − h(x − d·L)) / L        (rise per metre travelled)
    c_mean = |K(x) − K(x − d·L)| / L        (curve resistance per unit weight)

Trains running down therefore see every gradient with the opposite sign.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel
from netsim.traffic.forces import CURVE_PERMILLE_METRES

if TYPE_CHECKING:
    from netsim.scenario.line import Line

__all__ = ["LineProfile", "SpeedLimit", "profile_from_line"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class SpeedLimit:
    from_m: float
    to_m: float
    speed_kmh: float


def _cumulative(
    start_m: float, end_m: float, ranges: Sequence[tuple[float, float, float]]
) -> tuple[FloatArray, FloatArray]:
    """Knots and cumulative integral of a piecewise-constant density given by ranges."""
    edges = {start_m, end_m}
    for lo, hi, _ in ranges:
        if not hi > lo:
            raise ValueError(f"range must have to_m > from_m ({lo:g}..{hi:g} m)")
        edges.update((lo, hi))
    knots = np.array(sorted(edges), dtype=np.float64)
    mids = 0.5 * (knots[:-1] + knots[1:])
    density = np.zeros_like(mids)
    for lo, hi, value in ranges:
        density[(mids > lo) & (mids < hi)] = value
    cumulative = np.concatenate([[0.0], np.cumsum(density * np.diff(knots))])
    return knots, cumulative


@dataclass(frozen=True, slots=True)
class LineProfile:
    """One track's geometry; build it with :meth:`from_ranges`."""

    start_m: float
    end_m: float
    elevation_knots_m: FloatArray
    elevation_m: FloatArray
    curve_knots_m: FloatArray
    curve_integral_m: FloatArray  # ∫ 0.8/R dx, metres of equivalent rise
    speed_limits: tuple[SpeedLimit, ...]
    #: (knots, values, slopes) of h(x) and K(x) for the compiled step; slopes as np.interp's
    elevation_table: FloatArray = field(init=False, repr=False, compare=False)
    curve_table: FloatArray = field(init=False, repr=False, compare=False)
    has_curves: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name, knots, values in (
            ("elevation_table", self.elevation_knots_m, self.elevation_m),
            ("curve_table", self.curve_knots_m, self.curve_integral_m),
        ):
            slopes = np.append(np.diff(values) / np.diff(knots), 0.0)
            object.__setattr__(self, name, np.vstack([knots, values, slopes]))
        object.__setattr__(self, "has_curves", bool(self.curve_integral_m[-1] > 0))

    @classmethod
    def from_ranges(
        cls,
        *,
        start_m: float,
        end_m: float,
        gradients: Sequence[tuple[float, float, float]] = (),
        curves: Sequence[tuple[float, float, float]] = (),
        speed_limits: Sequence[tuple[float, float, float]] = (),
    ) -> LineProfile:
        """Ranges as ``(from_m, to_m, value)``: gradient in ‰ (positive = rising in the up
        direction), curve radius in m, speed limit in km/h. Gaps are level, straight and
        unrestricted (the train's own maximum speed still applies)."""
        if not end_m > start_m:
            raise ValueError("end_m must be > start_m")
        ek, ev = _cumulative(start_m, end_m, [(a, b, g / 1000.0) for a, b, g in gradients])
        for _, _, radius in curves:
            if radius <= 0:
                raise ValueError(f"curve radius must be > 0 m ({radius:g} given)")
        ck, cv = _cumulative(
            start_m, end_m, [(a, b, CURVE_PERMILLE_METRES / r / 1000.0) for a, b, r in curves]
        )
        limits = tuple(SpeedLimit(a, b, v) for a, b, v in speed_limits)
        for lim in limits:
            if not lim.to_m > lim.from_m or lim.speed_kmh <= 0:
                raise ValueError(f"bad speed limit {lim}")
        return cls(start_m, end_m, ek, ev, ck, cv, limits)

    @classmethod
    def flat(cls, *, length_m: float, speed_kmh: float | None = None) -> LineProfile:
        limits = [] if speed_kmh is None else [(0.0, length_m, speed_kmh)]
        return cls.from_ranges(start_m=0.0, end_m=length_m, speed_limits=limits)

    def elevation_at(self, x_m: FloatArray) -> FloatArray:
        out: FloatArray = np.interp(x_m, self.elevation_knots_m, self.elevation_m)
        return out

    def curve_integral_at(self, x_m: FloatArray) -> FloatArray:
        out: FloatArray = np.interp(x_m, self.curve_knots_m, self.curve_integral_m)
        return out

    def train_slopes(
        self, head_m: FloatArray, tail_m: FloatArray, length_m: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(mean gradient along travel, mean curve gradient, mean elevation) of each train.

        ``tail_m = head_m − direction·length_m``. The mean elevation is the trapezoid
        (h_head + h_tail)/2, exact where the gradient is constant under the train.
        """
        return self.train_forces(head_m, tail_m, 1.0 / length_m)

    def train_forces(
        self, head_m: FloatArray, tail_m: FloatArray, weight_per_length: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``train_slopes`` with the gradients multiplied by ``weight_per_length · L``:
        given m·g/L it returns the forces m·g·i_mean and m·g·c_mean (N) directly."""
        head = np.asarray(head_m, dtype=np.float64)
        out = np.empty((3, head.shape[0]))
        kernel.train_forces_all(
            out, head, np.asarray(tail_m, dtype=np.float64),
            np.full(head.shape, weight_per_length, dtype=np.float64), self.elevation_table,
            self.curve_table,
        )  # fmt: skip
        return out[0], out[1], out[2]


def profile_from_line(line: Line, *, track: str) -> LineProfile:
    """The geometry one track of a scenario ``Line`` shows a train: the line's gradients
    and curves, and the speed limits that apply to ``track`` (``tracks: None`` = all).
    Crossover speeds are not included (they belong to the route through the crossover)."""
    if track not in line.track_ids():
        raise ValueError(f"unknown track {track!r} (tracks: {', '.join(line.track_ids())})")
    return LineProfile.from_ranges(
        start_m=0.0,
        end_m=line.length_m,
        gradients=[(g.from_m, g.to_m, g.gradient_permille) for g in line.gradients],
        curves=[(c.from_m, c.to_m, c.radius_m) for c in line.curves],
        speed_limits=[
            (s.from_m, s.to_m, s.speed_kmh)
            for s in line.speed_limits
            if s.tracks is None or track in s.tracks
        ],
    )
