"""The line process: ``netsim serve``'s Zenoh session, in a process of its own.

The engine's process simulates; this one holds the Zenoh session and the run's
``LineSide`` (:mod:`netsim.service.line`): the published keys, the queryables, the
liveliness token, the control messages' intake. Each step the engine's process writes the
step's record and the last solve's voltages into a pipe, as raw arrays (one ``writev`` a
step, :mod:`netsim.service.wire`); this process turns them into JSON and Arrow, puts
them, and answers the queries from them as they come. The engine's thread therefore pays
neither the encoding nor Zenoh's puts, and a query never waits for the engine's step, nor
takes the engine's interpreter lock (docs/performance.md, "Live service", session 19).

A control message goes the other way: its form is checked here, then it crosses to the
engine's process, which applies it between two steps and sends back the answer that this
process replies with. A full pipe holds the engine up (congestion control BLOCK, end to
end: a slow subscriber slows the run down, it loses no step).

``LineProcess`` is the engine's handle: the methods of ``LineSide`` the service calls,
sent over the pipe. The process ends when the handle closes, or when the engine's process
is gone (the pipe's end); it ignores SIGINT and SIGTERM (a Ctrl-C reaches the whole
process group: the engine's process ends the run, writes its results, then closes the
line). Should it end during
the run, the run ends there ("failed", ``LineGone``), its results written.

    python -m netsim.service.line_process READ_FD WRITE_FD   (started by ``LineProcess``)
"""

from __future__ import annotations

import contextlib
import itertools
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from netsim.engine.profile import LineGeometry
from netsim.engine.record import StepRecord
from netsim.errors import InputError, NetsimError
from netsim.service.bus import JSON, Request
from netsim.service.control import Command
from netsim.service.line import SWITCH_INTERVAL_S, Forward, LineSide, SolveArrays
from netsim.service.publisher import published
from netsim.service.state import LineInfo
from netsim.service.wire import (
    FrameReader,
    FrameWriter,
    Kind,
    pack_step,
    pack_voltage,
    pickled,
    unpack_step,
    unpack_voltage,
)
from netsim.service.zenoh_bus import SessionOptions, ZenohBus

__all__ = ["LineProcess", "main"]

#: flat out, the steps go to the line process in batches: when this long has passed since
#: the last send (s), or when this much waits (B). A write to the pipe wakes the line
#: process, 20-30 us of the engine's thread each time; a subscriber sees the steps up to
#: this much later, every one of them (docs/performance.md, "Live service", session 19)
FLUSH_PERIOD_S = 0.005
FLUSH_BYTES = 1 << 16
#: after the run, how long a send waits for the pipe to take it (s)
END_WRITE_S = 2.0
#: how long closing waits for the line process to end before it is killed
CLOSE_TIMEOUT_S = 5.0


class LineGone(NetsimError):
    """The line process ended while the run still needed it."""


class LineProcess:
    """The engine's handle on a line process (see the module docstring): opening it
    starts the process and opens its Zenoh session (``InputError`` naming the option if
    the session cannot open)."""

    def __init__(self, session: SessionOptions) -> None:
        to_r, to_w = os.pipe()  # engine -> line
        from_r, from_w = os.pipe()  # line -> engine
        cmd = [sys.executable, "-m", "netsim.service.line_process", str(to_r), str(from_w)]
        self.proc = subprocess.Popen(cmd, pass_fds=(to_r, from_w), stdin=subprocess.DEVNULL)
        os.close(to_r)
        os.close(from_w)
        self._w, self._r = to_w, from_r
        self._writer = FrameWriter(to_w)
        self._reader = FrameReader(from_r)
        self._lock = threading.Lock()  # the engine's thread and the reader's both write
        self._out = bytearray()  # frames not sent yet
        self._voltage: tuple[float, SolveArrays | None] | None = None  # the latest, not sent
        self._flushed = time.perf_counter()
        self._steps, self._every = 0, 1
        self._thread: threading.Thread | None = None
        self._closed = False
        self._gone = False  # the line process ended under the run
        self._send(pickled(Kind.OPEN, session))
        kind, payload = self._first_frame()
        if kind == Kind.FAILED:
            self._end()
            raise InputError(pickle.loads(payload))
        if kind != Kind.READY:
            self._end()
            raise LineGone("the line process did not start (see the messages above)")

    def _first_frame(self) -> tuple[int, bytes]:
        """The line process's first answer (-1: it ended without one). Opening the
        session takes as long as Zenoh takes, as it did in the engine's process."""
        while (f := self._reader.pop()) is None:
            if not self._reader.read():
                return -1, b""
        return f

    # ---- what the service calls (``LineSide``'s methods) ----------------------------
    def start(
        self, run_id: str, info: LineInfo, *, every: int, history_steps: int, forward: Forward
    ) -> None:
        self._every = every
        self._send(pickled(Kind.START, (run_id, info, every, history_steps)))
        self._thread = threading.Thread(
            target=self._controls, args=(forward,), name="netsim-line-controls", daemon=True
        )
        self._thread.start()

    @property
    def steps(self) -> int:
        return self._steps

    def step(self, r: StepRecord) -> None:
        pack_step(self._out, r)  # sent by a ``serve`` (or anything sent after it)
        self._steps += 1

    def due(self) -> bool:
        return published(self._steps, self._every)

    def geometry(self, geometry: LineGeometry) -> None:
        self._call("geometry", geometry)

    def voltage(self, time_s: float, solve: SolveArrays | None) -> None:
        """Kept, and sent with the next send: only the latest matters (the ``voltage``
        query's), and a solve's arrays do not change after it."""
        self._voltage = (time_s, solve)

    def energy(self, body: dict[str, Any] | None, *, publish: bool) -> None:
        self._call("energy", body, publish=publish)

    def status(self, body: dict[str, Any]) -> None:
        self._call("status", body)

    def event(self, entry: dict[str, Any]) -> None:
        self._call("event", entry)

    def serve(self, flat_out: bool) -> None:
        """Between two steps: send the steps recorded since the last send if the run is
        not flat out, or ``FLUSH_PERIOD_S`` has passed since, or they fill
        ``FLUSH_BYTES`` (the line process answers the queries itself)."""
        if (
            not flat_out
            or len(self._out) >= FLUSH_BYTES
            or time.perf_counter() - self._flushed >= FLUSH_PERIOD_S
        ):
            self._send(b"", between_steps=True)

    def ended(self, summary: dict[str, Any]) -> None:
        """The run's end: from now on a send waits at most ``END_WRITE_S`` for the pipe
        (the results are written; a line process that stopped reading must not hold the
        service's end), then the line process counts as gone."""
        self._writer.limit(END_WRITE_S)
        self._call("ended", summary)

    def close(self) -> None:
        """Send what is left, end the line process (it closes its session) and wait for
        it; a line process that does not end within ``CLOSE_TIMEOUT_S`` is killed. A
        line process that has stopped reading holds the end at most ``END_WRITE_S`` a
        send (``ended``)."""
        if self._closed:
            return
        with contextlib.suppress(OSError):
            self._writer.limit(END_WRITE_S)  # (already, after ``ended``)
            self._send(pickled(Kind.CLOSE, None))
        self._end()

    # ---- the pipe ------------------------------------------------------------------
    def _call(self, name: str, *args: Any, **kwargs: Any) -> None:
        """Sent now, after the steps before it (a status, the energy: a few a second)."""
        self._send(pickled(Kind.CALL, (name, args, kwargs)))

    def _send(self, frame: bytes, *, between_steps: bool = False) -> None:
        """Send the frames not sent yet, then ``frame``. If the line process has ended,
        nothing is sent, and ``between_steps`` raises ``LineGone`` (the run ends, its
        results written; the end's own sends then go nowhere quietly)."""
        with self._lock:
            if not self._gone:
                data, self._out = self._out, bytearray()
                if self._voltage is not None:
                    pack_voltage(data, *self._voltage)
                    self._voltage = None
                data += frame
                self._flushed = time.perf_counter()
                try:
                    self._writer.write(data)
                except (BrokenPipeError, TimeoutError):
                    self._gone = True
            if self._gone and between_steps:
                raise LineGone(
                    "the line process (the Zenoh session) ended during the run; its "
                    "messages are above"
                )

    def _reply(self, ident: int, ok: bool, body: bytes) -> None:
        self._send(pickled(Kind.REPLY, (ident, ok, body)))

    def _controls(self, forward: Forward) -> None:
        """The reader thread: each control message, as a request the service answers."""
        try:
            while self._reader.read():
                for kind, payload in self._reader.frames():
                    if kind == Kind.CONTROL:
                        ident, cmd = pickle.loads(payload)
                        forward(cmd, _remote_request(self, ident))
        except OSError:
            pass  # the pipe closed under it: the end

    def _end(self) -> None:
        self._closed = True
        with contextlib.suppress(OSError):
            os.close(self._w)  # the line process's cue, if CLOSE did not reach it
        try:
            self.proc.wait(timeout=CLOSE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self._thread is not None:
            self._thread.join(timeout=CLOSE_TIMEOUT_S)
        with contextlib.suppress(OSError):
            os.close(self._r)


def _remote_request(line: LineProcess, ident: int) -> Request:
    """A request answered across the pipe (the line process replies to the client)."""

    def ok(body: bytes, encoding: str) -> None:
        line._reply(ident, True, body)

    def err(body: bytes) -> None:
        line._reply(ident, False, body)

    return Request("control", {}, None, ok, err)


# ---- the line process ------------------------------------------------------------------
def main(argv: list[str]) -> int:
    # the engine's process ends the line (a Ctrl-C reaches the whole process group, a
    # service manager's SIGTERM may too): it closes the pipe, or sends CLOSE
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    reader, writer = FrameReader(int(argv[1])), FrameWriter(int(argv[2]))
    lock = threading.Lock()

    def send(frame: bytes) -> None:
        with lock:
            writer.write(frame)

    opened = _open(reader, send)
    if opened is None:
        return 0
    line = LineSide(opened, switch_interval_s=SWITCH_INTERVAL_S)
    pending: dict[int, Request] = {}
    ids = itertools.count()

    def forward(cmd: Command, req: Request) -> None:  # in Zenoh's thread
        ident = next(ids)
        pending[ident] = req
        send(pickled(Kind.CONTROL, (ident, cmd)))

    handlers: dict[int, Callable[[bytes], bool]] = {
        Kind.START: lambda p: _start(line, p, forward),
        Kind.STEP: lambda p: _do(line.step, unpack_step(p)),
        Kind.VOLTAGE: lambda p: _do(line.voltage, *unpack_voltage(p)),
        Kind.CALL: lambda p: _call(line, p),
        Kind.REPLY: lambda p: _answer(pending, p),
        Kind.CLOSE: lambda p: False,
    }
    try:
        running = True
        while running and reader.read():
            for kind, payload in reader.frames():
                running = handlers[kind](payload)
                if not running:
                    break
            opened.flush()  # the batch's puts, back to back
    finally:
        for req in pending.values():
            req.error("the service ended before it could apply this message")
        line.close()
    return 0


def _open(reader: FrameReader, send: Callable[[bytes], None]) -> ZenohBus | None:
    """The session of the ``OPEN`` frame; None (``FAILED`` sent) if it cannot open."""
    while (got := reader.pop()) is None:
        if not reader.read():
            return None
    options: SessionOptions = pickle.loads(got[1])
    try:
        bus = ZenohBus.open(options, callbacks=True, defer_puts=True)
    except InputError as exc:
        send(pickled(Kind.FAILED, exc.problems))
        return None
    send(pickled(Kind.READY, None))
    return bus


def _do(fn: Callable[..., None], *args: Any) -> bool:
    fn(*args)
    return True


def _start(line: LineSide, payload: bytes, forward: Forward) -> bool:
    run_id, info, every, history = pickle.loads(payload)
    line.start(run_id, info, every=every, history_steps=history, forward=forward)
    return True


def _call(line: LineSide, payload: bytes) -> bool:
    name, args, kwargs = pickle.loads(payload)
    getattr(line, name)(*args, **kwargs)
    return True


def _answer(pending: dict[int, Request], payload: bytes) -> bool:
    ident, ok, body = pickle.loads(payload)
    req = pending.pop(ident, None)
    if req is not None:
        if ok:
            req.reply(body, JSON)
        else:
            req.error_body(body)
    return True


if __name__ == "__main__":
    code = main(sys.argv)
    # the session is closed: skip the interpreter's teardown (Zenoh's runtime and the
    # modules' finalisers took 0.2-0.3 s of every ``netsim serve``'s end)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
