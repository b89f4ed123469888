"""What a recording draws, as plain arrays: the line map and the voltage-profile plot.

No Rerun here (the recorder turns these into archetypes), so the geometry is tested alone.

The map: chainage along x in km, each track a horizontal strip ``track_gap`` below the
previous one (the scenarios have no coordinates: the schema holds chainages only), the
substations, paralleling posts and storage above the tracks, the stations below; an
element out of service is drawn grey and says so in its label. The 2D views have y
pointing down, so "above" is a negative y.

The profile plot: chainage in km along x again, the line voltage upwards (``profile_y``
scales volts to plot units so that the plot is about a third as high as it is long), with
the EN 50163 limits (Umin1, Umax2) and the nominal voltage as labelled horizontal lines and
a labelled voltage grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel

__all__ = ["STATE_COLORS", "STATE_NAMES", "Layer", "LineMap", "nice_step"]

FloatArray = NDArray[np.float64]
Rgba = tuple[int, int, int, int]

#: the states a train's colour shows (netsim.service.recording.train_state), in code order
STATE_NAMES = (
    "standing",
    "coasting",
    "traction",
    "electric braking",
    "curtailed regeneration",
    "pneumatic braking",
)
STATE_COLORS: tuple[Rgba, ...] = (
    (150, 150, 150, 255),
    (120, 170, 220, 255),
    (40, 170, 70, 255),
    (30, 100, 220, 255),
    (250, 140, 20, 255),
    (220, 40, 40, 255),
)
TRACK_COLOR: Rgba = (110, 110, 110, 255)
STATION_COLOR: Rgba = (235, 235, 235, 255)
SUBSTATION_COLOR: Rgba = (240, 200, 40, 255)
POST_COLOR: Rgba = (170, 120, 230, 255)
STORAGE_COLOR: Rgba = (40, 200, 200, 255)
OUT_OF_SERVICE_COLOR: Rgba = (90, 90, 90, 255)
LIMIT_COLOR: Rgba = (220, 60, 60, 255)
NOMINAL_COLOR: Rgba = (140, 140, 140, 255)
GRID_COLOR: Rgba = (70, 70, 70, 255)
PROFILE_COLORS: tuple[Rgba, ...] = (
    (80, 160, 255, 255),
    (255, 170, 60, 255),
    (120, 220, 120, 255),
    (230, 100, 200, 255),
)
#: point and line sizes in UI points (negative radii in Rerun: independent of zoom)
POINT_UI = 5.0
TRAIN_UI = 7.0
LINE_UI = 1.5


@dataclass(frozen=True)
class Layer:
    """Labelled points (``strips`` None) or labelled line strips of one map entity."""

    positions: FloatArray  # (n, 2) for points; unused (0, 2) for strips
    labels: tuple[str, ...]
    colors: tuple[Rgba, ...]
    strips: tuple[FloatArray, ...] | None = None
    radius_ui: float = POINT_UI


def nice_step(span: float, parts: int) -> float:
    """A 1-2-5 step that cuts ``span`` into about ``parts`` pieces."""
    raw = span / max(parts, 1)
    base = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * base >= raw:
            return m * base
    return 10.0 * base


def _points(xy: list[tuple[float, float]], labels: list[str], colors: list[Rgba]) -> Layer:
    pos = np.array(xy, dtype=np.float64).reshape(-1, 2)
    return Layer(pos, tuple(labels), tuple(colors))


def _strips(strips: list[FloatArray], labels: list[str], colors: list[Rgba], ui: float) -> Layer:
    return Layer(np.zeros((0, 2)), tuple(labels), tuple(colors), tuple(strips), ui)


class LineMap:
    """The map and the profile plot of one run's line (``LineMap(run_model)``)."""

    def __init__(self, run: RunModel) -> None:
        sc = run.scenario
        line = sc.line
        self.length_km = line.length_m / 1000.0
        self.track_ids = run.track_ids
        #: y of each track on the map, plot units (km)
        self.track_gap = max(self.length_km * 0.02, 0.02)
        self.track_y = np.arange(len(self.track_ids)) * self.track_gap
        self.nominal_v = run.nominal_voltage_v
        self.umin1_v = run.umin1_v
        self.umax2_v = run.umax2_v
        self.top_v = 1.1 * self.umax2_v
        #: plot units per volt: the profile plot is ~0.3 × the line's length high
        self.volt_scale = 0.3 * self.length_km / self.top_v
        self._sc = sc

    # ---- the map -------------------------------------------------------------------
    def train_xy(self, track: NDArray[np.intp], chainage_m: FloatArray) -> FloatArray:
        """Map positions (n, 2) of trains on ``track`` (indices) at ``chainage_m``."""
        out = np.empty((chainage_m.size, 2))
        out[:, 0] = chainage_m / 1000.0
        out[:, 1] = self.track_y[track]
        return out

    def clock_xy(self) -> FloatArray:
        """Where the clock label sits: above the line's origin, clear of the elements."""
        return np.array([[0.0, -3.5 * self.track_gap]])

    def layers(self) -> dict[str, Layer]:
        """The static map, by entity name under ``map/``."""
        line, ps = self._sc.line, self._sc.power_supply
        x0, x1 = 0.0, self.length_km
        out: dict[str, Layer] = {}
        strips = [np.array([[x0, y], [x1, y]]) for y in self.track_y]
        names = [f"track {t.id}" + (f" ({t.name})" if t.name else "") for t in line.tracks]
        out["tracks"] = _strips(strips, names, [TRACK_COLOR] * len(strips), LINE_UI)
        below = float(self.track_y[-1])
        xy, labels = [], []
        for k, st in enumerate(line.stations):
            xy.append((st.chainage_m / 1000.0, below + (1.0 + k % 2) * self.track_gap))
            labels.append(st.name)
        out["stations"] = _points(xy, labels, [STATION_COLOR] * len(xy))
        kinds = (
            ("substations", ps.substations, SUBSTATION_COLOR, 1.0),
            ("paralleling_posts", ps.paralleling_posts, POST_COLOR, 2.0),
            ("storage", ps.storage, STORAGE_COLOR, 2.0),
        )
        for name, elements, color, row in kinds:
            if not elements:
                continue
            xy, labels, colors = [], [], []
            for e in elements:
                xy.append((e.chainage_m / 1000.0, -row * self.track_gap))
                labels.append(e.id if e.in_service else f"{e.id} (out of service)")
                colors.append(color if e.in_service else OUT_OF_SERVICE_COLOR)
            out[name] = _points(xy, labels, colors)
        out["legend"] = self._legend()
        return out

    def _legend(self) -> Layer:
        """The train states' colours, in a row under the stations."""
        y = float(self.track_y[-1]) + 4.0 * self.track_gap
        n = len(STATE_NAMES)
        cols = (n + 1) // 2
        xy = [
            (self.length_km * (k % cols) / cols, y + (k // cols) * self.track_gap) for k in range(n)
        ]
        return _points(xy, list(STATE_NAMES), list(STATE_COLORS))

    def map_bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) that frame the map."""
        pad = 0.03 * self.length_km
        y1 = float(self.track_y[-1]) + 6.0 * self.track_gap
        return (-pad, self.length_km + pad, -4.5 * self.track_gap, y1)

    # ---- the profile plot ----------------------------------------------------------
    def profile_y(self, voltage_v: FloatArray) -> FloatArray:
        """Plot y of line voltages (volts up, so negative: the 2D view's y points down)."""
        out: FloatArray = -np.asarray(voltage_v, dtype=np.float64) * self.volt_scale
        return out

    def profile_xy(self, chainage_m: FloatArray, voltage_v: FloatArray) -> FloatArray:
        out = np.empty((np.size(chainage_m), 2))
        out[:, 0] = np.asarray(chainage_m) / 1000.0
        out[:, 1] = self.profile_y(voltage_v)
        return out

    def profile_frame(self) -> dict[str, Layer]:
        """Static parts of the profile plot: limits, nominal, voltage grid, km ticks."""
        x1 = self.length_km
        lines = [
            (self.umax2_v, f"Umax2 {self.umax2_v:.0f} V", LIMIT_COLOR),
            (self.nominal_v, f"nominal {self.nominal_v:.0f} V", NOMINAL_COLOR),
            (self.umin1_v, f"Umin1 {self.umin1_v:.0f} V", LIMIT_COLOR),
        ]
        strips = [self.profile_xy(np.array([0.0, x1 * 1000.0]), np.full(2, v)) for v, _, _ in lines]
        out = {
            "limits": _strips(strips, [s for _, s, _ in lines], [c for _, _, c in lines], LINE_UI)
        }
        dv = nice_step(self.top_v, 8)
        volts = np.arange(0.0, self.top_v + 0.5 * dv, dv)
        grid = [self.profile_xy(np.array([0.0, x1 * 1000.0]), np.full(2, v)) for v in volts]
        out["grid"] = _strips(grid, [f"{v:.0f} V" for v in volts], [GRID_COLOR] * len(grid), 0.5)
        dx = nice_step(x1, 10)
        kms = np.arange(0.0, x1 + 1e-9, dx)
        y = float(self.profile_y(np.array([0.0]))[0]) + 0.04 * x1
        out["km"] = _points(
            [(k, y) for k in kms], [f"{k:g} km" for k in kms], [GRID_COLOR] * kms.size
        )
        return out

    def profile_bounds(self) -> tuple[float, float, float, float]:
        pad = 0.03 * self.length_km
        top = float(self.profile_y(np.array([self.top_v]))[0])
        return (-pad, self.length_km + pad, top - pad, 0.08 * self.length_km)
