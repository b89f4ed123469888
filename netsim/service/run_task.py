"""One run of a sweep, as shipped to a Dask worker, and what the worker does with it.

A :class:`RunTask` carries its validated scenario (or braking case) itself, so a worker
needs only the installed package, not the sweep's files; the run's own outputs go to
``out_dir`` (a folder the worker can write: on a cluster of several machines, a shared
path — docs/sweeps.md). :func:`execute` never raises for a run that fails: it returns
the row with ``status`` and ``error``, and the sweep goes on.
"""

from __future__ import annotations

import hashlib
import json
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from netsim.errors import NetsimError
from netsim.service.results import braking_row, summary_row

if TYPE_CHECKING:
    from netsim.scenario import Scenario
    from netsim.traffic.braking import BrakingCase

__all__ = ["RunTask", "Scalar", "execute", "run_id"]

Scalar = bool | int | float | str


def run_id(study: str, params: dict[str, Scalar], settings: dict[str, Any]) -> str:
    """A stable id: the hash of the study, the run's parameters and the run settings."""
    text = json.dumps({"study": study, "params": params, "settings": settings}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class RunTask:
    run_id: str
    study: str
    params: dict[str, Scalar]
    #: sha256 of the resolved variant (scenario or case): what ``--resume`` compares
    input_sha256: str
    scenario: Scenario | None = None
    case: BrakingCase | None = None
    start_s: float | None = None
    end_s: float | None = None
    step_s: float | None = None
    power: bool = True
    out_dir: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def _timetable(task: RunTask) -> dict[str, Any]:
    from netsim.engine.run import RunOptions, run_scenario

    assert task.scenario is not None
    options = RunOptions(
        start_s=task.start_s,
        end_s=task.end_s,
        step_s=task.step_s,
        power=task.power,
        out_dir=Path(task.out_dir) if task.out_dir is not None else None,
    )
    result = run_scenario(task.scenario, options, source=f"run {task.run_id}")
    row = summary_row(result.summary)
    if result.outcome.status != "finished":
        row["status"] = "failed"
        row["error"] = f"{result.outcome.status}: {result.outcome.message}"
    return row


def _braking_curve(task: RunTask) -> dict[str, Any]:
    from netsim.traffic.braking import solve

    assert task.case is not None
    return braking_row(solve(task.case))


def _braking_manoeuvre(task: RunTask) -> dict[str, Any]:
    from netsim.service.manoeuvre import POSITION, REQUEST, Manoeuvre, run_manoeuvre

    assert task.scenario is not None
    spec = dict(task.extra["manoeuvre"])
    request, position = float(spec.pop(REQUEST)), float(spec.pop(POSITION))
    return run_manoeuvre(task.scenario, Manoeuvre(**spec), request=request, position=position)


_STUDY = {"braking-curve": _braking_curve, "braking-manoeuvre": _braking_manoeuvre}


def execute(task: RunTask) -> dict[str, Any]:
    """Run ``task`` (in the worker's process) and return its row of ``runs.parquet``."""
    t0 = time.perf_counter()
    head: dict[str, Any] = {"run_id": task.run_id, "study": task.study}
    head.update({f"param.{k}": v for k, v in task.params.items()})
    try:
        body = _STUDY.get(task.study, _timetable)(task)
        body.setdefault("status", "ok")
        body.setdefault("error", None)
    except NetsimError as exc:
        body = {"status": "failed", "error": str(exc)}
    except Exception as exc:  # a bug in a run must not end the sweep: report it with its place
        last = traceback.extract_tb(exc.__traceback__)[-1]
        where = f"{Path(last.filename).name}:{last.lineno}"
        body = {"status": "failed", "error": f"{type(exc).__name__}: {exc} ({where})"}
    row = {**head, **body}
    row["input_sha256"] = task.input_sha256
    row["run_wall_time_s"] = round(time.perf_counter() - t0, 3)
    return row
