"""Reading a recording back: every entity's chunks from the ``.rrd`` file (rerun-sdk's
``RrdReader``), gathered into arrays by entity path."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass
class Entity:
    static: dict[str, list[Any]] = field(default_factory=dict)  # component -> values
    times_s: list[float] = field(default_factory=list)
    rows: dict[str, list[Any]] = field(default_factory=dict)  # component -> one per time

    def series(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(times, values) of a Scalars entity, sorted by time."""
        t = np.array(self.times_s)
        v = np.array([r[0] for r in self.rows["Scalars:scalars"]], dtype=float)
        order = np.argsort(t, kind="stable")
        return t[order], v[order]


def read_rrd(path: Path) -> dict[str, Entity]:
    from rerun.chunk import RrdReader

    out: dict[str, Entity] = {}
    for chunk in RrdReader(path).stream():
        ent = out.setdefault(chunk.entity_path.lstrip("/"), Entity())
        table = chunk.to_record_batch().to_pydict()
        data = {k: v for k, v in table.items() if ":" in k}
        if chunk.is_static:
            for k, v in data.items():
                ent.static[k] = v[-1]
            continue
        if "sim_time" not in table:
            continue
        ent.times_s.extend(t.total_seconds() for t in table["sim_time"])
        n = len(table["sim_time"])
        for k, v in data.items():
            ent.rows.setdefault(k, []).extend(v)
        for k in ent.rows:
            if k not in data:
                ent.rows[k].extend([None] * n)
    return out
