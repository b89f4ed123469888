"""Independent cross-check of the power solver: export a snapshot to ngspice and read it back.

``snapshot_to_netlist`` compiles a power snapshot (the ``netsim power solve`` input, as a
plain dict) into a :class:`SpiceNetlist`; ``run_ngspice`` solves it with ngspice in batch
mode and returns a result dict of the same shape as ``solve_snapshot_data``.

How the two non-smooth laws are handled (see docs/power-crosscheck.md): ngspice only ever
solves *smooth* circuits. A diode rectifier is either a conducting Thevenin branch or an
open circuit; a regenerating train is either a constant-power source I = P/V or, when
curtailed, an ideal voltage source at its max_voltage_v. A small active-set loop in Python
toggles these states until every complementarity condition holds, so the final answer is
exact up to ngspice's Newton tolerance (options below), with no knee or smoothing error.
"""

from __future__ import annotations

import itertools
import math
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from netsim.errors import InputError, SolverError

__all__ = [
    "NGSPICE_OPTIONS",
    "SpiceNetlist",
    "SpiceState",
    "max_deviations",
    "parse_ascii_raw",
    "random_snapshot",
    "run_ngspice",
    "snapshot_to_netlist",
    "solve_with_ngspice",
]

#: Newton tolerances handed to ngspice, tightest first: its defaults (reltol 1e-3) are far
#: too loose for a cross-check. Near-zero segments (two points a few metres apart) make the
#: tightest setting unreachable in floating point; then the next one is tried. Newton's
#: last step is quadratic, so even reltol=1e-9 leaves errors far below 1e-9; the achieved
#: accuracy is measured, not assumed (``ngspice_residual_a`` in the result).
NGSPICE_OPTIONS = (
    "reltol=1e-12 vntol=1e-9 abstol=1e-9 itl1=500",
    "reltol=1e-10 vntol=1e-7 abstol=1e-6 itl1=500",
    "reltol=1e-9 vntol=1e-6 abstol=1e-6 itl1=1000",
)
#: Active-set tolerances: a state violates its law only beyond these.
STATE_VOLTAGE_TOL = 1e-9  # relative to the nominal voltage
STATE_CURRENT_TOL_A = 1e-6
MAX_ACTIVE_SET_ROUNDS = 60
#: Constant-power sources divide by max(V, floor): keeps Newton away from V = 0; an answer
#: below the floor is reported as voltage collapse, never returned.
FLOOR_FRACTION = 0.05
#: Conductance (S) of the regen cap in the behavioural predictor: V may overshoot Umax by
#: at most |P| / (Umax * KNEE_S) there (~0.3 V for 4 MW); the exact circuits remove it.
KNEE_S = 1e3
#: train power fractions of the continuation used when Newton fails from the nominal start
CONTINUATION = (0.25, 0.5, 0.75)


@dataclass(frozen=True, slots=True)
class _Source:
    id: str
    kind: str  # "substation" or "storage"
    pos: str
    neg: str
    emf_v: float
    resistance_ohm: float
    reversible: bool


@dataclass(frozen=True, slots=True)
class _Train:
    id: str
    cat: str
    rail: str
    power_w: float
    max_voltage_v: float
    min_voltage_v: float  # full power at and above (low-voltage limitation)
    zero_power_voltage_v: float  # no power at and below; linear in between
    limitation: bool
    fed: bool  # False: in a section without any source (not in the circuit)


@dataclass(frozen=True, slots=True)
class _Resistor:
    a: str
    b: str
    ohm: float
    layer: str = "c"  # "c" catenary side, "r" rail side (for the split of the losses)


FREE, CAPPED, OFF = 0, 1, 2  # regenerating train modes: I = P/V, V = Umax, I = 0


@dataclass(frozen=True, slots=True)
class SpiceState:
    """The active set: which diode rectifiers conduct; each train's mode (FREE/CAPPED/OFF).

    A regenerating train is FREE (full power, V <= Umax), CAPPED (curtailed, V = Umax) or OFF
    (all its power curtailed, V >= Umax): the box complementarity of curtailment.
    """

    conducting: tuple[bool, ...]
    train_mode: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class SpiceNetlist:
    """A snapshot compiled for ngspice; ``render(state)`` gives the netlist text."""

    title: str
    resistors: tuple[_Resistor, ...]
    sources: tuple[_Source, ...]
    trains: tuple[_Train, ...]
    catenary_nodes: frozenset[str]
    nominal_voltage_v: float

    @property
    def floor_v(self) -> float:
        return FLOOR_FRACTION * self.nominal_voltage_v

    def initial_state(self) -> SpiceState:
        return SpiceState((True,) * len(self.sources), (FREE,) * len(self.trains))

    @property
    def text(self) -> str:
        """The netlist for the initial active set (every rectifier on, no train capped)."""
        return self.render(self.initial_state())

    def render(
        self,
        state: SpiceState | None,
        *,
        options: str = NGSPICE_OPTIONS[0],
        guess: dict[str, float] | None = None,
        power_scale: float = 1.0,
        rawfile: str = "result.raw",
    ) -> str:
        """Netlist text for one active set, or with ``state=None`` the behavioural predictor.

        The predictor has every law in one circuit (diodes as I = max(0, (E - V)/R), regen
        caps as a conductance KNEE_S above Umax): its answer is only used to guess the
        active set, which the exact circuits then confirm or correct.
        """
        lines = [f"* {self.title}", f".options {options}"]
        lines += [f"R{k} {r.a} {r.b} {r.ohm:.17g}" for k, r in enumerate(self.resistors)]
        nodeset = {n: self.nominal_voltage_v for n in self.catenary_nodes}
        for k, s in enumerate(self.sources):
            lines.append(f"* {s.kind} {s.id}")
            on = s.reversible or state is None or state.conducting[k]
            if not on:
                continue  # blocked diode rectifier: an open circuit
            if state is None and not s.reversible:
                v, g = _vdiff(s.pos, s.neg), 1.0 / max(s.resistance_ohm, 1e-6)
                lines.append(f"BD{k} {s.neg} {s.pos} I = max(0, ({s.emf_v:.17g} - {v}) * {g:.17g})")
            elif s.resistance_ohm > 0:
                lines.append(f"VS{k} s{k} {s.neg} DC {s.emf_v:.17g}")
                lines.append(f"RS{k} s{k} {s.pos} {s.resistance_ohm:.17g}")
                nodeset[f"s{k}"] = s.emf_v
            else:
                lines.append(f"VS{k} {s.pos} {s.neg} DC {s.emf_v:.17g}")
        for k, t in enumerate(self.trains):
            if not t.fed:
                lines.append(f"* train {t.id}: unfed (its section has no source)")
                continue
            mode = FREE if state is None else state.train_mode[k]
            lines += [
                f"* train {t.id}",
                f"VM{k} {t.cat} t{k} DC 0",
                self._train_line(k, t, mode, state is None, power_scale),
            ]
            nodeset[f"t{k}"] = self.nominal_voltage_v
        for n, start in nodeset.items():  # warm start from the previous operating point
            nodeset[n] = (guess or {}).get(f"v({n})", start)
        lines.append(".nodeset " + " ".join(f"V({n})={v:.17g}" for n, v in sorted(nodeset.items())))
        lines += [".control", "set filetype=ascii", "op", f"write {rawfile}", "quit 0"]
        lines += [".endc", ".end", ""]
        return "\n".join(lines)

    def _train_line(self, k: int, t: _Train, mode: int, predictor: bool, scale: float) -> str:
        if mode == CAPPED:
            return f"VC{k} t{k} {t.rail} DC {t.max_voltage_v:.17g}"
        if mode == OFF:
            return f"IT{k} t{k} {t.rail} DC 0"
        v = _vdiff(f"t{k}", t.rail)
        law = f"{scale * t.power_w:.17g} / max({v}, {self.floor_v})"
        u0, u1 = t.zero_power_voltage_v, t.min_voltage_v
        if t.power_w > 0 and t.limitation and u1 > u0:  # linear from 1 at u1 to 0 at u0
            law += f" * min(1, max(0, ({v} - {u0:.17g}) / {u1 - u0:.17g}))"
        if predictor and t.power_w < 0:
            law = f"min(0, {law} + {KNEE_S} * max(0, {v} - {t.max_voltage_v:.17g}))"
        return f"BT{k} t{k} {t.rail} I = {law}"


def _vdiff(a: str, b: str) -> str:
    return f"V({a})" if b == "0" else f"V({a},{b})"


# --------------------------------------------------------------------------- compile

#: snapshot keys the export models; any other key (or a non-default value of the keys in
#: _DEFAULT_ONLY) is a feature of the solver that this cross-check does not reproduce.
_MODELLED = {
    "substations": {"id", "position_m", "conductors", "no_load_voltage_v",
                    "internal_resistance_ohm", "reversible"},
    "paralleling_posts": {"id", "position_m", "conductors", "resistance_ohm",
                          "rail_resistance_ohm", "bond_rails"},
    "section_gaps": {"conductor", "position_m"},
    "storage": {"id", "position_m", "conductors", "series_resistance_ohm",
                "open_circuit_voltage_v"},
    "trains": {"id", "conductor", "position_m", "power_w", "max_voltage_v", "min_voltage_v",
               "zero_power_voltage_v"},
}  # fmt: skip
_DEFAULT_ONLY: dict[str, Any] = {"max_current_a": None, "max_return_current_a": None,
    "model": "thevenin", "control": "passive", "onboard_storage_max_w": 0.0}  # fmt: skip


def _need(obj: Any, key: str, path: str, kind: type = float, default: Any = ...) -> Any:
    if not isinstance(obj, dict) or (key not in obj and default is ...):
        raise InputError.single(None, f"{path}.{key}" if path else key, "is required")
    value = obj.get(key, default)
    if value is default and default is not ...:
        return value
    ok = isinstance(value, kind) or (kind is float and isinstance(value, int))
    if not ok or isinstance(value, bool) is not (kind is bool):
        raise InputError.single(None, f"{path}.{key}", f"expected {kind.__name__}, got {value!r}")
    return float(value) if kind is float else value


def _check_modelled(data: dict[str, Any]) -> None:
    for group, keys in _MODELLED.items():
        for i, item in enumerate(data.get(group) or []):
            for key, value in item.items():
                if key not in keys and not (key in _DEFAULT_ONLY and value == _DEFAULT_ONLY[key]):
                    raise SolverError(
                        f"{group}[{i}].{key} = {value!r} is not modelled by the SPICE export"
                    )


class _Nodes:
    """Union-find over node keys: zero-resistance connections share one SPICE node."""

    def __init__(self) -> None:
        self.parent: dict[tuple[Any, ...], tuple[Any, ...]] = {}

    def find(self, key: tuple[Any, ...]) -> tuple[Any, ...]:
        self.parent.setdefault(key, key)
        while self.parent[key] != key:
            self.parent[key] = self.parent[self.parent[key]]
            key = self.parent[key]
        return key

    def union(self, a: tuple[Any, ...], b: tuple[Any, ...]) -> None:
        self.parent[self.find(a)] = self.find(b)


@dataclass
class _Compiler:
    """Keys: ("c", cond, x, "l"|"r") catenary either side of a point (split at a section
    gap), ("r", cond, x) rail, ("bus", post, layer) the busbar of a resistive post."""

    lengths: dict[str, float]
    ohm_per_km: dict[tuple[str, str], float]
    gaps: set[tuple[str, float]]
    nodes: _Nodes
    branches: list[tuple[tuple[Any, ...], tuple[Any, ...], float, str]]

    def at(self, layer: str, cond: str, x: float) -> list[tuple[Any, ...]]:
        """Keys at a point: both catenary sides (a feed or tie at a gap bridges it)."""
        if layer == "r":
            return [("r", cond, x)]
        if (cond, x) in self.gaps:
            return [("c", cond, x, "l"), ("c", cond, x, "r")]
        return [("c", cond, x, "l")]

    def build_conductors(self, points: dict[str, set[float]]) -> None:
        for cid, pts in points.items():
            ordered = sorted(pts | {0.0, self.lengths[cid]})
            for x in ordered:
                self.nodes.find(("r", cid, x))
                if (cid, x) not in self.gaps:
                    self.nodes.union(("c", cid, x, "l"), ("c", cid, x, "r"))
            for a, b in itertools.pairwise(ordered):
                for layer, ka, kb in (("c", ("c", cid, a, "r"), ("c", cid, b, "l")),
                                      ("r", ("r", cid, a), ("r", cid, b))):  # fmt: skip
                    ohm = self.ohm_per_km[(layer, cid)] * (b - a) / 1000.0
                    if ohm > 0:
                        self.branches.append((ka, kb, ohm, layer))
                    else:
                        self.nodes.union(ka, kb)

    def tie(self, keys: list[tuple[Any, ...]], ohm: float, bus: tuple[Any, ...]) -> None:
        if ohm > 0:
            self.branches += [(k, bus, ohm, bus[2]) for k in keys]
        else:
            for k in keys[1:]:
                self.nodes.union(keys[0], k)


def snapshot_to_netlist(data: dict[str, Any]) -> SpiceNetlist:
    """Compile a snapshot dict into a :class:`SpiceNetlist` (nodes exact, ties shared).

    Defaults follow the solver's snapshot format (docs/power.md): max_voltage_v 1.3 x
    nominal, min_voltage_v 2/3 x nominal, zero_power_voltage_v 1/3 x nominal.
    """
    _check_modelled(data)
    nominal = _need(data, "nominal_voltage_v", "")
    comp = _Compiler({}, {}, set(), _Nodes(), [])
    for i, c in enumerate(data.get("conductors") or []):
        cid = _need(c, "id", f"conductors[{i}]", str)
        comp.lengths[cid] = _need(c, "length_m", f"conductors[{i}]")
        comp.ohm_per_km[("c", cid)] = _need(c, "catenary_ohm_per_km", f"conductors[{i}]")
        comp.ohm_per_km[("r", cid)] = _need(c, "rail_ohm_per_km", f"conductors[{i}]")
    points: dict[str, set[float]] = {cid: set() for cid in comp.lengths}

    def place(path: str, cond: Any, pos: float) -> None:
        if cond not in comp.lengths:
            raise InputError.single(None, path, f"unknown conductor {cond!r}")
        if not 0 <= pos <= comp.lengths[cond]:
            raise InputError.single(
                None, path, f"position {pos} m outside 0..{comp.lengths[cond]} m"
            )
        points[cond].add(pos)

    for i, g in enumerate(data.get("section_gaps") or []):
        cond, pos = (
            _need(g, "conductor", f"section_gaps[{i}]", str),
            _need(g, "position_m", f"section_gaps[{i}]"),
        )
        place(f"section_gaps[{i}]", cond, pos)
        comp.gaps.add((cond, pos))
    fixed = []
    for group in ("substations", "paralleling_posts", "storage"):
        for i, item in enumerate(data.get(group) or []):
            path = f"{group}[{i}]"
            pos, conds = _need(item, "position_m", path), _need(item, "conductors", path, list)
            for cond in conds:
                place(f"{path}.conductors", cond, pos)
            fixed.append((group, i, path, pos, conds, item))
    for i, t in enumerate(data.get("trains") or []):
        path = f"trains[{i}]"
        place(f"{path}.conductor", _need(t, "conductor", path, str), _need(t, "position_m", path))
    comp.build_conductors(points)
    sources = _ties_and_sources(comp, fixed)
    return _finish(comp, data, nominal, sources)


RawSource = tuple[str, str, tuple[Any, ...], tuple[Any, ...], float, float, bool]


def _ties_and_sources(
    comp: _Compiler, fixed: list[tuple[str, int, str, float, list[str], dict[str, Any]]]
) -> list[RawSource]:
    """Apply post ties (exact, or a star of resistors to a post busbar); list the sources."""
    sources: list[RawSource] = []
    for group, i, path, pos, conds, item in fixed:
        if group == "paralleling_posts":
            ohms = {"c": _need(item, "resistance_ohm", path, float, 0.0),
                    "r": _need(item, "rail_resistance_ohm", path, float, 0.0)}  # fmt: skip
            layers = "cr" if _need(item, "bond_rails", path, bool, True) else "c"
            for layer in layers:
                keys = [k for cond in conds for k in comp.at(layer, cond, pos)]
                comp.tie(keys, ohms[layer], ("bus", i, layer))
            continue
        for layer in "cr":  # a busbar: every listed conductor, zero resistance
            comp.tie([k for cond in conds for k in comp.at(layer, cond, pos)], 0.0, ())
        sub = group == "substations"
        sources.append((
            _need(item, "id", path, str), "substation" if sub else "storage",
            comp.at("c", conds[0], pos)[0], comp.at("r", conds[0], pos)[0],
            _need(item, "no_load_voltage_v" if sub else "open_circuit_voltage_v", path),
            _need(item, "internal_resistance_ohm" if sub else "series_resistance_ohm", path),
            _need(item, "reversible", path, bool, False) if sub else True,
        ))  # fmt: skip
    return sources


def _finish(
    comp: _Compiler, data: dict[str, Any], nominal: float, raw: list[RawSource]
) -> SpiceNetlist:
    """Name the nodes (one ground per island), locate the trains, mark unfed ones."""
    find = comp.nodes.find
    fed = _Nodes()  # islands through conductors and sources only: which trains are fed
    for a, b, *_ in comp.branches:
        fed.union(find(a), find(b))
    for _, _, pos, neg, *_ in raw:
        fed.union(find(pos), find(neg))
    sourced = {fed.find(find(pos)) for _, _, pos, *_ in raw}
    top = {k: data.get(k) for k in ("max_voltage_v", "min_voltage_v", "zero_power_voltage_v")}
    defaults = {"max_voltage_v": 1.3 * nominal, "min_voltage_v": 2 / 3 * nominal,
                "zero_power_voltage_v": nominal / 3}  # fmt: skip
    located = []
    for i, t in enumerate(data.get("trains") or []):
        x = float(t["position_m"])  # at a section gap: on its higher-chainage side
        cat, rail = find(("c", t["conductor"], x, "r")), find(("r", t["conductor"], x))
        is_fed = fed.find(cat) == fed.find(rail) and fed.find(cat) in sourced
        law = {k: float(t.get(k) or top[k] or defaults[k]) for k in defaults}
        located.append((i, t, cat, rail, is_fed, law))
        if is_fed:
            fed.union(cat, rail)
    names = _name_nodes(comp, fed)
    trains = tuple(
        _Train(id=_need(t, "id", f"trains[{i}]", str), cat=names[cat], rail=names[rail],
               power_w=_need(t, "power_w", f"trains[{i}]"), max_voltage_v=law["max_voltage_v"],
               min_voltage_v=law["min_voltage_v"], zero_power_voltage_v=law["zero_power_voltage_v"],
               limitation=bool(data.get("low_voltage_limitation", True)), fed=is_fed)
        for i, t, cat, rail, is_fed, law in located
    )  # fmt: skip
    sources = tuple(
        _Source(sid, kind, names[find(pos)], names[find(neg)], emf, ohm, rev)
        for sid, kind, pos, neg, emf, ohm, rev in raw
    )
    resistors = tuple(
        _Resistor(names[find(a)], names[find(b)], ohm, layer)
        for a, b, ohm, layer in comp.branches
        if find(a) != find(b)
    )
    cat_nodes = frozenset(n for n in names.values() if n.startswith("c"))
    return SpiceNetlist("netsim power snapshot", resistors, sources, trains, cat_nodes, nominal)


def _name_nodes(comp: _Compiler, island: _Nodes) -> dict[tuple[Any, ...], str]:
    """SPICE names of the union-find roots; one rail node per island is the ground "0".

    Naming several islands' rails "0" joins them at a single node only, which carries no
    current (no loop closes through it), so each island just gets its own reference.
    """
    roots = {comp.nodes.find(k) for k in list(comp.nodes.parent)}
    # rail roots first, so that an island is grounded on a rail whenever it has one
    ordered = sorted(roots, key=lambda r: (r[0] != "r", repr(r)))
    names: dict[tuple[Any, ...], str] = {}
    grounded: set[tuple[Any, ...]] = set()
    for root in ordered:
        isl = island.find(root)
        if isl not in grounded:
            grounded.add(isl)
            names[root] = "0"
        else:
            catenary = root[0] == "c" or (root[0] == "bus" and root[2] == "c")
            names[root] = f"{'c' if catenary else 'r'}{len(names)}"
    return names


# --------------------------------------------------------------------------- run


def parse_ascii_raw(text: str) -> dict[str, float]:
    """Vectors of an ngspice ASCII rawfile with one point (an operating point), by name."""
    head, sep, values = text.partition("Values:")
    if not sep:
        raise SolverError("ngspice rawfile has no Values section")
    names: list[str] = []
    in_vars = False
    for line in head.splitlines():
        if line.startswith("Variables:"):
            in_vars = True
        elif in_vars and line.strip():
            names.append(line.split()[1].lower())
    numbers = values.split()[1:]  # the first token is the point index
    if len(numbers) != len(names):
        raise SolverError(f"ngspice rawfile: {len(names)} variables but {len(numbers)} values")
    return {n: float(v) for n, v in zip(names, numbers, strict=True)}


def _ngspice_op(
    net: SpiceNetlist,
    state: SpiceState | None,
    deadline: float,
    exe: str,
    guess: dict[str, float] | None = None,
) -> dict[str, float]:
    """One operating point. When Newton fails from the given start, continuation: the
    train powers are ramped up (CONTINUATION steps), each solve starting the next."""
    try:
        return _ngspice_ladder(net, state, deadline, exe, guess=guess, scale=1.0)
    except _NoOperatingPoint:
        for scale in CONTINUATION:
            guess = _ngspice_ladder(net, state, deadline, exe, guess=guess, scale=scale)
        return _ngspice_ladder(net, state, deadline, exe, guess=guess, scale=1.0)


def _ngspice_ladder(
    net: SpiceNetlist,
    state: SpiceState | None,
    deadline: float,
    exe: str,
    *,
    guess: dict[str, float] | None,
    scale: float,
) -> dict[str, float]:
    """One ngspice solve, relaxing the Newton tolerances only when ngspice must."""
    failure = SolverError("no ngspice run")
    for options in NGSPICE_OPTIONS:
        left = deadline - time.monotonic()
        if left <= 0:
            raise SolverError("the ngspice cross-check ran out of its time budget")
        text = net.render(state, options=options, guess=guess, power_scale=scale)
        try:
            return _ngspice_once(text, left, exe)
        except _NoOperatingPoint as exc:
            failure = exc
    raise failure


class _NoOperatingPoint(SolverError):
    pass


def _ngspice_once(netlist_text: str, timeout_s: float, exe: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="netsim-spice-") as tmp:
        cir = Path(tmp) / "snapshot.cir"
        cir.write_text(netlist_text)
        try:
            proc = subprocess.run(
                [exe, "-n", "-b", str(cir)],
                cwd=tmp, capture_output=True, text=True, timeout=timeout_s, check=True,
            )  # fmt: skip
        except subprocess.TimeoutExpired as exc:
            raise SolverError(f"ngspice did not finish within {timeout_s:.1f} s") from exc
        except subprocess.CalledProcessError as exc:
            raise SolverError(
                f"ngspice failed (exit {exc.returncode}): {exc.stderr[-800:]}"
            ) from exc
        raw = Path(tmp) / "result.raw"
        log = proc.stdout + proc.stderr
        if not raw.exists() or "simulation(s) aborted" in log or "solution failed" in log:
            raise _NoOperatingPoint(f"ngspice found no operating point: {log[-600:]}")
        return parse_ascii_raw(raw.read_text())


def _volt(vec: dict[str, float], node: str) -> float:
    """Node voltage; NaN for a node that only a blocked rectifier touched (left floating)."""
    return 0.0 if node == "0" else vec.get(f"v({node})", math.nan)


@dataclass(frozen=True, slots=True)
class _Reading:
    source_v: tuple[float, ...]
    source_a: tuple[float, ...]  # out of the source into the catenary
    train_v: tuple[float, ...]
    train_a: tuple[float, ...]  # consumer frame: from catenary into the train
    losses_w: dict[str, float]  # Joule losses of the catenary ("c") and rail ("r") side


def _read(net: SpiceNetlist, state: SpiceState, vec: dict[str, float]) -> _Reading:
    src_a = tuple(
        -vec[f"i(vs{k})"] if (s.reversible or state.conducting[k]) else 0.0
        for k, s in enumerate(net.sources)
    )
    return _Reading(
        source_v=tuple(_volt(vec, s.pos) - _volt(vec, s.neg) for s in net.sources),
        source_a=src_a,
        train_v=tuple(_volt(vec, t.cat) - _volt(vec, t.rail) if t.fed else 0.0 for t in net.trains),
        train_a=tuple(vec[f"i(vm{k})"] if t.fed else 0.0 for k, t in enumerate(net.trains)),
        losses_w={
            layer: math.fsum(
                (_volt(vec, x.a) - _volt(vec, x.b)) ** 2 / x.ohm
                for x in net.resistors
                if x.layer == layer
            )
            for layer in "cr"
        },
    )


Flip = tuple[float, str, int, int]  # (violation in volts, "source"/"train", index, new mode)


def _violations(net: SpiceNetlist, state: SpiceState, r: _Reading) -> list[Flip]:
    """Every broken complementarity condition, with the state that would repair it."""
    vtol = STATE_VOLTAGE_TOL * net.nominal_voltage_v
    out: list[Flip] = []
    for k, s in enumerate(net.sources):
        if s.reversible:
            continue
        if state.conducting[k] and r.source_a[k] < -STATE_CURRENT_TOL_A:
            out.append((-r.source_a[k] * max(s.resistance_ohm, 1e-3), "source", k, 0))
        elif not state.conducting[k] and r.source_v[k] < s.emf_v - vtol:
            out.append((s.emf_v - r.source_v[k], "source", k, 1))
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
    dc = _Nodes()
    for x in net.resistors:
        dc.union((x.a,), (x.b,))
    for k, src in enumerate(net.sources):
        if src.reversible or state.conducting[k]:
            dc.union((src.pos,), (src.neg,))
    for k, t in enumerate(net.trains):
        if t.fed and state.train_mode[k] == CAPPED:
            dc.union((t.cat,), (t.rail,))
    ground = dc.find(("0",))
    modes, conducting = list(state.train_mode), list(state.conducting)
    floating = {dc.find((s.pos,)) for s in net.sources} - {ground}
    floating |= {dc.find((t.cat,)) for t in net.trains if t.fed} - {ground}
    for part in floating:
        regen = [(train_v[k], k) for k, t in enumerate(net.trains) if t.fed and t.power_w < 0
                 and modes[k] == FREE and dc.find((t.cat,)) == part]  # fmt: skip
        diodes = [(s.emf_v, k) for k, s in enumerate(net.sources) if dc.find((s.pos,)) == part]
        if not strict and any(
            t.fed and t.power_w > 0 and t.limitation and t.min_voltage_v > t.zero_power_voltage_v
            and dc.find((t.cat,)) == part for t in net.trains
        ):  # fmt: skip
            continue
        if regen:
            modes[max(regen, key=lambda r: (not math.isnan(r[0]), r[0]))[1]] = CAPPED
        elif diodes:
            conducting[max(diodes)[1]] = True
        else:
            return None
    return replace(state, train_mode=tuple(modes), conducting=tuple(conducting))


def _toggle(state: SpiceState, flips: list[Flip]) -> SpiceState:
    cond, modes = list(state.conducting), list(state.train_mode)
    for _, what, k, new in flips:
        if what == "source":
            cond[k] = bool(new)
        else:
            modes[k] = new
    return replace(state, conducting=tuple(cond), train_mode=tuple(modes))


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
            vec = _ngspice_op(netlist, state, deadline, exe, guess)
            if guess is not None and _collapsed(netlist, vec):  # retry cold, from nominal
                vec = _ngspice_op(netlist, state, deadline, exe)
        except _NoOperatingPoint:
            pending = [o for o in pending if o not in seen]
            if not pending:
                raise
            state = pending.pop(0)  # a dead end: back to the next alternative
            continue
        low = _collapsed(netlist, vec)
        guess = None if low else vec
        reading = _read(netlist, state, vec)
        flips = sorted(_violations(netlist, state, reading), reverse=True)
        if not flips:
            if low:
                raise SolverError(f"voltage collapse at train(s) {', '.join(low)}: no solution")
            return _result(netlist, state, reading, rounds, _residual_a(netlist, state, vec))
        # one flip at a time, the worst first: flipping several at once can step into a
        # state that has no operating point at all (e.g. every rectifier blocked together)
        # depth first: this state's repairs, then the alternatives left over from before
        options = [_anchor(netlist, _toggle(state, [f]), reading.train_v, strict=strict)
                   for f in flips for strict in (True, False)]  # fmt: skip
        pending = list(dict.fromkeys([*(o for o in options if o is not None), *pending]))
        pending = [o for o in pending if o not in seen]
        if not pending:
            raise SolverError("diode/curtailment active set cycles; no consistent state found")
        state = pending.pop(0)
    raise SolverError(f"active set did not settle in {MAX_ACTIVE_SET_ROUNDS} ngspice runs")


def _predict(
    net: SpiceNetlist, deadline: float, exe: str
) -> tuple[SpiceState, dict[str, float] | None]:
    """Active set guessed from the behavioural predictor (the default one if it fails)."""
    try:
        vec = _ngspice_ladder(net, None, deadline, exe, guess=None, scale=1.0)
    except _NoOperatingPoint:
        return net.initial_state(), None
    if _collapsed(net, vec):
        return net.initial_state(), None
    conducting = tuple(
        s.reversible or s.emf_v > _volt(vec, s.pos) - _volt(vec, s.neg) for s in net.sources
    )
    modes, train_v = [], tuple(_volt(vec, t.cat) - _volt(vec, t.rail) for t in net.trains)
    for t, v in zip(net.trains, train_v, strict=True):
        if t.power_w >= 0 or not t.fed or v <= t.max_voltage_v:
            modes.append(FREE)
        else:
            below_zero = t.power_w / v + KNEE_S * (v - t.max_voltage_v) < 0
            modes.append(CAPPED if below_zero else OFF)
    state = _anchor(net, SpiceState(conducting, tuple(modes)), train_v)
    return (net.initial_state(), None) if state is None else (state, vec)


def _collapsed(net: SpiceNetlist, vec: dict[str, float]) -> list[str]:
    """Trains at or below the floor: a spurious answer of the floored law, or a collapse."""
    return [t.id for t in net.trains
            if t.fed and _volt(vec, t.cat) - _volt(vec, t.rail) <= net.floor_v]  # fmt: skip


def _free_law_a(t: _Train, v: float, floor_v: float) -> float:
    """The FREE train law in Python: the same formula as the B-source, for the residual."""
    u0, u1 = t.zero_power_voltage_v, t.min_voltage_v
    lam = (
        min(1.0, max(0.0, (v - u0) / (u1 - u0)))
        if t.power_w > 0 and t.limitation and u1 > u0
        else 1.0
    )
    return t.power_w * lam / max(v, floor_v)


def _residual_a(net: SpiceNetlist, state: SpiceState, vec: dict[str, float]) -> float:
    """Largest Kirchhoff/element-law mismatch (A) of ngspice's answer, recomputed here."""
    kcl: dict[str, float] = {}

    def flow(a: str, b: str, amps: float) -> None:  # ``amps`` leave node a, enter node b
        kcl[a] = kcl.get(a, 0.0) - amps
        kcl[b] = kcl.get(b, 0.0) + amps

    for x in net.resistors:
        flow(x.a, x.b, (_volt(vec, x.a) - _volt(vec, x.b)) / x.ohm)
    law = [0.0]
    for k, s in enumerate(net.sources):
        if s.reversible or state.conducting[k]:
            amps = -vec[f"i(vs{k})"]  # out of the source into its positive busbar
            flow(s.neg, s.pos, amps)
            if s.resistance_ohm > 0:
                v = _volt(vec, s.pos) - _volt(vec, s.neg)
                law.append(abs(amps - (s.emf_v - v) / s.resistance_ohm))
    for k, t in enumerate(net.trains):
        if not t.fed:
            continue
        amps, v = vec[f"i(vm{k})"], _volt(vec, t.cat) - _volt(vec, t.rail)
        flow(t.cat, t.rail, amps)
        if state.train_mode[k] == FREE:
            law.append(abs(amps - _free_law_a(t, v, net.floor_v)))
    kcl.pop("0", None)  # ground closes each island's balance
    return max([*law, *(abs(x) for x in kcl.values())])


def _result(
    net: SpiceNetlist, state: SpiceState, r: _Reading, rounds: int, residual_a: float
) -> dict[str, Any]:
    trains = [_train_row(t, state.train_mode[k], r.train_v[k], r.train_a[k])
              for k, t in enumerate(net.trains)]  # fmt: skip
    groups: dict[str, list[dict[str, Any]]] = {"substation": [], "storage": []}
    for k, s in enumerate(net.sources):
        v, i = r.source_v[k], r.source_a[k]
        row: dict[str, Any] = {"id": s.id, "voltage_v": v, "current_a": i}
        row["power_w"] = v * i if i else 0.0
        if s.kind == "substation":
            row["conducting"] = s.reversible or state.conducting[k]
            row["binding"] = "conducting" if row["conducting"] else "blocked"
        groups[s.kind].append(row)
    losses = r.losses_w["c"] + r.losses_w["r"]
    delivered = math.fsum(row["power_w"] for g in groups.values() for row in g)
    consumed = math.fsum(row["power_w"] for row in trains)
    return {
        "converged": True, "status": "ok", "message": "", "iterations": rounds,
        "trains": trains, "substations": groups["substation"], "storage": groups["storage"],
        "losses_w": losses, "losses_catenary_w": r.losses_w["c"], "losses_rail_w": r.losses_w["r"],
        "balance_error_w": delivered - consumed - losses,
        "ngspice_runs": rounds, "ngspice_residual_a": residual_a,
    }  # fmt: skip


def _train_row(t: _Train, mode: int, v: float, i: float) -> dict[str, Any]:
    limited = t.fed and t.power_w > 0 and t.limitation and v < t.min_voltage_v
    binding = "free" if mode == FREE else "max_voltage"
    binding = "unfed" if not t.fed else "low_voltage_limitation" if limited else binding
    return {"id": t.id, "voltage_v": v, "current_a": i, "power_w": v * i,
            "requested_w": t.power_w, "curtailed_w": max(0.0, v * i - t.power_w) if mode else 0.0,
            "limited": limited, "unfed": not t.fed, "binding": binding}  # fmt: skip


def solve_with_ngspice(data: dict[str, Any], *, timeout_s: float = 60.0) -> dict[str, Any]:
    """``snapshot_to_netlist`` then ``run_ngspice``: the independent twin of the solver."""
    return run_ngspice(snapshot_to_netlist(data), timeout_s)


# --------------------------------------------------------------------------- random cases


def random_snapshot(rng: np.random.Generator, *, load_scale: float = 1.0) -> dict[str, Any]:
    """A random 3 kV snapshot for cross-checks (every conductor fed by a substation).

    1-3 conductors, 1-4 substations (diode or reversible), 0-3 paralleling posts, 0-2
    storage units, 1-8 trains consuming or regenerating 0.3-3 MW (times ``load_scale``;
    2-3 reaches the low-voltage limitation); max_voltage_v is drawn low enough that regen
    curtailment and blocking diodes both occur in a fair share of the cases.
    """
    n_cond = int(rng.integers(1, 4))
    line_m = float(rng.uniform(10e3, 40e3))
    conductors: list[dict[str, Any]] = [
        {"id": f"track{c + 1}", "length_m": line_m * (1 if c == 0 else float(rng.uniform(0.6, 1))),
         "catenary_ohm_per_km": float(rng.uniform(0.03, 0.06)),
         "rail_ohm_per_km": 0.0 if rng.random() < 0.25 else float(rng.uniform(0.008, 0.02))}
        for c in range(n_cond)
    ]  # fmt: skip
    short_m = float(min(c["length_m"] for c in conductors))

    def subset(pos: float, at_least: int) -> list[str]:
        ids = [c["id"] for c in conductors if c["length_m"] >= pos]
        k = int(rng.integers(min(at_least, len(ids)), len(ids) + 1))
        return sorted(rng.choice(ids, size=max(k, 1), replace=False).tolist())

    subs: list[dict[str, Any]] = []
    n_subs = int(rng.integers(1, 5))
    for i in range(n_subs):  # spread along the line, so that most cases are feasible
        pos = float(rng.uniform(i, i + 1) * (short_m if i == 0 else line_m) / n_subs)
        subs.append({"id": f"SS{i + 1}", "position_m": pos, "conductors": subset(pos, 1),
                     "no_load_voltage_v": float(rng.uniform(3500, 3700)),
                     "internal_resistance_ohm": float(rng.uniform(0.05, 0.15)),
                     "reversible": bool(rng.random() < 0.35)})  # fmt: skip
    for c in conductors:  # every conductor fed by at least one substation
        if not any(c["id"] in s["conductors"] for s in subs):
            s = next(s for s in subs if s["position_m"] <= c["length_m"])
            s["conductors"] = sorted([*s["conductors"], c["id"]])
    posts: list[dict[str, Any]] = []
    for i in range(int(rng.integers(0, 4)) if n_cond > 1 else 0):
        pos = float(rng.uniform(0, short_m))
        posts.append({"id": f"PP{i + 1}", "position_m": pos, "conductors": subset(pos, 2)})
    storage: list[dict[str, Any]] = []
    for i in range(int(rng.integers(0, 3))):
        pos = float(rng.uniform(0, line_m))
        storage.append({"id": f"ESS{i + 1}", "position_m": pos, "conductors": subset(pos, 1),
                        "open_circuit_voltage_v": float(rng.uniform(3550, 3750)),
                        "series_resistance_ohm": float(rng.uniform(0.1, 0.5))})  # fmt: skip
    trains: list[dict[str, Any]] = []
    for i in range(int(rng.integers(1, 9))):
        c = conductors[int(rng.integers(n_cond))]
        power_w = load_scale * float(rng.uniform(0.3e6, 3.0e6))
        trains.append({"id": f"T{i + 1}", "conductor": c["id"],
                       "position_m": float(rng.uniform(0, c["length_m"])),
                       "power_w": power_w if rng.random() < 0.55 else -power_w})  # fmt: skip
    return {"nominal_voltage_v": 3000.0, "max_voltage_v": float(rng.uniform(3760, 3900)),
            "min_voltage_v": 2000.0, "zero_power_voltage_v": 1000.0,
            "low_voltage_limitation": True, "conductors": conductors, "substations": subs,
            "paralleling_posts": posts, "storage": storage, "trains": trains}  # fmt: skip


#: result columns compared by :func:`max_deviations`, per element group
COMPARED = {
    "trains": ("voltage_v", "current_a", "power_w", "curtailed_w"),
    "substations": ("voltage_v", "current_a"),
    "storage": ("voltage_v", "current_a"),
}


def max_deviations(reference: dict[str, Any], other: dict[str, Any]) -> dict[str, float]:
    """Largest absolute difference per ``group.column`` between two results of one snapshot.

    Unfed trains and the busbar voltage of a rectifier that nothing else touches are
    undefined (NaN) in one result or the other and are skipped.
    """
    out: dict[str, float] = {}
    for group, columns in COMPARED.items():
        rows = zip(reference[group], other[group], strict=True)
        for a, b in rows:
            if a["id"] != b["id"]:
                raise ValueError(f"{group}: {a['id']!r} compared with {b['id']!r}")
            for col in columns:
                d = abs(float(a[col]) - float(b[col]))
                key = f"{group}.{col}"
                out[key] = max(out.get(key, 0.0), 0.0 if math.isnan(d) else d)
    return out
