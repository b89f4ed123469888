"""The service's one boundary to the network: publish, answer queries, hold a token.

``Bus`` is all the service knows of Zenoh (:mod:`netsim.service.zenoh_bus` implements
it over a Zenoh session); ``MemoryBus`` is its in-memory twin for unit tests: what was
published is kept per key, and ``get`` calls the matching query handler in the caller's
thread.

A query handler gets a ``Request``: its key, its parameters (the selector's ``a=1;b=2``
as a dict), its payload, and ``reply`` / ``error`` to answer it — now or later from
another thread (the control queue answers between two steps). Every request is answered
exactly once; a handler that raises gets its exception's message as the error reply.
Handlers run in the thread that calls ``serve`` (the engine's, between two steps, after
``serve_in_caller(True)``), or else in the bus's own thread.
"""

from __future__ import annotations

import fnmatch
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

__all__ = [
    "ARROW",
    "JSON",
    "Bus",
    "MemoryBus",
    "Publisher",
    "QueryError",
    "Request",
    "error_payload",
    "parse_parameters",
]

JSON = "application/json"
#: Arrow IPC streaming format (https://arrow.apache.org/docs/format/Columnar.html)
ARROW = "application/vnd.apache.arrow.stream"


class QueryError(ValueError):
    """A query or control message the service refuses: the message says what is wrong."""


def error_payload(message: str) -> bytes:
    """The body of every error reply: ``{"error": message}``."""
    return json.dumps({"error": message}).encode()


def parse_parameters(text: str) -> dict[str, str]:
    """``a=1;b=2`` → ``{"a": "1", "b": "2"}`` (a key without ``=`` maps to "")."""
    out: dict[str, str] = {}
    for part in text.split(";"):
        if not part:
            continue
        k, _, v = part.partition("=")
        out[k] = v
    return out


@dataclass
class Request:
    key: str
    parameters: dict[str, str]
    payload: bytes | None
    _reply: Callable[[bytes, str], None]
    _error: Callable[[bytes], None]
    answered: bool = field(default=False)

    def reply(self, payload: bytes, encoding: str = JSON) -> None:
        if not self.answered:
            self.answered = True
            self._reply(payload, encoding)

    def error(self, message: str) -> None:
        self.error_body(error_payload(message))

    def error_body(self, payload: bytes) -> None:
        """An error reply whose body is already ``error_payload``'s (one answered in
        another process)."""
        if not self.answered:
            self.answered = True
            self._error(payload)


Handler = Callable[[Request], None]


def answer(handler: Handler, request: Request) -> None:
    """Run ``handler``; its ``QueryError`` (or any other exception: the service keeps
    running) becomes the error reply."""
    try:
        handler(request)
    except QueryError as exc:
        request.error(str(exc))
    except Exception as exc:  # a bug of ours must not take the service down
        request.error(f"internal error: {type(exc).__name__}: {exc}")


class Publisher(Protocol):
    def put(self, payload: bytes) -> None: ...


class Bus(Protocol):
    def publisher(self, key: str, encoding: str) -> Publisher: ...
    def queryable(self, key: str, handler: Handler) -> None: ...
    def serve(self) -> int: ...
    def serve_in_caller(self, caller: bool) -> None: ...
    def token(self, key: str) -> None: ...
    def close(self) -> None: ...


@dataclass
class _MemoryPublisher:
    bus: MemoryBus
    key: str
    encoding: str

    def put(self, payload: bytes) -> None:
        self.bus.published.setdefault(self.key, []).append((payload, self.encoding))


@dataclass
class Reply:
    ok: bool
    payload: bytes
    encoding: str

    def json(self) -> Any:
        return json.loads(self.payload)


class MemoryBus:
    """The in-memory twin of ``Bus`` (unit tests)."""

    def __init__(self) -> None:
        self.published: dict[str, list[tuple[bytes, str]]] = {}
        self.handlers: dict[str, Handler] = {}
        self.tokens: list[str] = []
        self.closed = False
        self.caller_modes: list[bool] = []  # each serve_in_caller, in order
        self.serves = 0

    def publisher(self, key: str, encoding: str) -> Publisher:
        return _MemoryPublisher(self, key, encoding)

    def queryable(self, key: str, handler: Handler) -> None:
        self.handlers[key] = handler

    def serve(self) -> int:
        self.serves += 1
        return 0  # ``get`` answers in the caller's thread: nothing ever waits

    def serve_in_caller(self, caller: bool) -> None:
        self.caller_modes.append(caller)

    def token(self, key: str) -> None:
        self.tokens.append(key)

    def close(self) -> None:
        self.closed = True

    def get(self, selector: str, payload: bytes | None = None) -> list[Reply]:
        """Ask every matching queryable (``*`` matches one chunk); replies so far."""
        key, _, params = selector.partition("?")
        replies: list[Reply] = []

        def ok(body: bytes, encoding: str) -> None:
            replies.append(Reply(True, body, encoding))

        def err(body: bytes) -> None:
            replies.append(Reply(False, body, JSON))

        for pattern, handler in self.handlers.items():
            if _matches(pattern, key):
                answer(handler, Request(key, parse_parameters(params), payload, ok, err))
        return replies


def _matches(pattern: str, key: str) -> bool:
    a, b = pattern.split("/"), key.split("/")
    return len(a) == len(b) and all(fnmatch.fnmatchcase(y, x) for x, y in zip(a, b, strict=True))
