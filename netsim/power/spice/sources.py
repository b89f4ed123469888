"""Substations and stationary storage: their piecewise characteristic and its SPICE pieces.

Producer frame (current > 0 delivered into the catenary busbar), terminal voltage u:

    I(u) = clip(g(u), -cap_in(u), cap_out(u))
    g(u) = (E - u)/R                                    passive source / substation
    g(u) = (V_dis - u)/R below V_dis, 0 up to V_ch, (V_ch - u)/R above   converter
    cap_out(u) = min(I_out, P_out/u) if discharging is allowed, else 0 (likewise cap_in)

A diode rectifier is cap_in = 0. Every piece is smooth and is one SPICE element:
a Thevenin branch (ON at E or V_ch, DIS at V_dis), nothing (OFF), a current source at a
current limit (OUT, IN) or a constant-power source at a power limit (POUT, PIN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "SHUNT_OHM",
    "S_DIS",
    "S_IN",
    "S_OFF",
    "S_ON",
    "S_OUT",
    "S_PIN",
    "S_POUT",
    "Source",
    "characteristic",
    "source_lines",
]  # fmt: skip

S_ON, S_OFF, S_OUT, S_IN, S_POUT, S_PIN, S_DIS = 0, 1, 2, 3, 4, 5, 6
#: shunt across a source held at a current or power limit, compensated exactly by the
#: source: the net current is unchanged but ngspice always sees a DC path
SHUNT_OHM = 1e6
_BIG = 1e15  # stands for "no limit" inside ngspice expressions


@dataclass(frozen=True, slots=True)
class Source:
    id: str
    kind: str  # "substation" or "storage"
    pos: str
    neg: str
    emf_v: float  # E, or a converter's charge_above_v (V_ch)
    resistance_ohm: float
    reversible: bool  # may absorb (a reversible substation; storage below soc_max)
    max_out_a: float = math.inf
    max_in_a: float = math.inf
    max_out_w: float = math.inf
    max_in_w: float = math.inf
    can_deliver: bool = True  # storage above soc_min
    discharge_below_v: float = math.nan  # converters only (V_dis)

    @property
    def converter(self) -> bool:
        return not math.isnan(self.discharge_below_v)

    @property
    def plain(self) -> bool:
        """A Thevenin branch everywhere: reversible, passive, no limits."""
        caps = (self.max_out_a, self.max_in_a, self.max_out_w, self.max_in_w)
        return (
            self.reversible
            and self.can_deliver
            and not self.converter
            and not any(math.isfinite(c) for c in caps)
        )


def characteristic(s: Source, u: float) -> tuple[int, float]:
    """The piece the source is on at terminal voltage ``u`` and its current there."""
    g = 1.0 / max(s.resistance_ohm, 1e-12)
    if s.converter and u < s.discharge_below_v:
        mode, amps = S_DIS, (s.discharge_below_v - u) * g
    elif s.converter and u <= s.emf_v:
        return S_OFF, 0.0
    else:
        mode, amps = S_ON, (s.emf_v - u) * g
    uabs = max(abs(u), 1e-300)
    if amps > 0:
        if not s.can_deliver:
            return S_OFF, 0.0
        if amps > min(s.max_out_a, s.max_out_w / uabs):
            return (S_OUT, s.max_out_a) if s.max_out_a <= s.max_out_w / uabs else (
                S_POUT, s.max_out_w / uabs)  # fmt: skip
    elif amps < 0:
        if not s.reversible:
            return S_OFF, 0.0
        if -amps > min(s.max_in_a, s.max_in_w / uabs):
            return (S_IN, -s.max_in_a) if s.max_in_a <= s.max_in_w / uabs else (
                S_PIN, -s.max_in_w / uabs)  # fmt: skip
    return mode, amps


def source_lines(k: int, s: Source, mode: int | None, floor_v: float) -> list[str]:
    """SPICE lines of source ``k`` in ``mode`` (None: the behavioural predictor)."""
    v = f"V({s.pos})" if s.neg == "0" else f"V({s.pos},{s.neg})"
    if mode is None:
        return [] if s.plain else [f"BD{k} {s.neg} {s.pos} I = {_clipped(s, v, floor_v)}"]
    if mode == S_OFF:
        return []
    if mode in (S_ON, S_DIS):
        emf = s.emf_v if mode == S_ON else s.discharge_below_v
        if s.resistance_ohm <= 0:
            return [f"VS{k} {s.pos} {s.neg} DC {emf:.17g}"]
        return [f"VS{k} s{k} {s.neg} DC {emf:.17g}", f"RS{k} s{k} {s.pos} {s.resistance_ohm:.17g}"]
    amps = {S_OUT: f"{s.max_out_a:.17g}", S_IN: f"{-s.max_in_a:.17g}",
            S_POUT: f"{s.max_out_w:.17g} / max({v}, {floor_v})",
            S_PIN: f"{-s.max_in_w:.17g} / max({v}, {floor_v})"}[mode]  # fmt: skip
    return [f"RSH{k} {s.pos} {s.neg} {SHUNT_OHM:g}",
            f"BS{k} {s.neg} {s.pos} I = {amps} + {v} / {SHUNT_OHM:g}"]  # fmt: skip


def _clipped(s: Source, v: str, floor_v: float) -> str:
    """The whole characteristic as one ngspice expression (for the predictor only)."""
    g = 1.0 / max(s.resistance_ohm, 1e-6)
    if s.converter:
        law = (f"(min(0, ({s.emf_v:.17g} - {v}) * {g:.17g})"
               f" + max(0, ({s.discharge_below_v:.17g} - {v}) * {g:.17g}))")  # fmt: skip
    else:
        law = f"(({s.emf_v:.17g} - {v}) * {g:.17g})"
    u = f"max({v}, {floor_v})"
    cap_out = f"min({min(s.max_out_a, _BIG):.17g}, {min(s.max_out_w, _BIG):.17g} / {u})"
    cap_in = f"min({min(s.max_in_a, _BIG):.17g}, {min(s.max_in_w, _BIG):.17g} / {u})"
    cap_out = cap_out if s.can_deliver else "0"
    cap_in = cap_in if s.reversible else "0"
    return f"max(-{cap_in}, min({cap_out}, {law}))"
