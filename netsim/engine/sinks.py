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
from numpy.typing import NDArray

from netsim.engine.record import TRAIN_COLUMNS, StepRecord, train_block

if TYPE_CHECKING:
    from netsim.engine.model import RunModel

__all__ = ["TRAIN_COLUMNS", "ListSink", "ParquetSink", "RunOutcome", "Sink"]

FloatArray = NDArray[np.float64]
_SUB_COLUMNS = ("voltage_v", "current_a", "power_w")
_STO_COLUMNS = ("power_w", "soc")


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
    """One Parquet file, written in row groups of about ``rows_per_group`` rows.

    Each step adds its rows as arrays as they come (no per-row Python work): a column is an
    array of the step's rows, or a scalar for all of them (the step's time), or rows of a
    2-D block (several columns at once, e.g. a record's train block); object arrays are
    strings. The row group is assembled with a few numpy calls when it is written.
    """

    def __init__(self, path: Path, rows_per_group: int = 200_000) -> None:
        self.path = path
        self.rows_per_group = rows_per_group
        self.names: list[str] | None = None  # the columns, in the file's order
        self.parts: dict[str, list[Any]] = {}
        self.blocks: list[FloatArray] = []
        self.block_names: tuple[str, ...] = ()
        self.counts: list[int] = []
        self.rows = 0
        self.writer: Any = None

    def add(
        self,
        columns: dict[str, Any],
        n: int,
        block: tuple[tuple[str, ...], FloatArray] | None = None,
    ) -> None:
        """``n`` rows: ``columns`` (arrays of n values, or scalars), then the rows of
        ``block`` as columns of the names given (the arrays are kept: pass ones that
        nothing changes later)."""
        if n == 0:
            return
        if self.names is None:
            self.names = list(columns)
            self.block_names = block[0] if block is not None else ()
            self.parts = {name: [] for name in self.names}
        for name, value in columns.items():
            self.parts[name].append(value)
        if block is not None:
            self.blocks.append(block[1])
        self.counts.append(n)
        self.rows += n
        if self.rows >= self.rows_per_group:
            self.flush()

    def flush(self) -> None:
        import pyarrow as pa  # type: ignore[import-untyped]
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        if not self.rows or self.names is None:
            return
        arrays = {}
        for name in self.names:
            parts = self.parts[name]
            if np.ndim(parts[0]) == 0:  # one value per step, for each of its rows
                values = np.repeat(np.asarray(parts), self.counts)
            else:
                values = np.concatenate(parts)
            arrays[name] = pa.array(values, pa.string() if values.dtype == object else None)
        if self.blocks:
            rows = np.concatenate(self.blocks, axis=1)
            for j, name in enumerate(self.block_names):
                arrays[name] = pa.array(rows[j])
        table = pa.table(arrays)
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.path, table.schema, compression="zstd")
        self.writer.write_table(table)
        self.parts = {name: [] for name in self.names}
        self.blocks, self.counts, self.rows = [], [], 0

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
        self.trains.add(
            {"time_s": r.time_s, "train_id": self.ids[r.slot], "track": self.tracks[r.track]},
            n,
            block=(TRAIN_COLUMNS, train_block(r)),
        )
        ns = self.sub_ids.size
        if ns:
            sub = np.array([r.substation_voltage_v, r.substation_current_a, r.substation_power_w])
            self.subs.add(
                {"time_s": r.time_s, "substation_id": self.sub_ids}, ns, block=(_SUB_COLUMNS, sub)
            )
        nk = self.sto_ids.size
        if nk:
            sto = np.array([r.storage_power_w, r.storage_soc])
            self.storage.add(
                {"time_s": r.time_s, "storage_id": self.sto_ids}, nk, block=(_STO_COLUMNS, sto)
            )
        if r.profile_voltage_v is not None and r.profile_chainage_m is not None:
            nt, npt = r.profile_voltage_v.shape
            self.profile.add(
                {
                    "time_s": r.time_s,
                    "track": np.repeat(self.tracks, npt),
                    "chainage_m": np.tile(r.profile_chainage_m, nt),
                    "voltage_v": r.profile_voltage_v.reshape(-1).copy(),
                },
                nt * npt,
            )

    def finish(self, outcome: RunOutcome) -> None:
        for table in (self.trains, self.subs, self.storage, self.profile):
            table.close()
