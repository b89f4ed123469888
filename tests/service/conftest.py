"""Real Zenoh sessions across processes on loopback: a ``netsim serve`` process, client
sessions in the test process and subscriber processes (``subscriber.py``)."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import zenoh

from netsim.service.zenoh_bus import client_config

REPO = Path(__file__).resolve().parents[2]
TINY = REPO / "timetables" / "tiny.yaml"
HERE = Path(__file__).resolve().parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def env() -> dict[str, str]:
    e = dict(os.environ)
    e["PYTHONPATH"] = str(REPO) + os.pathsep + e.get("PYTHONPATH", "")
    return e


@dataclass
class Server:
    proc: subprocess.Popen[str]
    endpoint: str
    run: str
    out: Path

    def wait(self, timeout: float = 90.0) -> int:
        return self.proc.wait(timeout=timeout)


def start_server(
    tmp: Path,
    run: str,
    *args: str,
    cache: Path,
    connect: str | None = None,
    cwd: Path | None = None,
) -> Server:
    """``netsim serve`` on tiny.yaml: listening on a free loopback port, or with
    ``connect`` joining that router instead and listening on nothing (``endpoint`` is
    then the router's: clients can reach the service only through it)."""
    endpoint = connect or f"tcp/127.0.0.1:{free_port()}"
    out = tmp / run
    where = ["--connect", connect] if connect else ["--listen", endpoint]
    cmd = [sys.executable, "-m", "netsim", "serve", str(TINY), "--quiet", "--out", str(out),
           *where, "--run-id", run, *args]  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    with (tmp / f"{run}.log").open("w") as log:
        proc = subprocess.Popen(
            cmd, env={**env(), "NETSIM_CACHE": str(cache)}, stdout=log, stderr=log, text=True,
            cwd=cwd,
        )  # fmt: skip
    return Server(proc, endpoint, run, out)


@dataclass
class Router:
    proc: subprocess.Popen[str]
    endpoint: str
    zid: str


@pytest.fixture
def router() -> Iterator[Router]:
    """A Zenoh router in its own process (``router.py``) on a free loopback port."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "router.py"), endpoint],
        env=env(), stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    zid = proc.stdout.readline().strip()  # printed once it listens
    try:
        assert zid, "the router did not start"
        yield Router(proc, endpoint, zid)
    finally:
        proc.stdin.close()  # type: ignore[union-attr]  # the router's cue to end
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
        proc.stdout.close()


@pytest.fixture(scope="session")
def cache() -> Path:
    """The SUMO network cache of the developer's runs (netconvert once, not per test)."""
    base = os.environ.get("NETSIM_CACHE") or str(Path.home() / ".cache" / "netsim")
    return Path(base)


@pytest.fixture
def servers() -> Iterator[list[Server]]:
    """Started servers, killed at the end if a test left one running."""
    started: list[Server] = []
    yield started
    for s in started:
        if s.proc.poll() is None:
            s.proc.kill()
            s.proc.wait()


def client(
    endpoint: str, *, user: str | None = None, password: str = "", timeout_ms: int = 20000
) -> zenoh.Session:
    """A client session; ``user``: logged in with Zenoh's user/password authentication."""
    conf = client_config(endpoint, timeout_ms=timeout_ms)
    if user is not None:
        conf.insert_json5("transport/auth/usrpwd", json.dumps({"user": user, "password": password}))
    return zenoh.open(conf)


def replies(session: zenoh.Session, selector: str, payload: Any = None) -> list[Any]:
    """Every reply to one query (a query that access control drops gets none)."""
    body = None if payload is None else json.dumps(payload).encode()
    return list(session.get(selector, payload=body, timeout=5.0))


def get(session: zenoh.Session, selector: str, payload: Any = None) -> tuple[bool, Any]:
    """One query: (ok, decoded JSON body)."""
    body = None if payload is None else (
        payload if isinstance(payload, bytes) else json.dumps(payload).encode()
    )  # fmt: skip
    replies = list(session.get(selector, payload=body, timeout=5.0))
    assert len(replies) == 1, f"{selector}: {len(replies)} replies"
    r = replies[0]
    if r.ok is not None:
        return True, json.loads(r.ok.payload.to_bytes())
    return False, json.loads(r.err.payload.to_bytes())


def wait_state(session: zenoh.Session, run: str, timeout: float = 60.0) -> None:
    """Until the service answers (it has opened its session and compiled the run)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if list(session.get(f"netsim/{run}/state", timeout=1.0)):
            return
        time.sleep(0.1)
    raise AssertionError("the service did not come up")


#: tiny.yaml: both trains are out by 08:02:30 (they depart at 08:01 and 08:02)
TRAINS_OUT_S = 8 * 3600 + 150.0


def wait_sim_time(session: zenoh.Session, run: str, time_s: float, timeout: float = 90.0) -> None:
    """Until the run's latest step is at ``time_s`` or later. A fixed sleep is not enough:
    on a fresh checkout the first steps wait for numba to compile the kernels."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        ok, body = get(session, f"netsim/{run}/state")
        if ok and body["time_s"] >= time_s:
            return
        time.sleep(0.1)
    raise AssertionError(f"the run {run!r} did not reach {time_s} s simulated in {timeout} s")


def start_subscriber(endpoint: str, run: str, out: Path, *flags: str) -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "subscriber.py"), endpoint, run, str(out), *flags],
        env=env(), stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline().strip()
    proc.stdout.close()
    assert line == "ready"
    return proc


def read_messages(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines() if line]
