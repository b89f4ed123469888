"""Sinks: where each step's results go. The loop knows only this interface.

``Sink.start(run)`` once, ``Sink.step(record)`` every step, ``Sink.finish(outcome)``
once at the end (also after Ctrl-C or a deadlock: what was recorded is kept). The
Parquet writer is here; the Zenoh publisher and the Rerun recorder plug in the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from netsim.engine.record import TRAIN_COLUMNS, StepRecord, train_block

if TYPE_CHECKING:
    from netsim.engine.model import RunModel

__all__ = ["TRAIN_COLUMNS", "ListSink", "ParquetSink", "RunOutcome", "Sink"]


@dataclass(frozen=True)
class RunOutcome:
    status: str  # "finished", "interrupted", "stopped" (control), "deadlock", "failed"
    message: str
    end_time_s: float


class Sink(Protocol):
    def start(self, run: RunModel) -> None: ...
    def step(self, record: StepRecord) -> None: ...
    def finish(self, outcome: RunOutcome) -> None: ...


class ListSink:
    """Keeps copies of every record in memory (tests, small runs)."""

    def __init__(self) -> None:
        self.records: list[StepRecord] = []
        self.outcome: RunOutcome | None = None

    def start(self, run: RunModel) -> None:
        self.run = run

    def step(self, record: StepRecord) -> None:
        copied: dict[str, Any] = {}
        for name in record.__slots__:
            value = getattr(record, name)
            copied[name] = value.copy() if isinstance(value, np.ndarray) else value
        self.records.append(StepRecord(**copied))

    def finish(self, outcome: RunOutcome) -> None:
        self.outcome = outcome


class _Table:
    """Columns gathered in chunks and written as Parquet row groups."""

    def __init__(self, path: Path, rows_per_group: int = 200_000) -> None:
        self.path = path
        self.rows_per_group = rows_per_group
        self.chunks: dict[str, list[Any]] = {}
        self.rows = 0
        self.writer: Any = None

    def add(self, columns: dict[str, Any], n: int) -> None:
        if n == 0:
            return
        for name, value in columns.items():
            self.chunks.setdefault(name, []).append(value)
        self.rows += n
        if self.rows >= self.rows_per_group:
            self.flush()

    def flush(self) -> None:
        import pyarrow as pa  # type: ignore[import-untyped]
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        if not self.rows:
            return
        arrays = {}
        for name, parts in self.chunks.items():
            if isinstance(parts[0], list):
                arrays[name] = pa.array([x for p in parts for x in p], pa.string())
            else:
                arrays[name] = pa.array(np.concatenate(parts))
        table = pa.table(arrays)
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.path, table.schema, compression="zstd")
        self.writer.write_table(table)
        self.chunks = {}
        self.rows = 0

    def close(self) -> None:
        self.flush()
        if self.writer is not None:
            self.writer.close()


class ParquetSink:
    """``trains.parquet``, ``substations.parquet``, ``storage.parquet`` and
    ``voltage_profile.parquet`` in ``out_dir`` (columns in docs/architecture.md)."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = Path(out_dir)

    def start(self, run: RunModel) -> None:
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.run = run
        self.ids = np.array(run.vehicle_ids, dtype=object)
        self.tracks = np.array(run.track_ids, dtype=object)
        power = run.power
        self.sub_ids = np.array(power.substation_ids if power else (), dtype=object)
        self.sto_ids = np.array(power.storage_ids if power else (), dtype=object)
        self.trains = _Table(self.out_dir / "trains.parquet")
        self.subs = _Table(self.out_dir / "substations.parquet")
        self.storage = _Table(self.out_dir / "storage.parquet")
        self.profile = _Table(self.out_dir / "voltage_profile.parquet")

    def step(self, r: StepRecord) -> None:
        n = r.slot.size
        cols: dict[str, Any] = {
            "time_s": np.full(n, r.time_s),
            "train_id": list(self.ids[r.slot]),
            "track": list(self.tracks[r.track]),
        }
        cols.update(zip(TRAIN_COLUMNS, train_block(r), strict=True))
        self.trains.add(cols, n)
        ns = self.sub_ids.size
        if ns:
            self.subs.add(
                {
                    "time_s": np.full(ns, r.time_s),
                    "substation_id": list(self.sub_ids),
                    "voltage_v": r.substation_voltage_v.copy(),
                    "current_a": r.substation_current_a.copy(),
                    "power_w": r.substation_power_w.copy(),
                },
                ns,
            )
        nk = self.sto_ids.size
        if nk:
            self.storage.add(
                {
                    "time_s": np.full(nk, r.time_s),
                    "storage_id": list(self.sto_ids),
                    "power_w": r.storage_power_w.copy(),
                    "soc": r.storage_soc.copy(),
                },
                nk,
            )
        if r.profile_voltage_v is not None and r.profile_chainage_m is not None:
            nt, npt = r.profile_voltage_v.shape
            self.profile.add(
                {
                    "time_s": np.full(nt * npt, r.time_s),
                    "track": [t for t in self.tracks for _ in range(npt)],
                    "chainage_m": np.tile(r.profile_chainage_m, nt),
                    "voltage_v": r.profile_voltage_v.reshape(-1).copy(),
                },
                nt * npt,
            )

    def finish(self, outcome: RunOutcome) -> None:
        for table in (self.trains, self.subs, self.storage, self.profile):
            table.close()
