"""``Bus`` over a Zenoh session, and the session's safe configuration.

Defaults (../shared/notes/zenoh-rerun.md): peer mode listening on
``tcp/127.0.0.1:7447`` only, multicast scouting off — never Zenoh's default, which
listens on every interface and scouts by UDP multicast. ``--config FILE`` starts from a
Zenoh configuration file instead (TLS, authentication, access control come from Zenoh
itself); ``--listen`` / ``--connect`` then override its endpoints. State is published
with congestion control BLOCK: a subscriber sees every step, and a slow one slows the
simulation down rather than losing messages (docs/service.md).

Queries wait in a channel per queryable, not in a callback: a callback runs in Zenoh's
thread and takes the GIL from the engine's thread twice per query (entering it, and
again after the reply is sent), each time after CPython's switch interval; that, not
Zenoh, was most of a query's 1-2 ms median and its 5-18 ms p99 while the run went flat
out (docs/performance.md, "Live service"). The caller of ``serve`` answers them: the
engine's thread between two steps while it runs flat out (``serve_in_caller(True)``),
and a pump thread looks every ``PUMP_BACKUP_S`` and answers only when the engine has
not served since its last look (a long step); when no query has come for ``QUIET_S``, it
looks only every ``PUMP_QUIET_S`` (each look takes the GIL from the engine's thread);
otherwise the pump thread alone, every ``PUMP_PERIOD_S`` (setup, pauses, pacing, the
linger after the end).

That is for a bus in the engine's process. The line process of ``netsim serve``
(:mod:`netsim.service.line_process`) simulates nothing: its main thread waits on the
engine's pipe most of the time, so there a bus with ``callbacks=True`` answers each query
in Zenoh's thread as it comes (no channel, no pump). It also holds its puts
(``defer_puts=True``) while it turns a batch of steps from the pipe into payloads, then
makes them back to back (``flush``): a put while Zenoh's transmit thread sleeps wakes
it, 15 us a put when each came alone, and puts in a row share its batches.
"""

from __future__ import annotations

import contextlib
import json
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import zenoh

from netsim.errors import InputError
from netsim.service.bus import Handler, Publisher, Request, answer

__all__ = ["DEFAULT_ENDPOINT", "SessionOptions", "ZenohBus", "client_config", "session_config"]

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
#: queries a queryable's channel holds; a full one holds up the session's inbound traffic
#: until drained (each client waits for its reply, so this is a bound on waiting clients)
QUERY_CHANNEL = 1024
#: how often the pump thread looks for queries (s): while the engine's thread does not,
#: and while it does (for the queries that come during a long step: a metro step takes
#: 1 ms at the median, more than 4 ms in 9 % of steps: storage, the active-set path).
#: Answered in the pump thread a query costs 0.5-0.7 ms more than in the engine's (the
#: GIL goes back and forth while it replies), so the pump leaves the engine its turn.
PUMP_PERIOD_S = 0.0005
PUMP_BACKUP_S = 0.001
#: while the engine's thread serves and no query has been answered for ``QUIET_S``, the
#: pump looks this seldom: every look takes the GIL from the engine's thread, 10-25 us of
#: its time a look with a Python workload (docs/performance.md, session 12; on the metro's
#: published run the difference was within the machine's noise). The first query after a
#: quiet spell that comes during a long step waits up to this long for the pump
PUMP_QUIET_S = 0.003
QUIET_S = 0.5


def pump_period_s(*, caller: bool, since_query_s: float) -> float:
    """How long the pump sleeps before its next look: ``caller`` while the engine's
    thread serves between its steps; ``since_query_s`` since a query was last answered."""
    if not caller:
        return PUMP_PERIOD_S
    return PUMP_BACKUP_S if since_query_s < QUIET_S else PUMP_QUIET_S


@dataclass(frozen=True)
class SessionOptions:
    config_file: Path | None = None
    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    mode: str = "peer"


def session_config(opts: SessionOptions) -> zenoh.Config:
    """The service's session configuration (see the module docstring)."""
    if opts.config_file is not None:
        try:
            conf = zenoh.Config.from_file(str(opts.config_file))
        except Exception as exc:  # zenoh raises its own ZError with the parser's message
            raise InputError.single(str(opts.config_file), "--config", str(exc)) from None
    else:
        conf = zenoh.Config()
        conf.insert_json5("mode", json.dumps(opts.mode))
        conf.insert_json5("scouting/multicast/enabled", "false")
        if not opts.connect:
            conf.insert_json5("listen/endpoints", json.dumps([DEFAULT_ENDPOINT]))
    if opts.listen:
        conf.insert_json5("listen/endpoints", json.dumps(list(opts.listen)))
    if opts.connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(opts.connect)))
    return conf


def client_config(
    connect: str = DEFAULT_ENDPOINT, *, timeout_ms: int = 5000, config_file: Path | None = None
) -> zenoh.Config:
    """A client session to the service (or a router): no listener, no scouting; waits up
    to ``timeout_ms`` for the service to appear (-1: for ever). ``config_file``: a Zenoh
    configuration to start from (a login, TLS: ``InputError`` naming ``--config`` if it
    does not load); mode, endpoint and scouting are set over it."""
    if config_file is None:
        conf = zenoh.Config()
    else:
        try:
            conf = zenoh.Config.from_file(str(config_file))
        except Exception as exc:  # zenoh raises its own ZError with the parser's message
            raise InputError.single(str(config_file), "--config", str(exc)) from None
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([connect]))
    conf.insert_json5("connect/timeout_ms", str(timeout_ms))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


class _Publisher:
    def __init__(self, pub: Any, deferred: list[tuple[Any, bytes]] | None) -> None:
        self.pub = pub
        self._deferred = deferred

    def put(self, payload: bytes) -> None:
        if self._deferred is None:
            self.pub.put(payload)
        else:
            self._deferred.append((self.pub, payload))


class ZenohBus:
    """``Bus`` over one Zenoh session; ``close()`` undeclares everything and closes it
    (a process with callbacks declared and the session open does not exit)."""

    def __init__(
        self, session: zenoh.Session, *, callbacks: bool = False, defer_puts: bool = False
    ) -> None:
        self.session = session
        self._callbacks = callbacks  # answer in Zenoh's thread (see the module docstring)
        # puts held until ``flush``, then made back to back (``defer_puts``)
        self._deferred: list[tuple[Any, bytes]] | None = [] if defer_puts else None
        self._declared: list[Any] = []
        self._queryables: list[tuple[Any, Handler]] = []
        self._serve_lock = threading.Lock()
        self._caller = False  # the caller serves between its steps (``serve_in_caller``)
        self._caller_calls = 0
        self._last_query = float("-inf")  # time.monotonic() when a query was last answered
        self._pump: threading.Thread | None = None
        self._closing = False

    @classmethod
    def open(
        cls, opts: SessionOptions, *, callbacks: bool = False, defer_puts: bool = False
    ) -> ZenohBus:
        conf = session_config(opts)
        try:
            return cls(zenoh.open(conf), callbacks=callbacks, defer_puts=defer_puts)
        except zenoh.ZError as exc:
            raise InputError.single(None, "--listen/--connect", f"cannot open: {exc}") from None

    def publisher(self, key: str, encoding: str) -> Publisher:
        pub = self.session.declare_publisher(
            key,
            encoding=zenoh.Encoding(encoding),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )
        self._declared.append(pub)
        return _Publisher(pub, self._deferred)

    def flush(self) -> None:
        """Make the puts held since the last flush, in order (``defer_puts``)."""
        held = self._deferred
        if held:
            for pub, payload in held:
                pub.put(payload)
            held.clear()

    def queryable(self, key: str, handler: Handler) -> None:
        if self._callbacks:

            def on_query(query: zenoh.Query) -> None:
                with contextlib.suppress(zenoh.ZError):  # the session closing under it
                    _answer(query, handler)

            self._declared.append(self.session.declare_queryable(key, on_query))
            return
        q = self.session.declare_queryable(key, zenoh.handlers.FifoChannel(QUERY_CHANNEL))
        self._declared.append(q)
        self._queryables.append((q, handler))
        if self._pump is None:
            self._pump = threading.Thread(target=self._run_pump, name="netsim-queries", daemon=True)
            self._pump.start()

    def serve(self) -> int:
        """Answer every query waiting now, in the caller's thread; how many."""
        self._caller_calls += 1
        return self._serve()

    def serve_in_caller(self, caller: bool) -> None:
        """True: the caller calls ``serve`` often (between two steps) and the pump thread
        only backs it up; False: the pump thread answers."""
        self._caller = caller

    def _serve(self) -> int:
        n = 0
        with self._serve_lock:
            for q, handler in self._queryables:
                while (query := q.try_recv()) is not None:
                    _answer(query, handler)
                    n += 1
        if n:
            self._last_query = time.monotonic()
        return n

    def _run_pump(self) -> None:
        seen = -1
        while not self._closing:
            since = time.monotonic() - self._last_query
            time.sleep(pump_period_s(caller=self._caller, since_query_s=since))
            if self._closing:
                return
            if self._caller and self._caller_calls != seen:
                seen = self._caller_calls  # the caller served since the last look: its turn
                continue
            try:
                self._serve()
            except zenoh.ZError:
                continue  # the session closing under it
            except Exception as exc:  # a bug of ours must not stop every later answer
                print(f"netsim serve: answering a query failed: {type(exc).__name__}: {exc}",
                      file=sys.stderr, flush=True)  # fmt: skip

    def token(self, key: str) -> None:
        self._declared.append(self.session.liveliness().declare_token(key))

    def close(self) -> None:
        with contextlib.suppress(zenoh.ZError):
            self.flush()
        self._closing = True
        if self._pump is not None:
            self._pump.join(timeout=5.0)
            self._pump = None
        self._queryables.clear()
        for d in reversed(self._declared):
            with contextlib.suppress(Exception):  # already gone with a closing session
                d.undeclare()
        self._declared.clear()
        self.session.close()  # type: ignore[no-untyped-call]


def _answer(q: zenoh.Query, handler: Handler) -> None:
    def ok(body: bytes, encoding: str) -> None:
        try:
            q.reply(q.key_expr, body, encoding=zenoh.Encoding(encoding))
        finally:
            q.drop()  # type: ignore[no-untyped-call]  # sends the final response (Python does not drop it for us)

    def err(body: bytes) -> None:
        try:
            q.reply_err(body, encoding=zenoh.Encoding.APPLICATION_JSON)
        finally:
            q.drop()  # type: ignore[no-untyped-call]

    payload = q.payload.to_bytes() if q.payload is not None else None
    params = dict(q.parameters)  # type: ignore[call-overload]
    answer(handler, Request(str(q.key_expr), params, payload, ok, err))
