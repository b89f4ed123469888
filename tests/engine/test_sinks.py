"""The Parquet tables the sink writes: rows added step by step as arrays, scalars and
blocks come back row for row, across row groups."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from netsim.engine.sinks import _Table


def test_steps_of_arrays_scalars_and_blocks_read_back_row_for_row(tmp_path: Path) -> None:
    path = tmp_path / "t.parquet"
    table = _Table(path, rows_per_group=5)  # a row group once 5 rows or more wait
    ids = np.array(["a", "b", "c"], dtype=object)
    expected: dict[str, list[object]] = {"time_s": [], "id": [], "x": [], "y": []}
    for step, slots in enumerate(([0, 2], [], [1], [0, 1, 2], [2], [0, 1])):
        k = np.array(slots, dtype=np.intp)
        block = np.array([10.0 * step + k, -k.astype(float)])
        table.add({"time_s": float(step), "id": ids[k]}, k.size, block=(("x", "y"), block))
        expected["time_s"] += [float(step)] * k.size
        expected["id"] += [str(i) for i in ids[k]]
        expected["x"] += list(block[0])
        expected["y"] += list(block[1])
    table.close()
    got = pq.read_table(path)
    assert got.schema.names == ["time_s", "id", "x", "y"]
    assert got.schema.field("id").type == pa.string()
    assert got.to_pydict() == expected
    assert pq.ParquetFile(path).metadata.num_row_groups == 2  # after 6 rows, then the last 3
