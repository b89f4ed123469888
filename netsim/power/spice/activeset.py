"""The active set over diode rectifiers and regeneration caps, each state solved by ngspice."""

from __future__ import annotations

import math
import shutil
import time
from dataclasses import replace
from typing import Any

from netsim.errors import SolverError
from netsim.power.spice.netlist import CAPPED, FREE, KNEE_S, OFF, Nodes, SpiceNetlist, SpiceState
from netsim.power.spice.ngspice import NoOperatingPoint, solve_op
from netsim.power.spice.results import Reading, read_state, residual_a, result_dict, volt
from netsim.power.spice.sources import (
    S_DIS,
    S_IN,
    S_OFF,
    S_ON,
    S_OUT,
    S_PIN,
    S_POUT,
    Source,
    characteristic,
)  # fmt: skip

__all__ = ["run_ngspice"]

#: Active-set tolerances: a state violates its law only beyond these.
STATE_VOLTAGE_TOL = 1e-9  # relative to the nominal voltage
STATE_CURRENT_TOL_A = 1e-6
MAX_ACTIVE_SET_ROUNDS = 60
#: node potentials beyond this many times the nominal voltage are no operating point
PLAUSIBLE_FACTOR = 100.0
#: start of the second try of a state with a source at its current limit (x nominal)
LOW_START = 0.45
#: largest Kirchhoff/law residual (A) of an ngspice answer that is accepted
RESIDUAL_MAX_A = 1e-5
Flip = tuple[float, str, int, int]  # (violation in volts, "source"/"train", index, new mode)


def _violations(net: SpiceNetlist, state: SpiceState, r: Reading) -> list[Flip]:
    """Every broken complementarity condition, with the state that would repair it."""
    vtol = STATE_VOLTAGE_TOL * net.nominal_voltage_v
    out: list[Flip] = []
    for k, s in enumerate(net.sources):
        out += _source_violations(k, s, state.source_mode[k], r)
    for k, t in enumerate(net.trains):
        mode, v, umax = state.train_mode[k], r.train_v[k], t.max_voltage_v
        injected, full = -r.train_a[k], -t.power_w / umax
        if t.power_w >= 0 or not t.fed:
            continue
        if (mode == FREE and v > umax + vtol) or (mode == OFF and v < umax - vtol):
            out.append((abs(v - umax), "train", k, CAPPED))
        elif mode == CAPPED and injected > full + STATE_CURRENT_TOL_A:
            out.append(((injected - full) * umax / net.nominal_voltage_v, "train", k, FREE))
        elif mode == CAPPED and injected < -STATE_CURRENT_TOL_A:
            out.append((-injected * umax / net.nominal_voltage_v, "train", k, OFF))
    return out


def _source_violations(k: int, s: Source, mode: int, r: Reading) -> list[Flip]:
    """A source violates its piece when its characteristic at the solved voltage gives
    another current (sources.characteristic); the repair is the piece it is on there."""
    piece, amps = characteristic(s, r.source_v[k])
    gap = abs(amps - r.source_a[k])
    if piece != mode and gap > STATE_CURRENT_TOL_A:
        return [(gap * max(s.resistance_ohm, 1e-3), "source", k, piece)]
    return []


def _anchor(
    net: SpiceNetlist, state: SpiceState, train_v: tuple[float, ...], *, strict: bool = True
) -> SpiceState | None:
    """Give every part of the circuit a DC path to ground, as the physics would.

    Conductors, conducting sources and capped trains connect; constant-power trains do not.
    A part without a path has every rectifier blocked and no train capped: with only
    constant-power elements it has no operating point, or a spurious one where the losses
    happen to absorb the surplus. Physically its voltage runs up to a regen cap (the FREE
    regenerating train with the highest voltage is capped) or, without regeneration, down
    until a rectifier conducts (the one with the highest no-load voltage). None: impossible.
    With ``strict=False`` a part holding a consuming train under the low-voltage limitation
    is left floating: that load depends on V, so it can hold the level by itself.
    """
    dc = Nodes()
    for x in net.resistors:
        dc.union((x.a,), (x.b,))
    for k, src in enumerate(net.sources):
        if state.source_mode[k] in (S_ON, S_DIS):
            dc.union((src.pos,), (src.neg,))
    for k, t in enumerate(net.trains):
        if t.fed and state.train_mode[k] == CAPPED:
            dc.union((t.cat,), (t.rail,))
    ground = dc.find(("0",))
    modes, source_mode = list(state.train_mode), list(state.source_mode)

    def part_of(*nodes: str) -> set[tuple[str, ...]]:  # the floating parts these nodes are in
        return {dc.find((n,)) for n in nodes} - {ground}

    trains = [(k, t, part_of(t.cat, t.rail)) for k, t in enumerate(net.trains) if t.fed]
    sources = [(k, s, part_of(s.pos, s.neg)) for k, s in enumerate(net.sources)]
    floating = set().union(*(p for *_, p in trains), *(p for *_, p in sources))
    for part in floating:
        regen = [(train_v[k], k) for k, t, p in trains
                 if part in p and t.power_w < 0 and modes[k] == FREE]  # fmt: skip
        diodes = [(*_wake(s), k) for k, s, p in sources
                  if part in p and source_mode[k] == S_OFF and s.can_deliver]  # fmt: skip
        if any(part in p and source_mode[k] in _LIMITS for k, _, p in sources):
            continue  # a source at a limit holds the level with the loads (V = P/I)
        if not strict and any(
            part in p and t.power_w > 0 and t.limit_v and t.limit_f[0] == 0.0
            for _, t, p in trains
        ):  # fmt: skip
            continue
        if regen:
            modes[max(regen, key=lambda r: (not math.isnan(r[0]), r[0]))[1]] = CAPPED
        elif diodes:
            _, piece, k = max(diodes)
            source_mode[k] = piece
        else:
            return None
    return replace(state, train_mode=tuple(modes), source_mode=tuple(source_mode))


def _toggle(state: SpiceState, flips: list[Flip]) -> SpiceState:
    sources, trains = list(state.source_mode), list(state.train_mode)
    for _, what, k, new in flips:
        (sources if what == "source" else trains)[k] = new
    return replace(state, source_mode=tuple(sources), train_mode=tuple(trains))


def run_ngspice(
    netlist: SpiceNetlist, timeout_s: float = 60.0, *, ngspice: str = "ngspice"
) -> dict[str, Any]:
    """Solve ``netlist`` with ngspice (active-set loop over diodes and regen caps).

    Returns the ``solve_snapshot_data`` result shape plus ``ngspice_runs``. Raises
    SolverError when ngspice is missing, fails, finds no operating point, the active set
    does not settle, or a train's voltage collapses below the model floor.
    """
    exe = shutil.which(ngspice)
    if exe is None:
        raise SolverError(f"{ngspice!r} not found on PATH (Debian: apt-get install ngspice)")
    deadline = time.monotonic() + timeout_s
    (state, guess), seen = _predict(netlist, deadline, exe), set[SpiceState]()
    pending: list[SpiceState] = []  # alternatives to the current state, best first
    for rounds in range(1, MAX_ACTIVE_SET_ROUNDS + 1):
        seen.add(state)
        try:
            vec, reading, flips = _solve_state(netlist, state, deadline, exe, guess)
        except NoOperatingPoint:
            pending = [o for o in pending if o not in seen]
            if not pending:
                raise
            state = pending.pop(0)  # a dead end: back to the next alternative
            continue
        low = _collapsed(netlist, vec)
        guess = None if low else vec
        floored = _floored(netlist, reading)
        if not flips and (set(_LIMITS) & set(state.source_mode) or floored):
            vec, reading = _prefer_high_branch(
                netlist, state, vec, reading, deadline=deadline, exe=exe, floored=floored
            )
            low = _collapsed(netlist, vec)
        if not flips:
            if low:
                raise SolverError(f"voltage collapse at train(s) {', '.join(low)}: no solution")
            return result_dict(netlist, state, reading, rounds, residual_a(netlist, state, vec))
        # one flip at a time, the worst first: flipping several at once can step into a
        # state that has no operating point at all (e.g. every rectifier blocked together)
        # depth first: this state's repairs, then the alternatives left over from before
        # a source whose characteristic points past its neighbouring piece (a converter
        # jumping from idle to its limit over the discharge piece) also gets the others
        flips += [(0.0, "source", k, m) for _, what, k, _ in flips if what == "source"
                  for m in (S_DIS, S_ON, S_OFF) if m != state.source_mode[k]
                  and (m != S_DIS or netlist.sources[k].converter)]  # fmt: skip
        options = [_anchor(netlist, _toggle(state, [f]), reading.train_v, strict=strict)
                   for f in flips for strict in (True, False)]  # fmt: skip
        pending = list(dict.fromkeys([*(o for o in options if o is not None), *pending]))
        pending = [o for o in pending if o not in seen]
        if not pending:
            raise SolverError("diode/curtailment active set cycles; no consistent state found")
        state = pending.pop(0)
    raise SolverError(f"active set did not settle in {MAX_ACTIVE_SET_ROUNDS} ngspice runs")


def _solve_state(
    net: SpiceNetlist,
    state: SpiceState,
    deadline: float,
    exe: str,
    guess: dict[str, float] | None,
) -> tuple[dict[str, float], Reading, list[Flip]]:
    """Operating point of one state, its reading and its violations (worst first).

    An answer is accepted only if plausible and if its Kirchhoff/law residual, recomputed
    here, is below RESIDUAL_MAX_A (ngspice can return a point it did not converge on).
    A source at its current limit feeding constant-power loads has two branches; when the
    one Newton found fails the state's conditions, the state is also tried from low.
    """
    vec: dict[str, float] | None = None
    try:
        vec = solve_op(net, state, deadline, exe, guess)
        if guess is not None and _collapsed(net, vec):  # retry cold, from nominal
            vec = solve_op(net, state, deadline, exe)
        if not _plausible(net, vec) or residual_a(net, state, vec) > RESIDUAL_MAX_A:
            vec = None
    except NoOperatingPoint:
        if not set(_LIMITS) & set(state.source_mode):
            raise
    flips = [] if vec is None else _violations(net, state, read_state(net, state, vec))
    if (vec is None or flips) and set(_LIMITS) & set(state.source_mode):
        other = _low_branch(net, state, deadline, exe)
        if other is not None:
            return other[0], other[1], []
    if vec is None:
        raise NoOperatingPoint("ngspice's answer is implausible or does not satisfy the circuit")
    return vec, read_state(net, state, vec), sorted(flips, reverse=True)


def _prefer_high_branch(
    net: SpiceNetlist,
    state: SpiceState,
    vec: dict[str, float],
    reading: Reading,
    *,
    deadline: float,
    exe: str,
    floored: bool = False,
) -> tuple[dict[str, float], Reading]:
    """Of the two branches a state with a source at a limit (or a train on the constant-power
    floor of its limitation table) can have, the high-voltage
    (stable, physical) one: the state is solved again from the nominal start and that
    answer is kept if it is valid and its lowest train voltage is higher."""
    try:
        other = solve_op(net, state, deadline, exe, continuation=False, ramp=floored)
    except NoOperatingPoint:
        return vec, reading
    again = read_state(net, state, other)
    valid = _plausible(net, other) and residual_a(net, state, other) <= RESIDUAL_MAX_A
    if not valid or _violations(net, state, again):
        return vec, reading
    lowest = min((v for v, t in zip(reading.train_v, net.trains, strict=True) if t.fed),
                 default=0.0)  # fmt: skip
    lowest_again = min((v for v, t in zip(again.train_v, net.trains, strict=True) if t.fed),
                       default=0.0)  # fmt: skip
    return (other, again) if lowest_again > lowest + 1e-6 else (vec, reading)


def _floored(net: SpiceNetlist, reading: Reading) -> bool:
    """A consuming train below the first point of a limitation table that keeps some power
    there: its load stays constant-power at low voltage, so a low branch can exist too."""
    return any(t.fed and t.power_w > 0 and t.limit_v and t.limit_f[0] > 0 and v < t.limit_v[0]
               for t, v in zip(net.trains, reading.train_v, strict=True))  # fmt: skip


def _low_branch(
    net: SpiceNetlist, state: SpiceState, deadline: float, exe: str
) -> tuple[dict[str, float], Reading] | None:
    """The state solved from a low start (LOW_START x nominal), if that satisfies it."""
    start = LOW_START * net.nominal_voltage_v
    guess = {f"v({n})": start for n in net.catenary_nodes}
    guess |= {f"v(t{k})": start for k in range(len(net.trains))}
    try:
        vec = solve_op(net, state, deadline, exe, guess, continuation=False)
    except NoOperatingPoint:
        return None
    reading = read_state(net, state, vec)
    ok = _plausible(net, vec) and residual_a(net, state, vec) <= RESIDUAL_MAX_A
    return (vec, reading) if ok and not _violations(net, state, reading) else None


def _predict(
    net: SpiceNetlist, deadline: float, exe: str
) -> tuple[SpiceState, dict[str, float] | None]:
    """Active set guessed from the behavioural predictor (the default one if it fails)."""
    # trains whose limitation keeps power at low voltage make a low branch: ramp up to the
    # demand from a light load so that the predictor follows the high one
    ramp = any(t.power_w > 0 and t.limit_v and t.limit_f[0] > 0 for t in net.trains)
    try:
        vec = solve_op(net, None, deadline, exe, continuation=False, ramp=ramp)
    except NoOperatingPoint:
        return _initial(net), None
    if _collapsed(net, vec) or not _plausible(net, vec):
        return _initial(net), None
    source_v = [volt(vec, s.pos) - volt(vec, s.neg) for s in net.sources]
    if any(characteristic(s, v)[0] in _LIMITS for s, v in zip(net.sources, source_v, strict=True)):
        vec = {}  # the guess may sit on the low branch of a limit: start from nominal instead
    source_mode = tuple(_predicted_piece(s, v) for s, v in zip(net.sources, source_v, strict=True))
    modes, train_v = (
        [],
        tuple(volt(vec, t.cat) - volt(vec, t.rail) for t in net.trains),
    )
    for t, v in zip(net.trains, train_v, strict=True):
        if t.power_w >= 0 or not t.fed or v <= t.max_voltage_v:
            modes.append(FREE)
        else:
            below_zero = t.power_w / v + KNEE_S * (v - t.max_voltage_v) < 0
            modes.append(CAPPED if below_zero else OFF)
    state = _anchor(net, SpiceState(source_mode, tuple(modes)), train_v)
    return (_initial(net), None) if state is None else (state, vec or None)


def _initial(net: SpiceNetlist) -> SpiceState:
    """The default state, anchored: a part whose sources all start idle (a converter, or a
    dead-band substation, beside regenerating trains only) would float."""
    nominal = tuple(net.nominal_voltage_v for _ in net.trains)
    return _anchor(net, net.initial_state(), nominal) or net.initial_state()


def _predicted_piece(s: Source, v: float) -> int:
    """The predictor's piece, with limits replaced by the piece they clip: a source at a
    limit feeding constant-power loads has a second, low branch (V = P/I) that the clipped
    predictor may land on, so limits are left to the exact loop."""
    piece, _ = characteristic(s, v)
    if piece in (S_OUT, S_POUT):
        return S_DIS if s.converter and v < s.discharge_below_v else S_ON
    return S_ON if piece in (S_IN, S_PIN) else piece


def _wake(s: Source) -> tuple[float, int]:
    """Where a blocked or idle source starts delivering as the voltage falls, and how."""
    return (s.discharge_below_v, S_DIS) if s.converter else (s.emf_v, S_ON)


_LIMITS = (S_OUT, S_IN, S_POUT, S_PIN)


def _plausible(net: SpiceNetlist, vec: dict[str, float]) -> bool:
    """False for the absurd answers of a circuit left without a real operating point
    (a part held by current sources only, solved through ngspice's gmin: 1e16 V)."""
    bound = PLAUSIBLE_FACTOR * net.nominal_voltage_v
    return all(abs(v) < bound for k, v in vec.items() if k.startswith("v("))


def _collapsed(net: SpiceNetlist, vec: dict[str, float]) -> list[str]:
    """Trains at or below the floor: a spurious answer of the floored law, or a collapse."""
    return [t.id for t in net.trains
            if t.fed and volt(vec, t.cat) - volt(vec, t.rail) <= net.floor_v]  # fmt: skip
