"""``Bus`` over a Zenoh session, and the session's safe configuration.

Defaults (../shared/notes/zenoh-rerun.md): peer mode listening on
``tcp/127.0.0.1:7447`` only, multicast scouting off — never Zenoh's default, which
listens on every interface and scouts by UDP multicast. ``--config FILE`` starts from a
Zenoh configuration file instead (TLS, authentication, access control come from Zenoh
itself); ``--listen`` / ``--connect`` then override its endpoints. State is published
with congestion control BLOCK: a subscriber sees every step, and a slow one slows the
simulation down rather than losing messages (docs/service.md).
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import zenoh

from netsim.errors import InputError
from netsim.service.bus import Handler, Publisher, Request, answer

__all__ = ["DEFAULT_ENDPOINT", "SessionOptions", "ZenohBus", "client_config", "session_config"]

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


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
    def __init__(self, pub: Any) -> None:
        self.pub = pub

    def put(self, payload: bytes) -> None:
        self.pub.put(payload)


class ZenohBus:
    """``Bus`` over one Zenoh session; ``close()`` undeclares everything and closes it
    (a process with callbacks declared and the session open does not exit)."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session
        self._declared: list[Any] = []

    @classmethod
    def open(cls, opts: SessionOptions) -> ZenohBus:
        conf = session_config(opts)
        try:
            return cls(zenoh.open(conf))
        except zenoh.ZError as exc:
            raise InputError.single(None, "--listen/--connect", f"cannot open: {exc}") from None

    def publisher(self, key: str, encoding: str) -> Publisher:
        pub = self.session.declare_publisher(
            key,
            encoding=zenoh.Encoding(encoding),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )
        self._declared.append(pub)
        return _Publisher(pub)

    def queryable(self, key: str, handler: Handler) -> None:
        def on_query(q: zenoh.Query) -> None:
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

        self._declared.append(self.session.declare_queryable(key, on_query))

    def token(self, key: str) -> None:
        self._declared.append(self.session.liveliness().declare_token(key))

    def close(self) -> None:
        for d in reversed(self._declared):
            with contextlib.suppress(Exception):  # already gone with a closing session
                d.undeclare()
        self._declared.clear()
        self.session.close()  # type: ignore[no-untyped-call]
