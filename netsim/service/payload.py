"""The key-expression tree and the payloads (docs/service.md is their reference).

Keys, under ``netsim/<run>/`` (a run id is one key chunk: letters, digits, ``-_.``)::

    status                      JSON  simulated time, state, real-time factor (published)
    trains                      JSON  every running train, in columns (published)
    substations, storage        JSON  every source of the run, in columns (published)
    energy                      JSON  the line's energy so far, kWh (published; queryable)
    line/voltage_profile        Arrow voltage along every track (published on profile steps)
    events                      JSON  each accepted control message (published)
    state                       JSON  the whole line now (queryable)
    trains/<id>/history         JSON  ?from=..;to=..  one train's recent steps (queryable)
    voltage                     JSON  ?track=..;chainage_m=..  the line voltage now (queryable)
    summary                     JSON  summary.json once the run has ended (queryable)
    control                     JSON  what-if control (queryable: the payload is the message)
    alive                       liveliness token while the service runs

Every JSON payload is UTF-8 JSON with the unit in each field name (SI, docs/units.md
signs); a value that does not exist (the voltage of a substation out of service) is
``null``. Columns are lists of equal length, row k of each belonging together.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import orjson
from numpy.typing import NDArray

from netsim.engine.sinks import TRAIN_COLUMNS

__all__ = ["TRAIN_COLUMNS", "arrow_profile", "check_run_id", "dumps", "key", "values"]

ROOT = "netsim"
_RUN_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


def check_run_id(run_id: str) -> str:
    if not _RUN_ID.match(run_id):
        raise ValueError(
            f"run id {run_id!r} must be 1-64 letters, digits, '-', '_' or '.' (one key chunk)"
        )
    return run_id


def key(run_id: str, *parts: str) -> str:
    return "/".join((ROOT, run_id, *parts))


def values(a: NDArray[Any]) -> list[Any]:
    """A column as a Python list: floats exactly, NaN as None."""
    out: list[Any] = a.tolist()
    if a.dtype.kind == "f" and np.isnan(a).any():
        return [None if math.isnan(x) else x for x in out]
    return out


def dumps(obj: Any) -> bytes:
    """JSON, compact; numpy arrays as lists; floats exactly (shortest round-trip form),
    NaN and infinities as ``null``. orjson: Python's own encoder cost 1-2 us per float on
    the project's machine, up to ~0.9 ms for one step of the metro's trains."""
    return orjson.dumps(obj, option=orjson.OPT_SERIALIZE_NUMPY)


def arrow_profile(
    time_s: float, tracks: tuple[str, ...], chainage_m: NDArray[np.float64], voltage_v: Any
) -> bytes:
    """The voltage profile as one Arrow IPC stream (one record batch): columns ``track``
    (utf8), ``chainage_m`` and ``voltage_v`` (float64), a row per track and point;
    ``time_s`` in the schema's metadata (as text)."""
    import pyarrow as pa  # type: ignore[import-untyped]

    nt, npt = voltage_v.shape
    table = pa.table(
        {
            "track": pa.array([t for t in tracks for _ in range(npt)], pa.string()),
            "chainage_m": pa.array(np.tile(chainage_m, nt)),
            "voltage_v": pa.array(np.asarray(voltage_v).reshape(-1)),
        }
    ).replace_schema_metadata({"time_s": repr(float(time_s))})
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    out: bytes = sink.getvalue().to_pybytes()
    return out
