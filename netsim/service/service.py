"""The live service around one run: queryables, control, pacing, status.

``Service.attach(model)`` (given to ``run_scenario``) declares everything on the bus and
returns the publisher sink and ``between_steps``, which the engine calls after every
step, in its own thread: it refreshes what the queries read (the voltage along the
line, the energy), applies the control messages queued since the last step, waits
while paused, paces the run at the real-time factor, and publishes the status. The
engine loop knows none of this; Zenoh's threads only read snapshots and queue controls.

Every accepted control message is logged with its simulated time: appended to
``control.jsonl`` in the results as it is accepted, published on ``events``, and listed
under ``control`` in summary.json.
"""

from __future__ import annotations

import json
import queue
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.engine.loop import Control, Engine
from netsim.engine.model import RunModel
from netsim.engine.sinks import RunOutcome, Sink
from netsim.power.ledger import KWH
from netsim.scenario import format_time
from netsim.service.bus import JSON, Bus, Publisher, QueryError, Request
from netsim.service.control import Command, parse_control
from netsim.service.payload import check_run_id, dumps, key
from netsim.service.publisher import LinePublisher
from netsim.service.queries import Queries
from netsim.service.state import LineState

__all__ = ["ServeOptions", "Service"]

#: the longest the engine's thread waits at a time (pause, pacing): Ctrl-C and SIGTERM
#: are handled within it
_TICK_S = 0.05

#: CPython's GIL switch interval while serving (restored on close). While the run goes
#: flat out the engine's thread answers the queries between two steps, and the bus's pump
#: thread those that come during a long step; paused or paced, the pump thread answers
#: them all. A thread waiting for the GIL asks for it only after the switch interval, and
#: the pump takes it twice per query (to answer, and again after the reply is sent): the
#: queries it answers during a step waited 1-3 ms per hand-over at 1 ms, a tenth of that
#: at 0.1 ms, at no measurable cost to the run (docs/performance.md, "Live service").
SWITCH_INTERVAL_S = 0.0001

#: ``status`` and ``energy`` go out with a published step at most this often (wall time),
#: and on every change of state (pause, resume, the end): they summarise the run for a
#: dashboard, and building them each step cost more than the run's own step records
#: (docs/performance.md, "Live service"); the trains, substations and storage keys carry
#: every published step
SUMMARY_PERIOD_S = 0.1


@dataclass(frozen=True)
class ServeOptions:
    run_id: str
    every: int = 1
    realtime: float = 0.0  # 0: as fast as it can
    paused: bool = False  # wait for a resume before the first step
    history_steps: int = 7200
    out_dir: Path | None = None
    switch_interval_s: float | None = SWITCH_INTERVAL_S  # None: CPython's, unchanged


def energy_now(engine: Engine) -> dict[str, Any] | None:
    led = engine.ledger
    if led is None:
        return None
    s = led.summary_kwh()
    acc = engine.source_accounts()
    return {
        "time_s": engine.time_s,
        "substations_delivered_kwh": s["substation_delivered_kwh"],
        "substations_returned_kwh": s["substation_returned_kwh"],
        "traction_at_pantographs_kwh": s["traction_kwh"],
        "regeneration_at_pantographs_kwh": s["regen_line_kwh"],
        "line_losses_kwh": s["losses_kwh"],
        "storage_discharged_kwh": s["storage_discharged_kwh"],
        "storage_charged_kwh": s["storage_charged_kwh"],
        "per_substation_delivered_kwh": {
            sid: float(acc[sid][0]) / KWH for sid in engine.model.power.substation_ids
        }
        if engine.model.power
        else {},
    }


class Service:
    def __init__(self, bus: Bus, options: ServeOptions) -> None:
        self.bus, self.options = bus, options
        self.run_id = check_run_id(options.run_id)
        self.queue: queue.Queue[tuple[Command, Request]] = queue.Queue()
        self._end_lock = threading.Lock()  # a control is queued before the end, or refused
        self.log: list[dict[str, Any]] = []
        self.factor = options.realtime
        self.paused, self.stopping, self.ended = options.paused, False, False
        self._anchor: tuple[float, float] | None = None  # (wall, simulated) of pacing
        self._wall0 = time.perf_counter()
        self._next_summary = 0.0  # wall time of the next status and energy (perf_counter)
        self._sim0 = 0.0
        self.state: LineState | None = None
        self.publisher: LinePublisher | None = None
        self._pubs: dict[str, Publisher] = {}
        self._switch0: float | None = None  # the interval to restore on close
        self._serving = False  # the engine's thread answers the queries (flat out)

    # ---- setting up ----------------------------------------------------------------
    def attach(self, model: RunModel) -> tuple[list[Sink], Control]:
        run = self.run_id
        if self.options.switch_interval_s is not None and self._switch0 is None:
            self._switch0 = sys.getswitchinterval()
            sys.setswitchinterval(self.options.switch_interval_s)
        self.state = LineState(run, model, history_steps=self.options.history_steps)
        self.publisher = LinePublisher(self.bus, self.state, every=self.options.every)
        self._sim0 = model.start_s
        for name in ("status", "energy", "events"):
            self._pubs[name] = self.bus.publisher(key(run, name), JSON)
        q = Queries(self.state)
        self.bus.queryable(key(run, "state"), q.state_now)
        self.bus.queryable(key(run, "trains", "*", "history"), q.history)
        self.bus.queryable(key(run, "voltage"), q.voltage)
        self.bus.queryable(key(run, "energy"), q.energy)
        self.bus.queryable(key(run, "summary"), q.summary)
        self.bus.queryable(key(run, "control"), self._on_control)
        self.bus.token(key(run, "alive"))
        if self.options.out_dir is not None:
            self.options.out_dir.mkdir(parents=True, exist_ok=True)
            (self.options.out_dir / "control.jsonl").write_text("")
        self._status(None, "running")
        return [self.publisher], self.between_steps

    def _on_control(self, req: Request) -> None:
        """In Zenoh's thread: check the message's form, queue it for the engine's."""
        cmd = parse_control(req.payload)
        with self._end_lock:
            if self.ended:
                raise QueryError("the run has ended: nothing left to control")
            self.queue.put((cmd, req))

    # ---- between two steps (the engine's thread) -----------------------------------
    def between_steps(self, engine: Engine) -> bool:
        assert self.state is not None and self.publisher is not None
        st = self.state
        if st.steps == 0:  # before the first step (or steps without trains): pause, control
            if self._serving:
                self.bus.serve()
            self._drain(engine)
            self._serve_here(self._flat_out())
            if self.paused:
                self._status(engine, "paused")
            while self.paused and not self.stopping:
                self._wait(engine, _TICK_S)
            return not self.stopping
        st.set_voltage(engine.time_s, engine.voltage_points_later())
        now = time.perf_counter()
        summary = self.publisher.due() and now >= self._next_summary
        if summary or st.energy is None:
            st.energy = energy_now(engine)
        if self._serving:
            self.bus.serve()
        self._drain(engine)
        self._serve_here(self._flat_out())
        if self.paused and not summary:
            st.energy = energy_now(engine)  # what queries read while paused: this step's
        while self.paused and not self.stopping:
            self._wait(engine, _TICK_S)
        if not self.stopping and self.factor > 0:
            self._pace(engine)
        if summary:
            self._next_summary = now + SUMMARY_PERIOD_S
            if st.energy is not None:
                self._pubs["energy"].put(dumps(st.energy))
            self._status(engine, "paused" if self.paused else "running")
        return not self.stopping

    def _flat_out(self) -> bool:
        return not self.paused and not self.stopping and self.factor == 0

    def _serve_here(self, flat_out: bool) -> None:
        """Flat out, the engine's thread answers the queries between two steps; paused,
        paced or stopping, the bus's thread does (the engine's waits)."""
        if flat_out != self._serving:
            self._serving = flat_out
            self.bus.serve_in_caller(flat_out)

    def _drain(self, engine: Engine) -> None:
        q = self.queue  # this thread is its only consumer: not empty, then get succeeds
        while not q.empty():  # (cheaper than get_nowait raising queue.Empty every step)
            cmd, req = q.get_nowait()
            self._apply(engine, cmd, req)

    def _wait(self, engine: Engine, timeout_s: float) -> None:
        try:
            cmd, req = self.queue.get(timeout=timeout_s)
        except queue.Empty:
            return
        self._apply(engine, cmd, req)
        self._drain(engine)

    def _pace(self, engine: Engine) -> None:
        if self._anchor is None:
            self._anchor = (time.perf_counter(), engine.time_s)
        while self.factor > 0 and not self.stopping and not self.paused:
            wall0, sim0 = self._anchor
            left = wall0 + (engine.time_s - sim0) / self.factor - time.perf_counter()
            if left <= 0:
                return
            self._wait(engine, min(left, _TICK_S))
        if self.paused:  # a pause arrived while pacing: wait here, not a step later
            while self.paused and not self.stopping:
                self._wait(engine, _TICK_S)

    def _apply(self, engine: Engine, cmd: Command, req: Request) -> None:
        c = cmd.command
        try:
            if c == "set_in_service":
                assert cmd.element is not None and cmd.in_service is not None
                engine.set_in_service(cmd.element, cmd.in_service)
            elif c == "set_storage_control":
                assert cmd.element is not None
                engine.set_storage_control(cmd.element, dict(cmd.set_points))
        except ValueError as exc:
            req.error(f"{c}: {exc}")
            return
        if c == "pause":
            self.paused = True
        elif c == "resume":
            self.paused = False
            self._anchor = None
        elif c == "stop":
            self.stopping = True
        elif c == "realtime":
            assert cmd.factor is not None
            self.factor, self._anchor = cmd.factor, None
        entry: dict[str, Any] = {"time_s": engine.time_s, "time": format_time(engine.time_s)}
        if c in ("set_in_service", "set_storage_control"):
            entry["applies_from_s"] = engine.time_s + engine.dt
        entry.update(cmd.as_dict())
        self.log.append(entry)
        if self.options.out_dir is not None:
            with (self.options.out_dir / "control.jsonl").open("a") as f:
                f.write(json.dumps(entry) + "\n")
        self._pubs["events"].put(dumps(entry))
        req.reply(dumps({"accepted": True, **entry}))
        if c in ("pause", "resume", "realtime"):
            self._status(engine, "paused" if self.paused else "running")

    def _status(self, engine: Engine | None, state: str) -> None:
        assert self.state is not None
        wall = time.perf_counter() - self._wall0
        t = engine.time_s if engine is not None else self._sim0
        body: dict[str, Any] = {
            "run": self.run_id,
            "state": state,
            "time_s": t,
            "time": format_time(t),
            "step": self.state.steps,
            "realtime_factor": self.factor or None,
            "measured_realtime_factor": (t - self._sim0) / wall if wall > 0 else None,
        }
        if engine is not None:
            body["trains_running"] = int(engine.slots.active.size)
        self.state.status = body
        self._pubs["status"].put(dumps(body))

    # ---- the end -------------------------------------------------------------------
    def finish(self, engine: Engine, outcome: RunOutcome, summary: dict[str, Any]) -> None:
        """The run has ended: the summary gets the control log, is answerable, and the
        final status is published; controls still queued are refused."""
        assert self.state is not None
        with self._end_lock:
            self.ended = True
        self._serve_here(False)  # the summary is answered while the service lingers
        summary["control"] = list(self.log)
        self.state.summary = summary
        while True:
            try:
                _, req = self.queue.get_nowait()
            except queue.Empty:
                break
            req.error("the run has ended: nothing left to control")
        energy = energy_now(engine)
        if energy is not None:
            self.state.energy = energy
            self._pubs["energy"].put(dumps(energy))
        self._status(engine, outcome.status)

    def close(self) -> None:
        self.bus.close()
        if self._switch0 is not None:
            sys.setswitchinterval(self._switch0)
            self._switch0 = None
