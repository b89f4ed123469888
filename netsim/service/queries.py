"""The read-only queryables: state, a train's history, the voltage at a point, energy,
summary. Each answers from ``LineState`` in Zenoh's thread; a bad selector or parameter
raises ``QueryError`` naming it and what was expected (the bus sends it as the error
reply; the service goes on)."""

from __future__ import annotations

import math
from typing import Any

from netsim.scenario import format_time, parse_time
from netsim.service.bus import QueryError, Request
from netsim.service.payload import dumps
from netsim.service.state import LineState

__all__ = ["Queries"]


def _only(req: Request, allowed: tuple[str, ...]) -> None:
    extra = sorted(set(req.parameters) - set(allowed))
    if extra:
        what = ", ".join(allowed) if allowed else "none"
        raise QueryError(f"unknown parameter(s) {', '.join(extra)}; expected: {what}")


def _time(req: Request, name: str, default: float) -> float:
    """A time parameter: seconds since midnight (``30600``) or ``HH:MM[:SS]``."""
    text = req.parameters.get(name)
    if text is None or text == "":
        return default
    try:
        value = float(text)
    except ValueError:
        try:
            return float(parse_time(text))
        except ValueError:
            raise QueryError(
                f"{name}={text!r}: expected seconds since midnight or HH:MM[:SS]"
            ) from None
    if not math.isfinite(value):
        raise QueryError(f"{name}={text!r}: expected a finite time")
    return value


class Queries:
    def __init__(self, state: LineState) -> None:
        self.state = state
        self.tracks = state.info.track_ids
        self.length_m = state.info.length_m

    def _latest(self) -> Any:
        snap = self.state.latest
        if snap is None:
            raise QueryError("no step has been simulated yet; ask again in a moment")
        return snap

    def state_now(self, req: Request) -> None:
        _only(req, ())
        s = self._latest()
        body = {
            "run": self.state.run_id,
            "step": s.step,
            "time_s": s.time_s,
            "time": format_time(s.time_s),
            "status": self.state.status,
            "solve": s.solve,
            "trains": s.trains,
            "substations": s.substations,
            "storage": s.storage,
            "energy": self.state.energy,
        }
        req.reply(dumps(body))

    def history(self, req: Request) -> None:
        _only(req, ("from", "to"))
        parts = req.key.split("/")  # netsim/<run>/trains/<id>/history
        train = parts[3] if len(parts) == 5 else ""
        if train not in self.state.slot_of:
            known = ", ".join(self.state.train_ids[:20])
            more = " ..." if len(self.state.train_ids) > 20 else ""
            raise QueryError(f"unknown train {train!r}; trains of this run: {known}{more}")
        t0 = _time(req, "from", -math.inf)
        t1 = _time(req, "to", math.inf)
        if t0 > t1:
            raise QueryError(f"from ({t0:g} s) must not be after to ({t1:g} s)")
        req.reply(dumps(self.state.history_of(train, t0, t1)))

    def voltage(self, req: Request) -> None:
        _only(req, ("track", "chainage_m"))
        p = req.parameters
        if "track" not in p or "chainage_m" not in p:
            raise QueryError("give track and chainage_m, e.g. voltage?track=1;chainage_m=5000")
        if p["track"] not in self.tracks:
            raise QueryError(
                f"track={p['track']!r}: unknown track; known: {', '.join(self.tracks)}"
            )
        try:
            x = float(p["chainage_m"])
        except ValueError:
            raise QueryError(
                f"chainage_m={p['chainage_m']!r}: expected a number of metres"
            ) from None
        if not 0.0 <= x <= self.length_m:
            raise QueryError(f"chainage_m={x:g}: expected 0..{self.length_m:g} m (the line)")
        k = self.tracks.index(p["track"])
        time_s, v, solved = self.state.voltage_at(k, x)
        if not solved:
            raise QueryError("no power solve yet (or an ideal supply): no line voltage")
        body = {"time_s": time_s, "track": p["track"], "chainage_m": x}
        body["voltage_v"] = v
        req.reply(dumps(body))

    def energy(self, req: Request) -> None:
        _only(req, ())
        if self.state.energy is None:
            raise QueryError("no energy yet: no step has been published (or an ideal supply)")
        req.reply(dumps(self.state.energy))

    def summary(self, req: Request) -> None:
        _only(req, ())
        if self.state.summary is None:
            raise QueryError("the run has not ended yet: the summary exists once it has")
        req.reply(dumps(self.state.summary))
