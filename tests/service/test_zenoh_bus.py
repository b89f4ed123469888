"""Who answers a query on the Zenoh bus: the pump thread while the engine's thread does
not serve, the engine's thread between its steps while it runs flat out, and the pump
again when a step is long. Real Zenoh sessions over loopback TCP (the service's and a
client's), in this process."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
import zenoh

from netsim.service import zenoh_bus
from netsim.service.bus import Handler, Request
from netsim.service.zenoh_bus import PUMP_BACKUP_S, SessionOptions, ZenohBus
from tests.service.conftest import client, free_port, get, replies

pytestmark = pytest.mark.service

KEY = "netsim/bus/q"


@pytest.fixture
def bus_and_answers() -> Iterator[tuple[ZenohBus, str, list[str]]]:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    bus = ZenohBus.open(SessionOptions(listen=(endpoint,)))
    answered_in: list[str] = []

    def handler(req: Request) -> None:
        answered_in.append(threading.current_thread().name)
        req.reply(b'{"ok": true}')

    bus.queryable(KEY, handler)
    try:
        yield bus, endpoint, answered_in
    finally:
        bus.close()


def _ask_in_background(endpoint: str, n: int, out: list[tuple[bool, float]]) -> threading.Thread:
    def ask() -> None:
        with client(endpoint) as s:
            get(s, KEY)  # the route is up
            for _ in range(n):
                t0 = time.perf_counter()
                ok, _body = get(s, KEY)
                out.append((ok, time.perf_counter() - t0))

    t = threading.Thread(target=ask)
    t.start()
    return t


def test_the_pump_answers_while_no_one_else_serves(
    bus_and_answers: tuple[ZenohBus, str, list[str]],
) -> None:
    _bus, endpoint, answered_in = bus_and_answers
    with client(endpoint) as s:
        for _ in range(5):
            assert get(s, KEY) == (True, {"ok": True})
    assert answered_in == ["netsim-queries"] * 5


def test_the_caller_answers_between_its_steps_and_the_pump_during_a_long_one(
    bus_and_answers: tuple[ZenohBus, str, list[str]],
) -> None:
    bus, endpoint, answered_in = bus_and_answers
    bus.serve_in_caller(True)
    got: list[tuple[bool, float]] = []
    asker = _ask_in_background(endpoint, 40, got)
    while asker.is_alive() and len(got) < 20:  # short steps: serve every 0.2 ms
        bus.serve()
        time.sleep(0.0002)
    first = len(answered_in)
    mine = answered_in[1:first].count("MainThread")  # [0]: the route's first query
    # a scheduling hiccup longer than the pump's look can let it take one now and then
    assert mine >= 0.75 * (first - 1), answered_in
    time.sleep(0.5)  # a long step: this thread does not serve
    asker.join(timeout=20)
    assert not asker.is_alive() and len(got) == 40 and all(ok for ok, _ in got)
    late = answered_in[first:]
    assert late.count("netsim-queries") >= 0.75 * len(late), answered_in
    # during the long step each query waited for the pump's look, not for the step's end
    waits = sorted(dt for _, dt in got[20:])
    assert waits[len(waits) // 2] < 0.1 + 10 * PUMP_BACKUP_S, waits


def test_the_pump_outlives_a_failed_answer(
    bus_and_answers: tuple[ZenohBus, str, list[str]],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _bus, endpoint, _ = bus_and_answers
    real = zenoh_bus._answer
    calls: list[int] = []

    def flaky(q: zenoh.Query, handler: Handler) -> None:
        calls.append(1)
        if len(calls) == 1:
            q.drop()  # type: ignore[no-untyped-call]  # the client gets no reply, at once
            raise RuntimeError("boom")
        real(q, handler)

    monkeypatch.setattr(zenoh_bus, "_answer", flaky)
    with client(endpoint) as s:
        assert replies(s, KEY) == []
        assert get(s, KEY) == (True, {"ok": True})
    assert "answering a query failed: RuntimeError: boom" in capsys.readouterr().err


def test_close_stops_the_pump(bus_and_answers: tuple[ZenohBus, str, list[str]]) -> None:
    bus, _endpoint, _ = bus_and_answers
    assert any(t.name == "netsim-queries" for t in threading.enumerate())
    bus.close()
    assert not any(t.name == "netsim-queries" for t in threading.enumerate())


def test_the_pump_looks_seldom_only_while_the_engine_serves_and_no_query_comes() -> None:
    period = zenoh_bus.pump_period_s
    quiet = zenoh_bus.QUIET_S
    assert period(caller=False, since_query_s=1e9) == zenoh_bus.PUMP_PERIOD_S
    assert period(caller=True, since_query_s=0.0) == PUMP_BACKUP_S
    assert period(caller=True, since_query_s=0.99 * quiet) == PUMP_BACKUP_S
    assert period(caller=True, since_query_s=quiet) == zenoh_bus.PUMP_QUIET_S
    assert period(caller=True, since_query_s=float("inf")) == zenoh_bus.PUMP_QUIET_S
    assert PUMP_BACKUP_S < zenoh_bus.PUMP_QUIET_S <= 0.005  # within the query p99 target
