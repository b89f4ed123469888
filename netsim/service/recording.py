"""The recording sink: every step of a run into a ``Recorder`` (a Rerun ``.rrd`` file).

``RecordingSink(recorder)`` is an engine sink (``netsim.engine.sinks.Sink``). It draws the
static line map once at ``start``, keeps copies of ``batch_steps`` steps, then hands them
over in columns: one call per quantity group and entity for the whole batch, never one
per value. ``finish`` (a normal end, Ctrl-C, a deadlock, a solver failure) hands over what
is left and closes the file. Entity paths put the quantity first (``trains/speed_kmh/<id>``)
so that one view selects a quantity of every train; docs/recording.md lists them all.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from netsim.engine.record import StepRecord
from netsim.scenario import format_time
from netsim.service.line_map import STATE_COLORS, LineMap
from netsim.service.recorder import Recorder

if TYPE_CHECKING:
    from netsim.engine.model import RunModel
    from netsim.engine.sinks import RunOutcome
    from netsim.power.ledger import EnergyLedger

__all__ = [
    "STORAGE_SERIES",
    "SUBSTATION_SERIES",
    "TRAIN_SERIES",
    "RecordingSink",
    "entity_part",
    "train_state",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: (quantity in the entity path, StepRecord field, factor from SI to the path's unit)
TRAIN_SERIES: tuple[tuple[str, str, float], ...] = (
    ("speed_kmh", "speed_m_per_s", 3.6),
    ("power_mw", "pantograph_power_w", 1e-6),
    ("voltage_v", "pantograph_voltage_v", 1.0),
    ("current_a", "current_a", 1.0),
    ("traction_kn", "traction_n", 1e-3),
    ("electric_brake_kn", "electric_brake_n", 1e-3),
    ("pneumatic_brake_kn", "pneumatic_brake_n", 1e-3),
    ("curtailed_power_mw", "curtailed_power_w", 1e-6),
)
SUBSTATION_SERIES: tuple[tuple[str, str, float], ...] = (
    ("current_a", "substation_current_a", 1.0),
    ("power_mw", "substation_power_w", 1e-6),
    ("voltage_v", "substation_voltage_v", 1.0),
)
STORAGE_SERIES: tuple[tuple[str, str, float], ...] = (
    ("power_mw", "storage_power_w", 1e-6),
    ("soc", "storage_soc", 1.0),
)
#: the train-side record fields a batch keeps (the series and what the map needs)
_ROW_FIELDS = tuple(
    dict.fromkeys(["slot", "track", "chainage_m", *(f for _, f, _ in TRAIN_SERIES)])
)
_SOURCE_FIELDS = tuple(f for _, f, _ in SUBSTATION_SERIES + STORAGE_SERIES)
#: below these a force or a power counts as none (state colours)
_EFFORT_N = 1.0
_POWER_W = 1.0
_STANDING_M_PER_S = 0.1
STANDING, COASTING, TRACTION, ELECTRIC, CURTAILED, PNEUMATIC = range(6)
_COLORS = np.array(STATE_COLORS, dtype=np.uint8)


def entity_part(name: str) -> str:
    """``name`` as one part of an entity path (Rerun's escaping: a backslash before any
    character other than letters, digits, ``-``, ``_`` and ``.``)."""
    return "".join(c if c.isalnum() or c in "-_." else "\\" + c for c in name)


def train_state(
    speed_m_per_s: FloatArray,
    traction_n: FloatArray,
    electric_brake_n: FloatArray,
    pneumatic_brake_n: FloatArray,
    curtailed_power_w: FloatArray,
) -> IntArray:
    """Each train's state (``STANDING`` … ``PNEUMATIC``, names in
    ``line_map.STATE_NAMES``) from its efforts as applied and its curtailed power: braking
    whose regeneration the line refused in part is curtailed regeneration; otherwise the
    larger of the electric and the pneumatic brake names it; a train that neither moves
    nor pulls stands (held by its brakes at a stop)."""
    state = np.full(speed_m_per_s.size, COASTING, dtype=np.intp)
    state[traction_n > _EFFORT_N] = TRACTION
    braking = (electric_brake_n > _EFFORT_N) | (pneumatic_brake_n > _EFFORT_N)
    state[braking & (electric_brake_n >= pneumatic_brake_n)] = ELECTRIC
    state[braking & (pneumatic_brake_n > electric_brake_n)] = PNEUMATIC
    state[braking & (curtailed_power_w > _POWER_W)] = CURTAILED
    state[(speed_m_per_s < _STANDING_M_PER_S) & (traction_n <= _EFFORT_N)] = STANDING
    return state


class RecordingSink:
    """An engine sink that records the run into ``recorder`` in batches of
    ``batch_steps`` steps, or of what came in ``batch_wall_s`` seconds of wall time
    (what a crash can lose). A call into Rerun costs ≈ 1–2 ms plus ≈ 0.5 µs per value,
    so batches are long: an hour of a 1 s run by default. The energy ledger's running
    totals are sampled every ``energy_every_s`` of simulated time and at the end (reading
    all its accounts costs ≈ 0.5 ms, more than the rest of a step's recording)."""

    def __init__(
        self,
        recorder: Recorder,
        *,
        batch_steps: int = 3600,
        batch_wall_s: float = 30.0,
        energy_every_s: float = 60.0,
    ) -> None:
        if batch_steps < 1:
            raise ValueError(f"batch_steps must be at least 1, not {batch_steps}")
        self.recorder = recorder
        self.batch_steps = batch_steps
        self.batch_wall_s = batch_wall_s
        self.energy_every_s = energy_every_s
        self.batches = 0
        self._closed = False

    # ---- start: the static map and the paths -----------------------------------------
    def start(self, run: RunModel) -> None:
        self.run = run
        self.map = LineMap(run)
        self.t0_s = run.scenario.simulation.start
        ids = [entity_part(i) for i in run.vehicle_ids]
        self.labels = np.array(run.vehicle_ids, dtype=object)
        self.train_paths = [[f"trains/{q}/{i}" for q, _, _ in TRAIN_SERIES] for i in ids]
        power = run.power
        subs = [entity_part(s) for s in (power.substation_ids if power else ())]
        sto = [entity_part(s) for s in (power.storage_ids if power else ())]
        self.source_paths = [f"substations/{q}/{s}" for q, _, _ in SUBSTATION_SERIES for s in subs]
        self.source_paths += [f"storage/{q}/{s}" for q, _, _ in STORAGE_SERIES for s in sto]
        self.n_sub, self.n_sto = len(subs), len(sto)
        self.profile_paths = [f"profile/voltage_v/{entity_part(t)}" for t in run.track_ids]
        self.recorder.begin(run, self.map)
        for name, layer in self.map.layers().items():
            self.recorder.static(f"map/{name}", layer)
        if power is not None:
            for name, layer in self.map.profile_frame().items():
                self.recorder.static(f"profile/{name}", layer)
        self.energy_paths: list[str] | None = None
        self._ledger: tuple[float, EnergyLedger] | None = None
        self._next_energy_s = -np.inf
        self._last_energy_s = -np.inf
        # the batch: preallocated columns (a train row per running train and step)
        self._times = np.zeros(self.batch_steps)
        self._counts = np.zeros(self.batch_steps, dtype=np.intp)
        self._train = np.zeros((len(_ROW_FIELDS), 16 * self.batch_steps))
        widths = [self.n_sub] * len(SUBSTATION_SERIES) + [self.n_sto] * len(STORAGE_SERIES)
        edges = np.cumsum([0, *widths])
        self._src_cols = [
            (f, slice(int(a), int(b)))
            for f, a, b in zip(_SOURCE_FIELDS, edges[:-1], edges[1:], strict=True)
            if b > a
        ]
        scales = [k for _, _, k in SUBSTATION_SERIES + STORAGE_SERIES]
        self._src_scale = np.repeat(scales, widths)
        self._src = np.zeros((self.batch_steps, int(edges[-1])))
        self._reset()

    def _reset(self) -> None:
        self._n = 0  # steps in the batch
        self._rows = 0  # train rows in the batch
        self.energy: list[FloatArray] = []
        self.energy_times: list[float] = []
        self.profile_times: list[float] = []
        self.profiles: list[FloatArray] = []
        self.profile_trains: list[tuple[FloatArray, FloatArray, IntArray, IntArray]] = []
        self._flushed_at = time.monotonic()

    # ---- step: copies into the batch -------------------------------------------------
    def step(self, record: StepRecord) -> None:
        t = record.time_s - self.t0_s
        i, n = self._n, record.slot.size
        self._times[i] = t
        self._counts[i] = n
        a, b = self._rows, self._rows + n
        if b > self._train.shape[1]:
            grown = np.zeros((self._train.shape[0], 2 * b))
            grown[:, :a] = self._train[:, :a]
            self._train = grown
        buf = self._train
        for k, name in enumerate(_ROW_FIELDS):
            buf[k, a:b] = getattr(record, name)
        self._rows = b
        for name, cols in self._src_cols:
            self._src[i, cols] = getattr(record, name)
        self._n = i + 1
        if record.ledger is not None:
            self._ledger = (t, record.ledger)
            if t >= self._next_energy_s:
                self._snapshot_energy()
        if record.profile_voltage_v is not None and record.profile_chainage_m is not None:
            self._keep_profile(t, record)
        if self._n >= self.batch_steps or (time.monotonic() - self._flushed_at > self.batch_wall_s):
            self.flush()

    def _keep_profile(self, t: float, record: StepRecord) -> None:
        assert record.profile_voltage_v is not None and record.profile_chainage_m is not None
        self.profile_times.append(t)
        self.profiles.append(record.profile_voltage_v.copy())
        if not hasattr(self, "profile_chainage_m"):
            self.profile_chainage_m = record.profile_chainage_m.copy()
        state = train_state(
            record.speed_m_per_s,
            record.traction_n,
            record.electric_brake_n,
            record.pneumatic_brake_n,
            record.curtailed_power_w,
        )
        chain, volt = record.chainage_m.copy(), record.pantograph_voltage_v.copy()
        self.profile_trains.append((chain, volt, state, record.slot.copy()))

    def _snapshot_energy(self) -> None:
        """The ledger's running totals (kWh, ``EnergyLedger.summary_kwh``) now."""
        if self._ledger is None:
            return
        t, ledger = self._ledger
        kwh = ledger.summary_kwh()
        if self.energy_paths is None:
            self.energy_paths = [f"energy/{entity_part(k)}" for k in kwh]
        self.energy.append(np.fromiter(kwh.values(), float, len(kwh)))
        self.energy_times.append(t)
        self._last_energy_s = t
        self._next_energy_s = t + self.energy_every_s

    # ---- flush: columns to the recorder ----------------------------------------------
    def flush(self) -> None:
        """Hand the batch to the recorder (a no-op when it is empty)."""
        if not self._n:
            return
        times = self._times[: self._n].copy()
        self._flush_trains(times)
        if self._src_cols:
            values = self._src[: self._n].T * self._src_scale[:, None]
            self.recorder.scalars(self.source_paths, times, values)
        if self.energy and self.energy_paths is not None:
            at = np.array(self.energy_times)
            self.recorder.scalars(self.energy_paths, at, np.array(self.energy).T)
        self._flush_profiles()
        self.batches += 1
        self._reset()

    def _flush_trains(self, times: FloatArray) -> None:
        counts = self._counts[: self._n]
        cols = dict(zip(_ROW_FIELDS, self._train[:, : self._rows], strict=True))
        slot = cols["slot"].astype(np.intp)
        state = train_state(
            cols["speed_m_per_s"],
            cols["traction_n"],
            cols["electric_brake_n"],
            cols["pneumatic_brake_n"],
            cols["curtailed_power_w"],
        )
        xy = self.map.train_xy(cols["track"].astype(np.intp), cols["chainage_m"])
        rec = self.recorder
        rec.points(
            "map/trains", times, lengths=counts, positions=xy, colors=_COLORS[state],
            labels=list(self.labels[slot]),
        )  # fmt: skip
        clock = [format_time(t + self.t0_s) for t in times]
        ones = np.ones(times.size, dtype=np.intp)
        at = np.repeat(self.map.clock_xy(), times.size, axis=0)
        white = np.full((times.size, 4), 255, np.uint8)
        rec.points("map/clock", times, lengths=ones, positions=at, colors=white, labels=clock)
        # every train's rows, in time order within the train
        t_rows = np.repeat(times, counts)
        order = np.argsort(slot, kind="stable")
        slot_sorted = slot[order]
        values = np.stack([cols[f][order] * k for _, f, k in TRAIN_SERIES])
        t_sorted = t_rows[order]
        starts = np.flatnonzero(np.r_[True, slot_sorted[1:] != slot_sorted[:-1]])
        ends = np.r_[starts[1:], slot_sorted.size]
        for a, b in zip(starts, ends, strict=True):
            rec.scalars(self.train_paths[slot_sorted[a]], t_sorted[a:b], values[:, a:b])

    def _flush_profiles(self) -> None:
        if not self.profiles:
            return
        times = np.array(self.profile_times)
        x = self.profile_chainage_m
        volts = np.stack(self.profiles)  # (n_times, n_tracks, n_points)
        for k, path in enumerate(self.profile_paths):
            strips = np.stack([self.map.profile_xy(x, v) for v in volts[:, k]])
            self.recorder.strips(path, times, strips)
        counts = np.array([p[0].size for p in self.profile_trains], dtype=np.intp)
        chain = np.concatenate([p[0] for p in self.profile_trains])
        volt = np.concatenate([p[1] for p in self.profile_trains])
        state = np.concatenate([p[2] for p in self.profile_trains])
        slot = np.concatenate([p[3] for p in self.profile_trains]).astype(np.intp)
        xy = self.map.profile_xy(chain, volt)
        labels: Sequence[str] = list(self.labels[slot])
        self.recorder.points(
            "profile/trains", times, lengths=counts, positions=xy, colors=_COLORS[state],
            labels=labels,
        )  # fmt: skip

    def finish(self, outcome: RunOutcome) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self._ledger is not None and self._ledger[0] > self._last_energy_s:
                self._snapshot_energy()  # the totals at the end of the run
            self.flush()
        finally:
            self.recorder.close()
