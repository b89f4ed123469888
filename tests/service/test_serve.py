"""``netsim serve`` across processes: every step to subscribers, queries while it runs,
live control, SIGTERM. Each test starts a real service process on a free loopback port
and talks to it from client sessions (this process, subscriber processes)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq  # type: ignore[import-untyped]
import pytest

from netsim.engine.sinks import TRAIN_COLUMNS
from netsim.power.laws import MODE_TOL
from tests.service.conftest import (
    TINY,
    TRAINS_OUT_S,
    Server,
    client,
    env,
    get,
    read_messages,
    start_server,
    start_subscriber,
    wait_sim_time,
    wait_state,
)

pytestmark = [pytest.mark.service, pytest.mark.sumo]

UNTIL = "08:08"  # both trains have run their trip (08:01–08:07:30)


@pytest.fixture(scope="module")
def baseline(tmp_path_factory: pytest.TempPathFactory, cache: Path) -> Path:
    """``netsim run`` of the same window: what the service must reproduce."""
    out = tmp_path_factory.mktemp("baseline")
    subprocess.run(
        [sys.executable, "-m", "netsim", "run", str(TINY), "--quiet", "--until", UNTIL,
         "--out", str(out)],
        env={**env(), "NETSIM_CACHE": str(cache)}, check=True, capture_output=True,
    )  # fmt: skip
    return out


def _by_time(path: Path, table: str) -> dict[float, dict[str, Any]]:
    t = pq.read_table(path / f"{table}.parquet").to_pylist()
    out: dict[float, dict[str, Any]] = {}
    for row in t:
        out.setdefault(row["time_s"], {k: [] for k in row})
        for k, v in row.items():
            out[row["time_s"]][k].append(v)
    return out


def _launch(servers: list[Server], tmp: Path, cache: Path, run: str, *args: str) -> Server:
    s = start_server(tmp, run, "--until", UNTIL, "--paused", *args, cache=cache)
    servers.append(s)
    return s


def test_subscribers_get_every_step_equal_to_netsim_run(
    servers: list[Server], tmp_path: Path, cache: Path, baseline: Path
) -> None:
    srv = _launch(servers, tmp_path, cache, "all", "--realtime", "150")
    with client(srv.endpoint) as s:
        wait_state(s, "all")
        a = start_subscriber(srv.endpoint, "all", tmp_path / "a.jsonl")
        b = start_subscriber(srv.endpoint, "all", tmp_path / "b.jsonl")
        assert get(s, "netsim/all/control", {"command": "resume"})[0]
        wait_sim_time(s, "all", TRAINS_OUT_S)  # trains running: a late joiner asks the state
        late = start_subscriber(srv.endpoint, "all", tmp_path / "c.jsonl", "--state-first")
        assert srv.wait() == 0
    assert a.wait(timeout=30) == 0 and b.wait(timeout=30) == 0 and late.wait(timeout=30) == 0
    msgs = read_messages(tmp_path / "a.jsonl")
    assert msgs == read_messages(tmp_path / "b.jsonl")
    steps = [m["step"] for m in msgs]
    assert steps == list(range(len(msgs)))  # every step, in order
    times = [m["time_s"] for m in msgs]
    ref = _by_time(baseline, "trains")
    assert times == sorted(ref)  # the steps netsim run recorded (those with trains)
    for m in msgs:
        row = ref[m["time_s"]]
        assert m["train_id"] == row["train_id"]
        for name in TRAIN_COLUMNS:
            assert m[name] == row[name], (m["time_s"], name)  # exactly: JSON floats round-trip
    # the late joiner: the state it got, then every step after it
    state = json.loads((tmp_path / "c.jsonl.state").read_text())
    c = read_messages(tmp_path / "c.jsonl")
    assert c and c == [m for m in msgs if m["step"] >= c[0]["step"]]
    assert state["step"] <= c[0]["step"] and c[0]["step"] > 0
    assert state["trains"]["train_id"]  # trains were running when it joined


def test_queries_while_running_and_malformed_ones(
    servers: list[Server], tmp_path: Path, cache: Path
) -> None:
    srv = _launch(servers, tmp_path, cache, "q", "--realtime", "100", "--linger", "5")
    with client(srv.endpoint) as s:
        wait_state(s, "q")
        ok, body = get(s, "netsim/q/state")
        assert not ok and "no step" in body["error"]
        assert get(s, "netsim/q/control", {"command": "resume"})[0]
        wait_sim_time(s, "q", TRAINS_OUT_S)
        bad = {
            "netsim/q/voltage?track=9;chainage_m=100": "unknown track",
            "netsim/q/voltage?track=1;chainage_m=abc": "expected a number",
            "netsim/q/voltage?track=1;chainage_m=99999": "expected 0..10000",
            "netsim/q/voltage?track=1": "give track and chainage_m",
            "netsim/q/trains/T999/history": "unknown train 'T999'",
            "netsim/q/trains/T101/history?from=08:05;to=08:04": "must not be after",
            "netsim/q/trains/T101/history?from=soon": "HH:MM",
            "netsim/q/state?fmt=xml": "unknown parameter",
            "netsim/q/summary": "not ended",
        }
        for selector, words in bad.items():
            ok, body = get(s, selector)
            assert not ok and words in body["error"], (selector, body)
        selectors = [
            "netsim/q/state",
            "netsim/q/trains/T101/history?from=08:01;to=08:30",
            "netsim/q/voltage?track=1;chainage_m=5000",
            "netsim/q/energy",
        ]
        answered: list[dict[str, Any]] = []
        for i in range(1000):
            ok, body = get(s, selectors[i % 4])
            assert ok, body
            answered.append(body)
        assert srv.proc.poll() is None  # still running after the 1,000 queries
        st = answered[-4]
        assert set(st["trains"]["train_id"]) <= {"T101", "T202"} and st["status"]["run"] == "q"
        hist = answered[-3]
        assert hist["time_s"] == sorted(hist["time_s"]) and len(hist["time_s"]) > 10
        assert all(np.diff(hist["chainage_m"]) >= -1e-9)  # T101 runs up the line
        v = answered[-2]["voltage_v"]
        # a regenerating train holds its pantograph at tiny's max_regen_voltage_v (3900 V),
        # which the mode rules accept to MODE_TOL relative: 3900.000000000001 was seen
        assert 2000.0 < v <= 3900.0 * (1.0 + MODE_TOL)
        energies = [b["substations_delivered_kwh"] for b in answered[3::4]]
        assert energies == sorted(energies) and energies[-1] > 0
        # the run ends; while the service lingers the summary is there, the state still is
        end = time.monotonic() + 30.0
        while time.monotonic() < end:
            ok, summary = get(s, "netsim/q/summary")
            if ok:
                break
            time.sleep(0.2)
        assert ok and summary["outcome"]["status"] == "finished", summary
        assert summary["control"][0]["command"] == "resume"
        assert get(s, "netsim/q/state")[0]
        ok, body = get(s, "netsim/q/control", {"command": "pause"})
        assert not ok and "has ended" in body["error"]
        assert srv.wait() == 0


def test_control_takes_a_substation_out_and_refuses_malformed(
    servers: list[Server], tmp_path: Path, cache: Path, baseline: Path
) -> None:
    srv = _launch(servers, tmp_path, cache, "ctl", "--realtime", "100")
    with client(srv.endpoint) as s:
        wait_state(s, "ctl")
        malformed = [
            (b"not json", "not JSON"),
            ({"command": "explode"}, "expected one of"),
            ({"command": "set_in_service", "element": "SSE_A", "in_service": "no"}, "true or"),
            ({"command": "set_in_service", "element": "SSE_X", "in_service": False}, "unknown"),
            ({"command": "realtime", "factor": -2}, "expected 0.."),
            ({"command": "pause", "now": True}, "unknown field"),
            ({"command": "set_storage_control", "element": "SSE_A",
              "charge_above_v": 3700}, "not a storage unit"),
        ]  # fmt: skip
        assert get(s, "netsim/ctl/control", {"command": "resume"})[0]
        for msg, words in malformed:
            ok, body = get(s, "netsim/ctl/control", msg)
            assert not ok and words in body["error"], (msg, body)
        wait_sim_time(s, "ctl", TRAINS_OUT_S)
        ok, body = get(
            s, "netsim/ctl/control",
            {"command": "set_in_service", "element": "SSE_A", "in_service": False},
        )  # fmt: skip
        assert ok and body["accepted"], body
        t_from = body["applies_from_s"]
        assert srv.wait() == 0
    subs = _by_time(srv.out, "substations")
    ref = _by_time(baseline, "substations")
    trains, ref_trains = _by_time(srv.out, "trains"), _by_time(baseline, "trains")
    # before the change: the same run as netsim run (the malformed messages changed nothing)
    for t in (t for t in ref if t < t_from):
        assert subs[t]["power_w"] == ref[t]["power_w"], t
    # from it on: SSE_A feeds nothing, SSE_B carries more, the trains see less voltage
    after = [t for t in ref if t >= t_from and t in trains and t in ref_trains]
    assert len(after) > 30
    for t in after:
        assert subs[t]["power_w"][0] == 0.0 and np.isnan(subs[t]["voltage_v"][0])
    drawn = [t for t in after if sum(ref[t]["power_w"]) > 1e5]  # the trains draw
    assert np.mean([subs[t]["power_w"][1] for t in drawn]) > np.mean(
        [ref[t]["power_w"][1] for t in drawn]
    )
    vmin = np.mean([min(trains[t]["pantograph_voltage_v"]) for t in drawn])
    vref = np.mean([min(ref_trains[t]["pantograph_voltage_v"]) for t in drawn])
    assert vmin < vref
    log = [json.loads(x) for x in (srv.out / "control.jsonl").read_text().splitlines()]
    assert [e["command"] for e in log] == ["resume", "set_in_service"]
    summary = json.loads((srv.out / "summary.json").read_text())
    assert summary["control"] == log and summary["outcome"]["status"] == "finished"


def test_sigterm_ends_within_2_s_with_complete_results(
    servers: list[Server], tmp_path: Path, cache: Path
) -> None:
    srv = _launch(servers, tmp_path, cache, "term", "--realtime", "60")
    with client(srv.endpoint) as s:
        wait_state(s, "term")
        assert get(s, "netsim/term/control", {"command": "resume"})[0]
        time.sleep(2.0)
        t0 = time.monotonic()
        srv.proc.send_signal(signal.SIGTERM)
        code = srv.wait(timeout=10)
        took = time.monotonic() - t0
    assert took < 2.0, took
    assert code == 130
    summary = json.loads((srv.out / "summary.json").read_text())
    assert summary["outcome"]["status"] == "interrupted"
    rows = pq.read_table(srv.out / "trains.parquet").column("time_s").to_pylist()
    assert rows and summary["steps"] > 60
    # complete up to then: every step with trains from the first departure to the end
    times = sorted(set(rows))
    assert np.all(np.diff(times) == 1.0)
    assert times[-1] <= summary["steps"] + 8 * 3600.0


def test_a_line_process_that_dies_ends_the_run_with_its_results(
    servers: list[Server], tmp_path: Path, cache: Path
) -> None:
    """The Zenoh session lives in the line process: if it dies, the run ends there as
    "failed" with a message saying so, its results written (no hang, no traceback)."""
    import psutil  # type: ignore[import-untyped]

    srv = _launch(servers, tmp_path, cache, "dies", "--realtime", "60")
    with client(srv.endpoint) as s:
        wait_state(s, "dies")
        assert get(s, "netsim/dies/control", {"command": "resume"})[0]
        time.sleep(1.0)
    (line,) = psutil.Process(srv.proc.pid).children()
    assert "netsim.service.line_process" in " ".join(line.cmdline())
    line.kill()
    code = srv.wait(timeout=30)
    assert code == 1
    log = (tmp_path / "dies.log").read_text()
    assert "netsim serve: failed: " in log and "line process" in log, log
    assert "Traceback" not in log
    summary = json.loads((srv.out / "summary.json").read_text())
    assert summary["outcome"]["status"] == "failed"
    assert "line process" in summary["outcome"]["message"]
    assert pq.read_table(srv.out / "trains.parquet").num_rows > 0
