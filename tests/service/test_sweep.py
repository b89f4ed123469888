"""``netsim sweep`` for real: a Dask scheduler and two workers started as separate processes
on loopback, the embedded local cluster, a failing run, ``--resume``.

The sweeps run ``timetables/tiny.yaml`` (seconds per run). The client is the ``netsim``
command in a subprocess, as a user runs it.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest

from tests.conftest import CliRunner
from tests.service.conftest import TINY, env, free_port

pytestmark = [pytest.mark.service, pytest.mark.sumo, pytest.mark.slow]

#: columns that differ between two identical runs: clocks
TIMING = {"sim_wall_time_s", "run_wall_time_s"}

SWEEP = f"""\
name: tiny-grid
scenario: {TINY}
window: {{from: "08:00", until: "08:10"}}
parameters:
  - path: rolling_stock.emu.braking.electric.max_power_w
    values: [1.0e6, 3.6e6]
  - path: power_supply.substations.SSE_A.no_load_voltage_v
    values: [3400, 3700]
  - path: power_supply.substations.SSE_B.no_load_voltage_v
    range: {{from: 3500, to: 3700, step: 200}}
"""

FAILING = f"""\
name: tiny-failing
scenario: {TINY}
window: {{from: "08:00", until: "08:10"}}
parameters:
  - path: timetable.services.T101.units
    values: [1, 2]
  - path: power_supply.substations.SSE_A.no_load_voltage_v
    values: [3400, 3700]
"""


def _rows(out: Path) -> list[dict[str, Any]]:
    return list(pq.read_table(out / "runs.parquet").to_pylist())


def _wait_for(
    log: Path, text: str, count: int, proc: subprocess.Popen[str], timeout: float
) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if log.exists() and log.read_text().count(text) >= count:
            return
        if proc.poll() is not None:
            raise AssertionError(f"{proc.args} exited {proc.returncode}: {log.read_text()}")
        time.sleep(0.2)
    raise AssertionError(f"no '{text}' in {log} after {timeout} s: {log.read_text()}")


@pytest.fixture
def dask_cluster(tmp_path: Path) -> Iterator[str]:
    """``dask scheduler`` and two ``dask worker`` processes (one thread each) on 127.0.0.1,
    no dashboards; the workers import netsim from this checkout."""
    dask = str(Path(sys.executable).parent / "dask")
    address = f"tcp://127.0.0.1:{free_port()}"
    procs: list[subprocess.Popen[str]] = []
    logs = [tmp_path / "scheduler.log", tmp_path / "worker-0.log", tmp_path / "worker-1.log"]
    port = address.rsplit(":", 1)[1]
    commands = [
        [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard",
         "--dashboard-address", "127.0.0.1:0"],
        *[
            [dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--nworkers",
             "1", "--no-dashboard", "--memory-limit", "0", "--no-nanny"]
            for _ in range(2)
        ],
    ]  # fmt: skip
    try:
        for k, (cmd, log) in enumerate(zip(commands, logs, strict=True)):
            with log.open("w") as f:
                procs.append(subprocess.Popen(cmd, env=env(), stdout=f, stderr=f, text=True))
            if k == 0:
                _wait_for(log, "Scheduler at", 1, procs[0], 60)
        for proc, log in zip(procs[1:], logs[1:], strict=True):
            _wait_for(log, "Registered to", 1, proc, 90)
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def _comparable(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def test_cluster_and_local_give_identical_results(
    tmp_path: Path, dask_cluster: str, run_cli: CliRunner
) -> None:
    sweep = tmp_path / "grid.yaml"
    sweep.write_text(SWEEP)
    on_cluster, local = tmp_path / "cluster", tmp_path / "local"
    a = run_cli("sweep", str(sweep), "--scheduler", dask_cluster, "--out", str(on_cluster),
                "--quiet", timeout=240)  # fmt: skip
    assert a.code == 0, a.err
    assert f"8 run(s) on {dask_cluster}" in a.err
    b = run_cli("sweep", str(sweep), "--out", str(local), "--quiet", timeout=240)
    assert b.code == 0, b.err
    assert "local cluster of 2 worker processes" in b.err
    rows = _rows(local)
    assert len(rows) == 8 and {r["status"] for r in rows} == {"ok"}
    assert _comparable(_rows(on_cluster)) == _comparable(rows)
    assert len({r["run_id"] for r in rows}) == 8
    for row in rows:
        assert (local / "runs" / row["run_id"] / "trains.parquet").is_file()
        assert abs(row["balance_error_kwh"]) < 1e-3 * row["substations_delivered_kwh"]
    # the parameters reached the physics: a stiffer SSE_A lifts the lowest pantograph voltage,
    # a larger electric brake returns more energy to the line (everything else equal)
    by = {
        (r["param.rolling_stock.emu.braking.electric.max_power_w"],
         r["param.power_supply.substations.SSE_A.no_load_voltage_v"],
         r["param.power_supply.substations.SSE_B.no_load_voltage_v"]): r
        for r in rows
    }  # fmt: skip
    for p in (1.0e6, 3.6e6):
        for vb in (3500, 3700):
            assert (
                by[p, 3700, vb]["min_pantograph_voltage_v"]
                > by[p, 3400, vb]["min_pantograph_voltage_v"]
            )
    for va in (3400, 3700):
        for vb in (3500, 3700):
            more, less = by[3.6e6, va, vb], by[1.0e6, va, vb]
            assert more["regeneration_at_pantographs_kwh"] > less["regeneration_at_pantographs_kwh"]
    # --resume on a finished sweep runs nothing (and starts no cluster)
    c = run_cli("sweep", str(sweep), "--out", str(local), "--resume", "--quiet")
    assert c.code == 0, c.err
    assert "8 run(s) already done" in c.err and "0 run now" in c.out


def test_failing_run_is_reported_and_resume_keeps_finished_runs(
    tmp_path: Path, run_cli: CliRunner
) -> None:
    sweep = tmp_path / "failing.yaml"
    sweep.write_text(FAILING)
    out = tmp_path / "out"
    first = run_cli("sweep", str(sweep), "--out", str(out), "--quiet", timeout=240)
    assert first.code == 1, first.err
    assert "2 of 4 run(s) ok, 2 failed" in first.out
    assert first.err.count("single units only") == 2  # each failure with its error
    rows = _rows(out)
    failed = [r for r in rows if r["status"] == "failed"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert {r["param.timetable.services.T101.units"] for r in failed} == {2}
    assert all("single units only" in r["error"] for r in failed)
    assert all(r["substations_delivered_kwh"] > 0 for r in ok) and len(ok) == 2
    stamps = {r["run_id"]: (out / "runs" / r["run_id"] / "row.json").stat().st_mtime_ns for r in ok}
    # a finished run removed from the folder is redone; the others are kept, the failed retried
    shutil.rmtree(out / "runs" / ok[0]["run_id"])
    again = run_cli("sweep", str(sweep), "--out", str(out), "--resume", "--quiet", timeout=240)
    assert again.code == 1
    assert "1 run(s) already done" in again.err and "3 run now" in again.out
    kept = ok[1]["run_id"]
    assert (out / "runs" / kept / "row.json").stat().st_mtime_ns == stamps[kept]
    assert _comparable(_rows(out)) == _comparable(rows)
