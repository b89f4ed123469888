"""``Recorder`` into a Rerun ``.rrd`` file, and the recording's default layout.

The only module that imports Rerun (≈ 0.3 s and 90 MB): import it only when a recording
is asked for. Columns go out with ``send_columns`` on the ``sim_time`` timeline (a
duration since the scenario's start); a static component logged once beside them (colour,
radius, label of a profile strip) applies at every time.
"""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import NDArray

from netsim.service.line_map import (
    LINE_UI,
    PROFILE_COLORS,
    TRAIN_UI,
    Layer,
    LineMap,
)

if TYPE_CHECKING:
    from netsim.engine.model import RunModel

__all__ = ["TIMELINE", "RerunRecorder", "default_blueprint", "series_window_s"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
TIMELINE = "sim_time"
APPLICATION_ID = "netsim"
#: the recording's property with the run's window (``netsim view --at`` reads it)
PROPERTY = "netsim"

#: the time-series views: (title, entity filter, legend shown)
_TRAIN_VIEWS = (
    ("speed, km/h", "trains/speed_kmh/**"),
    ("pantograph power, MW (> 0 drawn)", "trains/power_mw/**"),
    ("pantograph voltage, V", "trains/voltage_v/**"),
    ("train current, A", "trains/current_a/**"),
    ("traction effort, kN", "trains/traction_kn/**"),
    ("electric brake, kN", "trains/electric_brake_kn/**"),
    ("pneumatic brake, kN", "trains/pneumatic_brake_kn/**"),
    ("curtailed regeneration, MW", "trains/curtailed_power_mw/**"),
)
_SOURCE_VIEWS = (
    ("substation current, A", "substations/current_a/**"),
    ("substation power, MW (> 0 delivered)", "substations/power_mw/**"),
    ("substation voltage, V", "substations/voltage_v/**"),
)
_STORAGE_VIEWS = (
    ("storage power, MW (> 0 discharging)", "storage/power_mw/**"),
    ("storage state of charge", "storage/soc/**"),
)


def _series(title: str, contents: str, window_s: float, *, legend: bool = False) -> Any:
    """A time-series view of ``contents``, its x axis from ``window_s`` before the time
    cursor to a quarter of that after it (it follows the cursor)."""
    span = rrb.TimeRange(
        start=rrb.TimeRangeBoundary.cursor_relative(seconds=-window_s),
        end=rrb.TimeRangeBoundary.cursor_relative(seconds=window_s / 4),
    )
    return rrb.TimeSeriesView(
        name=title,
        origin="/",
        contents=contents,
        plot_legend=rrb.PlotLegend(visible=legend),
        axis_x=rrb.TimeAxis(view_range=span),
    )


def series_window_s(run: RunModel) -> float:
    """How much time before the cursor a time-series view shows: a sixth of the run,
    at least 2 minutes, at most half an hour."""
    return min(max((run.end_s - run.start_s) / 6.0, 120.0), 1800.0)


def _bounds(b: tuple[float, float, float, float]) -> rrb.VisualBounds2D:
    return rrb.VisualBounds2D(x_range=(b[0], b[1]), y_range=(b[2], b[3]))


def default_blueprint(run: RunModel, line_map: LineMap) -> rrb.Blueprint:
    """Map on top; the voltage profile beside the trains' main quantities; efforts,
    substations, storage and the energy ledger below; one view per quantity."""
    name = run.scenario.name
    top = rrb.Spatial2DView(
        name=f"{name}: line map (chainage, km)",
        origin="map",
        visual_bounds=_bounds(line_map.map_bounds()),
    )
    w = series_window_s(run)
    trains = rrb.Grid(*(_series(t, c, w) for t, c in _TRAIN_VIEWS[:4]), grid_columns=2)
    lower: list[Any] = [_series(t, c, w) for t, c in _TRAIN_VIEWS[4:]]
    if run.power is not None:
        profile = rrb.Spatial2DView(
            name="line voltage along each track (Umin1, Umax2: EN 50163)",
            origin="profile",
            visual_bounds=_bounds(line_map.profile_bounds()),
        )
        middle: rrb.Container = rrb.Horizontal(profile, trains, column_shares=[1.2, 1.0])
        lower += [_series(t, c, w) for t, c in _SOURCE_VIEWS]
        if run.power.storage_ids:
            lower += [_series(t, c, w) for t, c in _STORAGE_VIEWS]
        energy = "energy ledger, kWh (running totals)"
        lower.append(_series(energy, "energy/**", w, legend=True))
    else:
        middle = rrb.Horizontal(trains)
    cols = (len(lower) + 1) // 2
    return rrb.Blueprint(
        rrb.Vertical(top, middle, rrb.Grid(*lower, grid_columns=cols), row_shares=[1.3, 2.2, 2]),
        rrb.TimePanel(timeline=TIMELINE, state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        auto_views=False,
        auto_layout=False,
    )


class RerunRecorder:
    """Writes a ``Recorder``'s columns into ``path`` (an OSError at once when it cannot be
    written); the layout is written when the run starts (``begin``)."""

    def __init__(self, path: str | Path, *, recording_id: str | None = None) -> None:
        self.path = Path(path)
        with self.path.open("wb"):
            pass  # fails here, before the run, if the file cannot be written
        self.recording_id = recording_id or str(uuid.uuid4())
        self.stream: Any = None
        self._styled: set[str] = set()
        self._n_strips = 0

    def begin(self, run: RunModel, line_map: LineMap) -> None:
        rec = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id)
        rec.save(self.path, default_blueprint=default_blueprint(run, line_map))
        rec.send_recording_name(f"{run.scenario.name} (netsim)")
        rec.send_property(
            PROPERTY,
            rr.AnyValues(
                scenario=run.scenario.name,
                scenario_start_s=float(run.scenario.simulation.start),  # one type per field:
                start_s=float(run.start_s),  # rerun warns when a later recording of the
                end_s=float(run.end_s),  # process logs an int where a float was
                step_s=float(run.step_s),
            ),
        )
        self.stream = rec

    def _time(self, times_s: FloatArray) -> rr.TimeColumn:
        return rr.TimeColumn(TIMELINE, duration=np.asarray(times_s, dtype=np.float64))

    def static(self, path: str, layer: Layer) -> None:
        colors = np.array(layer.colors, dtype=np.uint8).reshape(-1, 4)
        if layer.strips is not None:
            arch: Any = rr.LineStrips2D(
                list(layer.strips), labels=list(layer.labels), colors=colors,
                radii=-layer.radius_ui, show_labels=True,
            )  # fmt: skip
        else:
            arch = rr.Points2D(
                layer.positions, labels=list(layer.labels), colors=colors,
                radii=-layer.radius_ui, show_labels=True,
            )  # fmt: skip
        self.stream.log(path, arch, static=True)

    def scalars(self, paths: Sequence[str], times_s: FloatArray, values: FloatArray) -> None:
        index = [self._time(times_s)]
        for k, path in enumerate(paths):
            self.stream.send_columns(
                path, indexes=index, columns=rr.Scalars.columns(scalars=values[k])
            )

    def points(
        self,
        path: str,
        times_s: FloatArray,
        *,
        lengths: IntArray,
        positions: FloatArray,
        colors: NDArray[np.uint8],
        labels: Sequence[str],
    ) -> None:
        if path not in self._styled:
            style = rr.Points2D.from_fields(radii=[-TRAIN_UI], show_labels=True)
            self.stream.log(path, style, static=True)
            self._styled.add(path)
        columns = rr.Points2D.columns(positions=positions, colors=colors, labels=labels)
        self.stream.send_columns(
            path, indexes=[self._time(times_s)], columns=columns.partition(lengths)
        )

    def strips(self, path: str, times_s: FloatArray, strips: FloatArray) -> None:
        if path not in self._styled:
            color = PROFILE_COLORS[self._n_strips % len(PROFILE_COLORS)]
            self._n_strips += 1
            label = "track " + path.rsplit("/", 1)[-1].replace("\\", "")
            style = rr.LineStrips2D.from_fields(
                colors=[color], radii=[-LINE_UI], labels=[label], show_labels=True
            )
            self.stream.log(path, style, static=True)
            self._styled.add(path)
        columns = rr.LineStrips2D.columns(strips=list(strips))
        self.stream.send_columns(path, indexes=[self._time(times_s)], columns=columns)

    def close(self) -> None:
        if self.stream is None:
            return
        self.stream.flush()
        self.stream.disconnect()
        self.stream = None
