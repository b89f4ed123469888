"""Zenoh access control in front of ``netsim serve``: the shipped example
``deploy/service-acl.json5`` itself, given with ``--config`` to a real service process.
Its sessions must log in; one logged in as ``viewer`` may subscribe and query the state
but its control messages are dropped (the run goes on as if they had never been sent);
another user's control is applied."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq  # type: ignore[import-untyped]
import pytest
import zenoh

from netsim.service.zenoh_bus import SessionOptions, session_config
from tests.service.conftest import (
    REPO,
    Server,
    client,
    free_port,
    get,
    replies,
    start_server,
    wait_state,
)

ACL = REPO / "deploy" / "service-acl.json5"
USERS = {"viewer": "view-pw", "operator": "op-pw"}


@pytest.fixture
def acl_cwd(tmp_path: Path) -> Path:
    """A working directory as the example expects it: ``deploy/credentials.txt`` in it
    (the example names the file relative to where the service runs)."""
    d = tmp_path / "cwd"
    (d / "deploy").mkdir(parents=True)
    text = "".join(f"{u}:{p}\n" for u, p in USERS.items())
    (d / "deploy" / "credentials.txt").write_text(text)
    return d


@pytest.mark.service
def test_the_shipped_example_loads_and_opens(
    acl_cwd: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """This Zenoh accepts the file: parsed as ``--config`` is, then a session opened with
    it (authentication and access control are built when the session opens)."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    conf = session_config(SessionOptions(config_file=ACL, listen=(endpoint,)))
    assert json.loads(conf.get_json("access_control/enabled")) is True
    assert json.loads(conf.get_json("scouting/multicast/enabled")) is False
    assert json.loads(conf.get_json("listen/endpoints")) == [endpoint]
    monkeypatch.chdir(acl_cwd)
    with zenoh.open(conf) as s:
        assert str(s.info.zid())


def _wait_running(s: zenoh.Session, run: str, timeout: float = 30.0) -> int:
    """Until the run has simulated a step; its step number."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        ok, body = get(s, f"netsim/{run}/state")
        if ok:
            return int(body["step"])
        time.sleep(0.1)
    raise AssertionError("the run did not start")


@pytest.mark.service
@pytest.mark.sumo
def test_viewer_control_is_dropped_and_operator_control_applies(
    servers: list[Server], tmp_path: Path, cache: Path, acl_cwd: Path
) -> None:
    run = "acl"
    srv = start_server(tmp_path, run, "--until", "08:04", "--paused", "--realtime", "100",
                       "--config", str(ACL), cache=cache, cwd=acl_cwd)  # fmt: skip
    servers.append(srv)
    ctl = f"netsim/{run}/control"
    with (
        client(srv.endpoint, user="operator", password=USERS["operator"]) as op,
        client(srv.endpoint, user="viewer", password=USERS["viewer"]) as viewer,
    ):
        wait_state(viewer, run)  # the viewer may query (the answer: no step yet)
        for who in ({}, {"user": "viewer", "password": "wrong"}):
            with pytest.raises(zenoh.ZError):  # no login, a wrong password: no session
                client(srv.endpoint, timeout_ms=1000, **who).close()  # type: ignore[arg-type]
        trains: list[bytes] = []
        lock = threading.Lock()

        def on_trains(sample: zenoh.Sample) -> None:
            with lock:
                trains.append(sample.payload.to_bytes())

        sub = viewer.declare_subscriber(f"netsim/{run}/trains", on_trains)
        # a paused run: the viewer's resume is dropped (no reply at all), it stays paused
        assert replies(viewer, ctl, {"command": "resume"}) == []
        time.sleep(0.5)
        ok, body = get(viewer, f"netsim/{run}/state")
        assert not ok and "no step" in body["error"]
        ok, body = get(op, ctl, {"command": "resume"})
        assert ok and body["accepted"], body
        step0 = _wait_running(viewer, run)
        denied = [
            {"command": "stop"},
            {"command": "pause"},
            {"command": "realtime", "factor": 1},
            {"command": "set_in_service", "element": "SSE_A", "in_service": False},
        ]
        for msg in denied:
            assert replies(viewer, ctl, msg) == [], msg
        time.sleep(0.5)  # at 100x real time: 50 simulated seconds, not paused, not stopped
        ok, body = get(viewer, f"netsim/{run}/state")
        assert ok and body["step"] >= step0 + 20, (step0, body["step"])
        # netsim watch logs in as the viewer with a client configuration file and shows
        # the line (the operator holds the run meanwhile)
        ok, body = get(op, ctl, {"command": "pause"})
        assert ok and body["accepted"], body
        login = tmp_path / "viewer.json5"
        login.write_text(json.dumps(
            {"transport": {"auth": {"usrpwd": {"user": "viewer", "password": USERS["viewer"]}}}}
        ))  # fmt: skip
        seen = subprocess.run(
            [sys.executable, "-m", "netsim", "watch", "--once", "--interval", "0.3",
             "--config", str(login), "--connect", srv.endpoint, run],
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        assert seen.returncode == 0, seen.stderr
        assert f"run {run}" in seen.stdout and "paused" in seen.stdout, seen.stdout
        assert "SSE_A" in seen.stdout and "energy:" in seen.stdout, seen.stdout
        ok, body = get(op, ctl, {"command": "resume"})
        assert ok and body["accepted"], body
        assert srv.wait() == 0
        sub.undeclare()
    with lock:
        assert len(trains) >= 20  # the viewer may subscribe
    log = [json.loads(x) for x in (srv.out / "control.jsonl").read_text().splitlines()]
    # the operator's, nothing of the viewer's
    assert [e["command"] for e in log] == ["resume", "pause", "resume"]
    summary = json.loads((srv.out / "summary.json").read_text())
    assert summary["outcome"]["status"] == "finished" and summary["control"] == log
    subs = pq.read_table(srv.out / "substations.parquet").to_pylist()
    sse_a = [r["voltage_v"] for r in subs if r["substation_id"] == "SSE_A"]
    assert sse_a and not any(math.isnan(v) for v in sse_a)  # SSE_A stayed in service
