"""The live service around one run: the engine's side (control, pacing, status).

``Service`` works with a line side (:mod:`netsim.service.line`: the bus, the published
keys, the queryables): ``Service.in_line_process(session, options)`` starts the line
side in a process of its own with the Zenoh session (``netsim serve``,
:mod:`netsim.service.line_process`); ``Service.on_bus(bus, options)`` keeps it in this
process on the engine's thread (the in-memory bus of the unit tests).

``Service.attach(model)`` (given to ``run_scenario``) starts the line side and returns
the sink that hands it each step and ``between_steps``, which the engine calls after
every step, in its own thread: it hands the line what the queries read (the voltage
along the line, the energy), applies the control messages queued since the last step,
waits while paused, paces the run at the real-time factor, and publishes the status. The
engine loop knows none of this.

Every accepted control message is logged with its simulated time: appended to
``control.jsonl`` in the results as it is accepted, published on ``events``, and listed
under ``control`` in summary.json.
"""

from __future__ import annotations

import json
import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from netsim.engine.loop import Control, Engine
from netsim.engine.model import RunModel
from netsim.engine.profile import LineGeometry
from netsim.engine.record import StepRecord
from netsim.engine.sinks import RunOutcome, Sink
from netsim.power.ledger import KWH
from netsim.scenario import format_time
from netsim.service.bus import Bus, Request
from netsim.service.control import Command
from netsim.service.line import SWITCH_INTERVAL_S, Forward, LineSide, SolveArrays
from netsim.service.payload import check_run_id, dumps
from netsim.service.state import LineInfo

if TYPE_CHECKING:
    from netsim.service.zenoh_bus import SessionOptions

__all__ = ["SWITCH_INTERVAL_S", "Line", "ServeOptions", "Service"]

#: the longest the engine's thread waits at a time (pause, pacing): Ctrl-C and SIGTERM
#: are handled within it
_TICK_S = 0.05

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
    #: the GIL switch interval while a line side answers queries in this process (``on_bus``;
    #: None: CPython's, unchanged); the line process sets its own
    switch_interval_s: float | None = SWITCH_INTERVAL_S


class Line(Protocol):
    """What the service asks of its line side (``LineSide``, or ``LineProcess`` sending
    the same calls to the line process)."""

    def start(
        self, run_id: str, info: LineInfo, *, every: int, history_steps: int, forward: Forward
    ) -> None: ...
    @property
    def steps(self) -> int: ...
    def step(self, r: StepRecord) -> None: ...
    def due(self) -> bool: ...
    def geometry(self, geometry: LineGeometry) -> None: ...
    def voltage(self, time_s: float, solve: SolveArrays | None) -> None: ...
    def energy(self, body: dict[str, Any] | None, *, publish: bool) -> None: ...
    def status(self, body: dict[str, Any]) -> None: ...
    def event(self, entry: dict[str, Any]) -> None: ...
    def serve(self, flat_out: bool) -> None: ...
    def ended(self, summary: dict[str, Any]) -> None: ...
    def close(self) -> None: ...


class _StepSink:
    """The engine's sink of the service: each step's record to the line side."""

    def __init__(self, line: Line) -> None:
        self.line = line

    def start(self, run: RunModel) -> None:
        pass

    def step(self, record: StepRecord) -> None:
        self.line.step(record)

    def finish(self, outcome: RunOutcome) -> None:
        pass  # the service sends the end (it also knows the summary)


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
    def __init__(self, line: Line, options: ServeOptions) -> None:
        self.line, self.options = line, options
        self.run_id = check_run_id(options.run_id)
        self.queue: queue.Queue[tuple[Command, Request]] = queue.Queue()
        self._end_lock = threading.Lock()  # a control is queued before the end, or refused
        self.log: list[dict[str, Any]] = []
        self.factor = options.realtime
        self.paused, self.stopping, self.ended = options.paused, False, False
        self._anchor: tuple[float, float] | None = None  # (wall, simulated) of pacing
        self._wall0 = time.perf_counter()
        self._next_summary = 0.0  # wall time of the next status and energy (perf_counter)
        self._has_energy = False  # the line has an energy to answer with
        self._geometry: LineGeometry | None = None  # the line's, for the voltage query
        self._sim0 = 0.0

    @classmethod
    def on_bus(cls, bus: Bus, options: ServeOptions) -> Service:
        """The line side in this process, on ``bus`` (the engine's thread answers)."""
        return cls(LineSide(bus, switch_interval_s=options.switch_interval_s), options)

    @classmethod
    def in_line_process(cls, session: SessionOptions, options: ServeOptions) -> Service:
        """The line side and its Zenoh session in a line process of their own
        (``InputError`` naming the option if the session cannot open)."""
        from netsim.service.line_process import LineProcess

        return cls(LineProcess(session), options)

    # ---- setting up ----------------------------------------------------------------
    def attach(self, model: RunModel) -> tuple[list[Sink], Control]:
        o = self.options
        self.line.start(self.run_id, LineInfo.of(model), every=o.every,
                        history_steps=o.history_steps, forward=self.accept)  # fmt: skip
        self._sim0 = model.start_s
        if o.out_dir is not None:
            o.out_dir.mkdir(parents=True, exist_ok=True)
            (o.out_dir / "control.jsonl").write_text("")
        self._status(None, "running")
        return [_StepSink(self.line)], self.between_steps

    def accept(self, cmd: Command, req: Request) -> None:
        """A control message whose form is valid (any thread): queued for the engine's
        thread, or refused once the run has ended."""
        with self._end_lock:
            if self.ended:
                req.error("the run has ended: nothing left to control")
                return
            self.queue.put((cmd, req))

    # ---- between two steps (the engine's thread) -----------------------------------
    def between_steps(self, engine: Engine) -> bool:
        line = self.line
        if line.steps == 0:  # before the first step (or steps without trains): pause, control
            self._drain(engine)
            line.serve(self._flat_out())
            if self.paused:
                self._status(engine, "paused")
            while self.paused and not self.stopping:
                self._wait(engine, _TICK_S)
            return not self.stopping
        self._voltage(engine)
        now = time.perf_counter()
        summary = line.due() and now >= self._next_summary
        energy = energy_now(engine) if summary or not self._has_energy else None
        if energy is not None and not summary:
            line.energy(energy, publish=False)
            self._has_energy = True
        self._drain(engine)
        line.serve(self._flat_out())
        if self.paused and not summary:  # what queries read while paused: this step's
            line.energy(energy_now(engine), publish=False)
        while self.paused and not self.stopping:
            self._wait(engine, _TICK_S)
        if not self.stopping and self.factor > 0:
            self._pace(engine)
        if summary:
            self._next_summary = now + SUMMARY_PERIOD_S
            line.energy(energy, publish=True)
            self._has_energy = True
            self._status(engine, "paused" if self.paused else "running")
        return not self.stopping

    def _voltage(self, engine: Engine) -> None:
        last = engine.last_voltage()
        if last is None:
            self.line.voltage(engine.time_s, None)
            return
        geometry, vf, conductor, chainage, voltage = last
        if geometry is not self._geometry:  # the first solve, or a supply changed
            self._geometry = geometry
            self.line.geometry(geometry)
        self.line.voltage(engine.time_s, (vf, conductor, chainage, voltage))

    def _flat_out(self) -> bool:
        return not self.paused and not self.stopping and self.factor == 0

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
        self.line.event(entry)
        req.reply(dumps({"accepted": True, **entry}))
        if c in ("pause", "resume", "realtime"):
            self._status(engine, "paused" if self.paused else "running")

    def _status(self, engine: Engine | None, state: str) -> None:
        wall = time.perf_counter() - self._wall0
        t = engine.time_s if engine is not None else self._sim0
        body: dict[str, Any] = {
            "run": self.run_id,
            "state": state,
            "time_s": t,
            "time": format_time(t),
            "step": self.line.steps,
            "realtime_factor": self.factor or None,
            "measured_realtime_factor": (t - self._sim0) / wall if wall > 0 else None,
        }
        if engine is not None:
            body["trains_running"] = int(engine.slots.active.size)
        self.line.status(body)

    # ---- the end -------------------------------------------------------------------
    def finish(self, engine: Engine, outcome: RunOutcome, summary: dict[str, Any]) -> None:
        """The run has ended: the summary gets the control log, is answerable, and the
        final status is published; controls still queued are refused."""
        with self._end_lock:
            self.ended = True
        summary["control"] = list(self.log)
        while True:
            try:
                _, req = self.queue.get_nowait()
            except queue.Empty:
                break
            req.error("the run has ended: nothing left to control")
        self.line.ended(summary)  # the summary is answered while the service lingers
        energy = energy_now(engine)
        if energy is not None:
            self.line.energy(energy, publish=True)
        self._status(engine, outcome.status)

    def close(self) -> None:
        self.line.close()
