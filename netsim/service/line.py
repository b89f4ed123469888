"""The line's side of the live service: everything on the bus.

``LineSide`` declares the run's publishers, queryables and liveliness token on a ``Bus``,
keeps what the queries read (``LineState``), publishes each step (``LinePublisher``),
the status, the energy and the control log's events, and hands each control message
whose form is valid to ``forward`` (the engine's side decides and answers it). It never
sees the engine: the engine's side of the service (:mod:`netsim.service.service`) gives
it each step's record and what it knows of the run.

It runs either in the engine's process, on the engine's thread (the in-memory bus of the
unit tests), or alone in the line process that ``netsim serve`` starts
(:mod:`netsim.service.line_process`), where no simulation shares its interpreter.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import partial
from typing import Any

from netsim.engine.profile import LineGeometry, line_points
from netsim.engine.record import StepRecord
from netsim.service.bus import JSON, Bus, Publisher, Request
from netsim.service.control import Command, parse_control
from netsim.service.payload import dumps, key
from netsim.service.publisher import LinePublisher
from netsim.service.queries import Queries
from netsim.service.state import LineInfo, LineState

__all__ = ["SWITCH_INTERVAL_S", "Forward", "LineSide", "SolveArrays"]

#: CPython's GIL switch interval while a line side answers queries in a process that also
#: simulates (restored on close): the engine's thread answers them between two steps while
#: it runs flat out, and the bus's pump thread those that come during a long step; paused
#: or paced, the pump thread answers them all. A thread waiting for the GIL asks for it
#: only after the switch interval, and the pump takes it twice per query (to answer, and
#: again after the reply is sent): the queries it answered during a step waited 1-3 ms per
#: hand-over at 1 ms, a tenth of that at 0.1 ms (docs/performance.md, "Live service").
SWITCH_INTERVAL_S = 0.0001

#: a control message whose form is valid, with the request to answer it
Forward = Callable[[Command, Request], None]
#: the last solve's voltages along the line (``Engine.last_voltage`` without the
#: geometry): node voltages, the trains' conductors, chainages and voltages
SolveArrays = tuple[Any, Any, Any, Any]


class LineSide:
    def __init__(self, bus: Bus, *, switch_interval_s: float | None = None) -> None:
        self.bus = bus
        self._switch = switch_interval_s
        self._switch0: float | None = None  # the interval to restore on close
        self.state: LineState | None = None
        self.publisher: LinePublisher | None = None
        self._pubs: dict[str, Publisher] = {}
        self._forward: Forward | None = None
        self._geometry: LineGeometry | None = None
        self._serving = False  # the caller answers the queries (``serve``)

    def start(
        self, run_id: str, info: LineInfo, *, every: int, history_steps: int, forward: Forward
    ) -> None:
        """Declare the run on the bus; ``forward`` gets each control message."""
        if self._switch is not None and self._switch0 is None:
            self._switch0 = sys.getswitchinterval()
            sys.setswitchinterval(self._switch)
        self._forward = forward
        self.state = LineState(run_id, info, history_steps=history_steps)
        self.publisher = LinePublisher(self.bus, self.state, every=every)
        self.publisher.start()
        for name in ("status", "energy", "events"):
            self._pubs[name] = self.bus.publisher(key(run_id, name), JSON)
        q = Queries(self.state)
        self.bus.queryable(key(run_id, "state"), q.state_now)
        self.bus.queryable(key(run_id, "trains", "*", "history"), q.history)
        self.bus.queryable(key(run_id, "voltage"), q.voltage)
        self.bus.queryable(key(run_id, "energy"), q.energy)
        self.bus.queryable(key(run_id, "summary"), q.summary)
        self.bus.queryable(key(run_id, "control"), self._on_control)
        self.bus.token(key(run_id, "alive"))

    def _on_control(self, req: Request) -> None:
        """Check the message's form (a ``QueryError`` is the reply), hand it on."""
        cmd = parse_control(req.payload)
        assert self._forward is not None
        self._forward(cmd, req)

    # ---- each step -----------------------------------------------------------------
    @property
    def steps(self) -> int:
        """Steps recorded so far."""
        return self.state.steps if self.state is not None else 0

    def step(self, r: StepRecord) -> None:
        assert self.publisher is not None
        self.publisher.step(r)

    def due(self) -> bool:
        """Whether the step just recorded was published."""
        return self.publisher is not None and self.publisher.due()

    def geometry(self, geometry: LineGeometry) -> None:
        """The network's fixed nodes along the tracks, for the solves from now on."""
        self._geometry = geometry

    def voltage(self, time_s: float, solve: SolveArrays | None) -> None:
        """The last solve's arrays (None: no solve yet, an ideal supply): the points of
        the ``voltage`` query, computed only when one asks."""
        assert self.state is not None
        if solve is None or self._geometry is None:
            self.state.set_voltage(time_s, None)
        else:
            self.state.set_voltage(time_s, partial(line_points, self._geometry, *solve))

    def energy(self, body: dict[str, Any] | None, *, publish: bool) -> None:
        """The line's energy so far (what the ``energy`` query reads), published if asked."""
        assert self.state is not None
        self.state.energy = body
        if publish and body is not None:
            self._pubs["energy"].put(dumps(body))

    def status(self, body: dict[str, Any]) -> None:
        assert self.state is not None
        self.state.status = body
        self._pubs["status"].put(dumps(body))

    def event(self, entry: dict[str, Any]) -> None:
        """An accepted control message, as the results log it."""
        self._pubs["events"].put(dumps(entry))

    def serve(self, flat_out: bool) -> None:
        """Between two steps: flat out, the caller answers the waiting queries here (and
        from then on between every two steps); paused, paced or stopping, the bus's own
        thread does."""
        if self._serving:
            self.bus.serve()
        if flat_out != self._serving:
            self._serving = flat_out
            self.bus.serve_in_caller(flat_out)

    def ended(self, summary: dict[str, Any]) -> None:
        """The run has ended: its summary is answerable; the bus's thread answers."""
        assert self.state is not None
        self.serve(False)
        self.state.summary = summary

    def close(self) -> None:
        self.bus.close()
        if self._switch0 is not None:
            sys.setswitchinterval(self._switch0)
            self._switch0 = None
