"""Control messages on ``netsim/<run>/control``: their form, checked before anything is
queued (docs/service.md lists them)::

    {"command": "pause"}  {"command": "resume"}  {"command": "stop"}
    {"command": "realtime", "factor": 10}          # 0: as fast as it can
    {"command": "set_in_service", "element": "SSE07", "in_service": false}
    {"command": "set_storage_control", "element": "ESS1", "charge_above_v": 3700,
     "discharge_below_v": 3400}                    # either or both

A message of the wrong form (not JSON, unknown command or field, a wrong type, a value
out of range) gets an error reply naming the field and what was expected; what depends
on the run (the element exists, the last substation stays in, the set points' order) the
engine checks when the service applies the message between two steps.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

from netsim.scenario.power_supply import SET_POINTS
from netsim.service.bus import QueryError

__all__ = ["MAX_REALTIME", "Command", "parse_control"]

#: the largest real-time factor accepted (0: unpaced)
MAX_REALTIME = 1.0e6

_FIELDS: dict[str, tuple[str, ...]] = {
    "pause": (),
    "resume": (),
    "stop": (),
    "realtime": ("factor",),
    "set_in_service": ("element", "in_service"),
    "set_storage_control": ("element", *SET_POINTS),
}


@dataclass(frozen=True)
class Command:
    command: str
    element: str | None = None
    in_service: bool | None = None
    factor: float | None = None
    set_points: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"command": self.command}
        if self.element is not None:
            out["element"] = self.element
        if self.in_service is not None:
            out["in_service"] = self.in_service
        if self.factor is not None:
            out["factor"] = self.factor
        out.update(self.set_points)
        return out


def _number(msg: dict[str, Any], name: str) -> float:
    v = msg[name]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise QueryError(f"{name}: expected a finite number, not {json.dumps(v)}")
    return float(v)


def parse_control(payload: bytes | None) -> Command:
    if not payload:
        raise QueryError('empty control message: expected JSON such as {"command": "pause"}')
    try:
        msg = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise QueryError(f"control message is not JSON: {exc}") from None
    if not isinstance(msg, dict):
        raise QueryError("control message: expected a JSON object with a command")
    cmd = msg.get("command")
    if cmd not in _FIELDS:
        raise QueryError(f"command: expected one of {', '.join(_FIELDS)}, not {json.dumps(cmd)}")
    allowed = _FIELDS[cmd]
    extra = sorted(set(msg) - {"command", *allowed})
    if extra:
        what = ", ".join(allowed) or "no other field"
        raise QueryError(f"{cmd}: unknown field(s) {', '.join(extra)}; expected {what}")
    if cmd == "realtime":
        if "factor" not in msg:
            raise QueryError("realtime: give factor (0: as fast as it can)")
        factor = _number(msg, "factor")
        if not 0.0 <= factor <= MAX_REALTIME:
            raise QueryError(f"factor: expected 0..{MAX_REALTIME:g}, not {factor:g}")
        return Command(cmd, factor=factor)
    if cmd in ("set_in_service", "set_storage_control"):
        element = msg.get("element")
        if not isinstance(element, str) or not element:
            raise QueryError(f"{cmd}: element: expected an element id (a string)")
        if cmd == "set_in_service":
            flag = msg.get("in_service")
            if not isinstance(flag, bool):
                raise QueryError(f"in_service: expected true or false, not {json.dumps(flag)}")
            return Command(cmd, element=element, in_service=flag)
        points = {k: _number(msg, k) for k in SET_POINTS if k in msg}
        if not points:
            raise QueryError(f"set_storage_control: give {' and/or '.join(SET_POINTS)}")
        for k, v in points.items():
            if v <= 0.0:
                raise QueryError(f"{k}: expected a positive voltage, not {v:g}")
        return Command(cmd, element=element, set_points=points)
    return Command(cmd)
