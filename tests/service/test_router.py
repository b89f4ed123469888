"""``netsim serve --connect`` to a Zenoh router: the service listens on nothing, and a
subscriber process and a querier reach it only through the router (a Python session in
router mode in its own process, ``router.py``)."""

from __future__ import annotations

import time
from pathlib import Path

import pyarrow.parquet as pq  # type: ignore[import-untyped]
import pytest

from tests.service.conftest import (
    TRAINS_OUT_S,
    Router,
    Server,
    client,
    get,
    read_messages,
    start_server,
    start_subscriber,
    wait_sim_time,
    wait_state,
)

pytestmark = [pytest.mark.service, pytest.mark.sumo]


def test_steps_and_queries_through_a_router(
    servers: list[Server], router: Router, tmp_path: Path, cache: Path
) -> None:
    run = "via"
    srv = start_server(tmp_path, run, "--until", "08:05", "--paused", "--realtime", "150",
                       "--linger", "4", cache=cache, connect=router.endpoint)  # fmt: skip
    servers.append(srv)
    assert srv.endpoint == router.endpoint
    with client(router.endpoint) as s:
        # this client's one link is to the router, not to the service
        assert [str(z) for z in s.info.routers_zid()] == [router.zid]
        assert list(s.info.peers_zid()) == []
        wait_state(s, run)
        sub = start_subscriber(router.endpoint, run, tmp_path / "sub.jsonl")
        ok, body = get(s, f"netsim/{run}/control", {"command": "resume"})
        assert ok and body["accepted"], body
        wait_sim_time(s, run, TRAINS_OUT_S)
        ok, st = get(s, f"netsim/{run}/state")
        assert ok and st["trains"]["train_id"], st
        ok, v = get(s, f"netsim/{run}/voltage?track=1;chainage_m=5000")
        assert ok and 2000.0 < v["voltage_v"] <= 3900.0, v
        ok, bad = get(s, f"netsim/{run}/voltage?track=9;chainage_m=5000")
        assert not ok and "unknown track" in bad["error"]
        end = time.monotonic() + 30.0
        while time.monotonic() < end:  # the summary, once the run has ended (lingering)
            ok, summary = get(s, f"netsim/{run}/summary")
            if ok:
                break
            time.sleep(0.2)
        assert ok and summary["outcome"]["status"] == "finished", summary
        assert sub.wait(timeout=30) == 0
    assert srv.wait(timeout=30) == 0
    msgs = read_messages(tmp_path / "sub.jsonl")
    assert [m["step"] for m in msgs] == list(range(len(msgs)))  # every step, in order
    times = sorted(set(pq.read_table(srv.out / "trains.parquet").column("time_s").to_pylist()))
    assert [m["time_s"] for m in msgs] == times  # the steps the run recorded
