"""The rows of ``runs.parquet``: one run's results as flat, unit-named columns.

The row is taken from the run's own ``summary.json`` (``netsim.engine.summary``, the one
owner of those figures) — the energy ledger, the voltages and their EN 50163/50388
limits, punctuality and safety — or from a braking result; nothing is recomputed here
except the sum of the positive delays (``lost_time_s``), the N-1 figure.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from netsim.traffic.braking import BrakingResult

__all__ = ["braking_row", "read_rows", "summary_row", "write_rows"]

_VOLTAGE = (
    "min_pantograph_voltage_v",
    "max_pantograph_voltage_v",
    "mean_useful_voltage_line_v",
    "umin1_v",
    "umax2_v",
    "below_umin1_s",
    "below_umin1_count",
    "above_umax2_s",
    "above_umax2_count",
    "collapse_steps",
    "not_converged_steps",
)
_PUNCTUALITY = ("stops", "not_reached", "mean_delay_s", "max_delay_s", "within_60_s")


def summary_row(summary: dict[str, Any]) -> dict[str, Any]:
    """The columns of one coupled run, from its ``summary.json`` dict."""
    row: dict[str, Any] = {
        "outcome": summary["outcome"]["status"],
        "trains": summary["trains"],
        "steps": summary["steps"],
        "sim_wall_time_s": summary["wall_time_s"],
        "scenario_sha256": summary["scenario"]["sha256"],
        "out_of_service": ",".join(summary["out_of_service"]),
    }
    for key, value in summary["energy_kwh"].items():
        if isinstance(value, int | float) or value is None:
            row[key if key.endswith("_kwh") else f"{key}_kwh"] = value
    voltage = summary["voltage"]
    row.update({k: voltage.get(k) for k in _VOLTAGE})
    punctuality = summary["punctuality"]
    row.update({k: punctuality.get(k) for k in _PUNCTUALITY})
    delays = [a["delay_s"] for a in punctuality["arrivals"] if a["delay_s"] is not None]
    row["lost_time_s"] = round(sum(d for d in delays if d > 0), 6)
    row.update({f"safety_{k}": v for k, v in summary["safety"].items()})
    return row


def braking_row(result: BrakingResult) -> dict[str, Any]:
    """The columns of one braking-calculator point (seed 001)."""
    return {
        "method": result.method,
        "rotating_mass_factor": result.rotating_mass_factor,
        "initial_speed_kmh": result.initial_speed_kmh,
        "final_speed_kmh": result.final_speed_kmh,
        "braking_distance_m": result.total_distance_m,
        "braking_time_s": result.total_time_s,
        "actual_braking_distance_m": result.actual_distance_m,
        "preparation_distance_m": result.preparation_distance_m,
        "preparation_time_s": result.preparation_time_s,
        "mean_deceleration_m_per_s2": result.mean_deceleration_m_per_s2,
    }


def _columns(rows: Sequence[dict[str, Any]]) -> list[str]:
    names: dict[str, None] = {}
    for row in rows:
        names.update(dict.fromkeys(row))
    return list(names)


def write_rows(rows: Sequence[dict[str, Any]], out_dir: Path) -> tuple[Path, Path]:
    """``runs.parquet`` and ``runs.csv`` in ``out_dir``: one row per run, the union of the
    columns (a column a run lacks is null); a column of mixed types is written as text."""
    import pyarrow as pa  # type: ignore[import-untyped]
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    names = _columns(rows)
    arrays = {}
    for name in names:
        values = [row.get(name) for row in rows]
        try:
            arrays[name] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):
            arrays[name] = pa.array([None if v is None else str(v) for v in values])
    parquet = out_dir / "runs.parquet"
    pq.write_table(pa.table(arrays), parquet)
    text = out_dir / "runs.csv"
    with text.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)
    return parquet, text


def read_rows(out_dir: Path) -> list[dict[str, Any]]:
    """The rows of a sweep's ``runs.parquet`` (for ``netsim plot``)."""
    import pyarrow.parquet as pq

    return list(pq.read_table(out_dir / "runs.parquet").to_pylist())


def read_row(path: Path) -> dict[str, Any] | None:
    """A run's ``row.json``, or None when it is missing or unreadable (then the run is redone)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None
