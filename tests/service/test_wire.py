"""The pipe between the engine's process and the line process: a record and a solve's
voltages arrive as they were sent, frames survive any split of the bytes, a write an
exception stops midway is finished by the next one, and a line process that dies ends
the run's stepping with ``LineGone`` (a real process with a real Zenoh session)."""

from __future__ import annotations

import os
import threading
import time
from typing import Any

import numpy as np
import pytest

from netsim.engine.record import TRAIN_COLUMNS, StepRecord
from netsim.service import wire
from netsim.service.wire import FrameReader, FrameWriter, Kind, frame

_RNG = np.random.default_rng(7)


def _record(*, profile: bool, storage: int) -> StepRecord:
    m, ns = 3, 2
    block = _RNG.normal(size=(len(TRAIN_COLUMNS), m))
    block[2, 1] = np.nan  # a value that does not exist travels as NaN
    r = StepRecord(
        time_s=29_000.5, step_s=0.5, slot=np.array([0, 4, 9]), track=np.array([1, 0, 1]),
        train_values=block, substation_voltage_v=np.array([np.nan, 812.25]),
        substation_current_a=np.array([0.0, -3.5]), substation_power_w=np.array([0.0, 1e6]),
        storage_power_w=_RNG.normal(size=storage), storage_soc=_RNG.uniform(size=storage),
        status="voltage_collapse", load_factor=0.875,
    )  # fmt: skip
    if profile:
        r.profile_chainage_m = np.linspace(0.0, 5000.0, 11)
        r.profile_voltage_v = _RNG.normal(750.0, 10.0, size=(2, 11))
    assert r.substation_voltage_v.size == ns
    return r


def _frames(data: bytes) -> list[tuple[int, bytes]]:
    reader = FrameReader(-1)
    reader.buf += data
    return list(reader.frames())


@pytest.mark.parametrize(("profile", "storage"), [(False, 0), (True, 2)])
def test_a_record_arrives_as_sent(profile: bool, storage: int) -> None:
    r = _record(profile=profile, storage=storage)
    buf = bytearray()
    wire.pack_step(buf, r)
    [(kind, payload)] = _frames(bytes(buf))
    assert kind == Kind.STEP
    got = wire.unpack_step(payload)
    for name in r.__slots__:
        want, have = getattr(r, name), getattr(got, name)
        if isinstance(want, np.ndarray):
            np.testing.assert_array_equal(have, want, err_msg=name)  # NaN where NaN
            assert have.dtype == want.dtype, name
        else:
            assert have == want, name


def test_the_voltages_arrive_as_sent_and_none_as_none() -> None:
    vf = _RNG.normal(size=40)
    cond, chain, volt = np.array([0, 1]), np.array([120.0, 4300.5]), np.array([701.0, 699.0])
    buf = bytearray()
    wire.pack_voltage(buf, 100.0, (vf, cond, chain, volt))
    wire.pack_voltage(buf, 101.0, None)
    (k1, p1), (k2, p2) = _frames(bytes(buf))
    assert k1 == k2 == Kind.VOLTAGE
    t, solve = wire.unpack_voltage(p1)
    assert t == 100.0 and solve is not None
    for a, b in zip(solve, (vf, cond, chain, volt), strict=True):
        np.testing.assert_array_equal(a, b)
    assert wire.unpack_voltage(p2) == (101.0, None)


def test_frames_survive_any_split_of_the_bytes() -> None:
    sent = [(Kind.CALL, b"x" * n) for n in (0, 1, 5, 300)] + [(Kind.REPLY, b"\x00\x05end")]
    data = b"".join(frame(k, p) for k, p in sent)
    for cut in range(1, 12):  # fed `cut` bytes at a time
        reader = FrameReader(-1)
        got = []
        for at in range(0, len(data), cut):
            reader.buf += data[at : at + cut]
            got += list(reader.frames())
        assert got == sent, cut
        assert not reader.buf


def _drain(fd: int, out: bytearray) -> None:
    while chunk := os.read(fd, 1 << 16):
        out += chunk


def test_a_write_an_exception_stops_is_finished_by_the_next(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    r, w = os.pipe()
    got = bytearray()
    reader = threading.Thread(target=_drain, args=(r, got))
    reader.start()
    writer = FrameWriter(w)
    first, second = frame(Kind.CALL, b"a" * 200_000), frame(Kind.CALL, b"b" * 10)
    real_write = os.write
    calls = 0

    def interrupted(fd: int, data: Any) -> int:
        nonlocal calls
        calls += 1
        if calls == 2:  # a signal's exception after the first partial write
            raise KeyboardInterrupt
        return real_write(fd, memoryview(data)[:1000])

    monkeypatch.setattr(wire.os, "write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        writer.write(first)
    monkeypatch.setattr(wire.os, "write", real_write)
    writer.write(second)
    os.close(w)
    reader.join(timeout=10)
    os.close(r)
    assert _frames(bytes(got)) == [(Kind.CALL, b"a" * 200_000), (Kind.CALL, b"b" * 10)]


@pytest.mark.service
def test_a_line_process_that_dies_ends_the_stepping(tmp_path: Any) -> None:
    from netsim.service.line_process import LineGone, LineProcess
    from netsim.service.zenoh_bus import SessionOptions
    from tests.service.conftest import free_port

    line = LineProcess(SessionOptions(listen=(f"tcp/127.0.0.1:{free_port()}",)))
    line.proc.kill()
    line.proc.wait(timeout=10)
    line.step(_record(profile=False, storage=0))
    with pytest.raises(LineGone, match="line process"):
        line.serve(False)
    line.ended({"done": True})  # the end's sends go nowhere, quietly
    line.close()
    assert line.proc.returncode is not None


@pytest.mark.service
def test_flat_out_the_steps_go_in_batches_paced_at_once() -> None:
    """Flat out a step waits for the next send (at most ``FLUSH_PERIOD_S`` later); paced
    or paused (``serve(False)``) it goes at once; a status goes at once with the steps
    before it."""
    from netsim.service.line_process import FLUSH_PERIOD_S, LineProcess
    from netsim.service.state import LineInfo
    from netsim.service.zenoh_bus import SessionOptions
    from tests.service.conftest import free_port

    line = LineProcess(SessionOptions(listen=(f"tcp/127.0.0.1:{free_port()}",)))
    try:
        info = LineInfo(tuple(f"T{k}" for k in range(10)), ("1", "2"), ("A", "B"), (), 5e3, 0.0)
        line.start("w", info, every=1, history_steps=10, forward=lambda cmd, req: None)
        r = _record(profile=False, storage=0)
        line.serve(False)  # sent: nothing waits
        line.step(r)
        line.serve(True)
        assert line._out, "flat out, a step just after a send waits"
        time.sleep(FLUSH_PERIOD_S)
        line.serve(True)
        assert not line._out, "flat out, a step goes once the period has passed"
        line.step(r)
        line.serve(False)
        assert not line._out, "paced or paused, a step goes at once"
        line.step(r)
        line.status({"state": "paused"})
        assert not line._out, "a status goes at once, with the steps before it"
        time.sleep(0.2)
        assert line.proc.poll() is None, "the line process took every frame"
    finally:
        line.close()


@pytest.mark.service
def test_closing_does_not_wait_for_a_line_process_that_stopped_reading(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A line process that reads no more (stopped here) holds the run's end at most
    ``END_WRITE_S`` a send, then counts as gone, and is killed after the close's
    timeout: neither the last sends nor the close block on the full pipe."""
    import signal

    from netsim.service import line_process
    from netsim.service.line_process import LineProcess
    from netsim.service.zenoh_bus import SessionOptions
    from tests.service.conftest import free_port

    line = LineProcess(SessionOptions(listen=(f"tcp/127.0.0.1:{free_port()}",)))
    os.kill(line.proc.pid, signal.SIGSTOP)
    r = _record(profile=True, storage=2)
    for _ in range(200):  # more than the pipe holds: the close's send cannot go at once
        wire.pack_step(line._out, r)
    monkeypatch.setattr(line_process, "CLOSE_TIMEOUT_S", 1.0)
    monkeypatch.setattr(line_process, "END_WRITE_S", 0.5)

    def end() -> None:
        line.ended({"steps": 200})  # the summary: waits 0.5 s, then the line is gone
        line.status({"state": "finished"})  # goes nowhere, at once
        line.close()

    closing = threading.Thread(target=end, daemon=True)
    closing.start()
    closing.join(timeout=10.0)
    if closing.is_alive():  # the failure this test is for: end the stopped process
        line.proc.kill()
    assert not closing.is_alive(), "the end waited on the full pipe"
    assert line._gone and line.proc.returncode is not None  # given up, killed
