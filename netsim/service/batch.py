"""Running a sweep's runs on Dask: a local cluster of processes, or an existing scheduler.

Each run is one task (:func:`netsim.service.run_task.execute`) on a worker process with
one thread, so a process never holds two libsumo simulations at once. Without a scheduler
address a local cluster is started on 127.0.0.1 (no dashboard, one thread per worker);
with one, the sweep uses that cluster's workers, which need the installed package and
write each run's outputs under ``out_dir`` (shared with the client on a cluster of several
machines). Results: ``out_dir/runs/<run id>/`` (the run's own outputs and ``row.json``),
then ``out_dir/runs.parquet`` and ``runs.csv`` with one row per run.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.errors import InputError, NetsimError
from netsim.service.results import read_row, write_rows
from netsim.service.run_task import RunTask, execute
from netsim.service.sweep_plan import SweepPlan

__all__ = ["SweepResult", "cluster_client", "run_sweep"]

#: seconds to wait for an existing scheduler to answer
CONNECT_TIMEOUT_S = 20.0


@dataclass(frozen=True)
class SweepResult:
    rows: list[dict[str, Any]]  # in the plan's order
    executed: list[str]  # run ids run now (not taken from an earlier --resume'd sweep)
    failed: list[str]
    parquet: Path
    csv: Path
    wall_time_s: float


@contextmanager
def cluster_client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """A Dask client: on ``scheduler`` (``tcp://host:port``), or on a local cluster of
    ``workers`` processes (default 2) bound to 127.0.0.1 without a dashboard."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError) as exc:
            raise NetsimError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            client.close()  # type: ignore[no-untyped-call]
        return
    cluster = LocalCluster(  # type: ignore[no-untyped-call]
        n_workers=workers or 2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        scheduler_port=0,
        dashboard_address=None,
        worker_dashboard_address=None,
        # without a dashboard the scheduler still serves health checks over HTTP, by default
        # on port 8787: a free port on loopback instead (no clash with another sweep)
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        silence_logs=logging.ERROR,
        memory_limit=0,
    )
    client = Client(cluster)  # type: ignore[no-untyped-call]
    try:
        yield client
    finally:
        client.close()  # type: ignore[no-untyped-call]
        cluster.close()


def _done(task: RunTask, runs_dir: Path) -> dict[str, Any] | None:
    """The earlier row of ``task`` when it finished with the same input, else None."""
    row = read_row(runs_dir / task.run_id / "row.json")
    if row is None or row.get("status") != "ok" or row.get("input_sha256") != task.input_sha256:
        return None
    return row


def _lost(task: RunTask, exc: BaseException) -> dict[str, Any]:
    """The row of a run whose worker failed under it (killed, lost, cancelled)."""
    return {
        "run_id": task.run_id,
        "study": task.study,
        **{f"param.{k}": v for k, v in task.params.items()},
        "status": "failed",
        "error": f"the worker failed: {type(exc).__name__}: {exc}",
        "input_sha256": task.input_sha256,
    }


def run_sweep(
    plan: SweepPlan,
    out_dir: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    report: Callable[[str], None] | None = None,
    progress: bool = True,
) -> SweepResult:
    """Run ``plan``'s runs (those not already done with ``resume``) and write the tables."""
    from distributed import as_completed
    from tqdm import tqdm

    t0 = time.perf_counter()
    runs_dir = out_dir / "runs"
    try:
        runs_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError.single(
            None, "--out", f"cannot make '{runs_dir}': {exc.strerror}"
        ) from None
    say = report or (lambda _: None)
    rows: dict[str, dict[str, Any]] = {}
    todo: list[RunTask] = []
    for task in plan.tasks:
        earlier = _done(task, runs_dir) if resume else None
        if earlier is not None:
            rows[task.run_id] = earlier
        else:
            todo.append(dataclasses.replace(task, out_dir=str((runs_dir / task.run_id).resolve())))
    if resume:
        say(f"{len(rows)} run(s) already done in {out_dir}, {len(todo)} to run")
    failed: list[str] = []
    if todo:
        with cluster_client(scheduler, workers) as client:
            token = uuid.uuid4().hex[:8]
            futures = {
                client.submit(execute, t, key=f"run-{t.run_id}-{token}", pure=False): t
                for t in todo
            }
            bar = tqdm(total=len(todo), unit="run", disable=not progress)
            for future in as_completed(futures):  # type: ignore[no-untyped-call]
                task = futures[future]
                try:
                    row = future.result()
                except Exception as exc:  # the worker died or was lost: report, go on
                    row = _lost(task, exc)
                if row["status"] != "ok":
                    failed.append(task.run_id)
                    message = f"run {task.run_id} {task.params} failed: {row['error']}"
                    tqdm.write(message, sys.stderr)
                path = runs_dir / task.run_id / "row.json"
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(json.dumps(row, indent=1) + "\n")
                rows[task.run_id] = row
                bar.update(1)
            bar.close()
    ordered = [rows[t.run_id] for t in plan.tasks]
    parquet, csv = write_rows(ordered, out_dir)
    return SweepResult(
        ordered, [t.run_id for t in todo], failed, parquet, csv, time.perf_counter() - t0
    )
