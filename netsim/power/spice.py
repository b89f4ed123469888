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

import math
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from netsim.errors import InputError, SolverError

__all__ = [
    "NGSPICE_OPTIONS",
    "SpiceNetlist",
    "SpiceState",
    "parse_ascii_raw",
    "run_ngspice",
    "snapshot_to_netlist",
    "solve_with_ngspice",
]

#: Newton tolerances handed to ngspice: its defaults (reltol 1e-3) are far too loose for
#: a cross-check; with these the operating point is exact to ~1e-12 relative.
NGSPICE_OPTIONS = "reltol=1e-12 vntol=1e-9 abstol=1e-9 itl1=500"
#: Active-set tolerances: a state violates its law only beyond these.
STATE_VOLTAGE_TOL = 1e-9  # relative to the nominal voltage
STATE_CURRENT_TOL_A = 1e-6
MAX_ACTIVE_SET_ROUNDS = 60
#: Constant-power sources divide by max(V, floor): keeps Newton away from V = 0; an answer
#: below the floor is reported as voltage collapse, never returned.
FLOOR_FRACTION = 0.05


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


@dataclass(frozen=True, slots=True)
class _Resistor:
    a: str
    b: str
    ohm: float


@dataclass(frozen=True, slots=True)
class SpiceState:
    """The active set: which diode rectifiers conduct, which regenerating trains are capped."""

    conducting: tuple[bool, ...]
    curtailed: tuple[bool, ...]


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
        return SpiceState((True,) * len(self.sources), (False,) * len(self.trains))

    @property
    def text(self) -> str:
        """The netlist for the initial active set (every rectifier on, no train capped)."""
        return self.render(self.initial_state())

    def render(self, state: SpiceState, *, rawfile: str = "result.raw") -> str:
        lines = [f"* {self.title}", f".options {NGSPICE_OPTIONS}"]
        for k, r in enumerate(self.resistors):
            lines.append(f"R{k} {r.a} {r.b} {r.ohm:.17g}")
        nodeset = {n: self.nominal_voltage_v for n in self.catenary_nodes}
        for k, s in enumerate(self.sources):
            lines.append(f"* {s.kind} {s.id}")
            if not (s.reversible or state.conducting[k]):
                continue  # blocked diode rectifier: an open circuit
            if s.resistance_ohm > 0:
                lines.append(f"VS{k} s{k} {s.neg} DC {s.emf_v:.17g}")
                lines.append(f"RS{k} s{k} {s.pos} {s.resistance_ohm:.17g}")
                nodeset[f"s{k}"] = s.emf_v
            else:
                lines.append(f"VS{k} {s.pos} {s.neg} DC {s.emf_v:.17g}")
        for k, t in enumerate(self.trains):
            lines.append(f"* train {t.id}")
            lines.append(f"VM{k} {t.cat} t{k} DC 0")
            nodeset[f"t{k}"] = self.nominal_voltage_v
            if state.curtailed[k]:
                lines.append(f"VC{k} t{k} {t.rail} DC {t.max_voltage_v:.17g}")
            else:
                v = f"V(t{k},{t.rail})" if t.rail != "0" else f"V(t{k})"
                lines.append(f"BT{k} t{k} {t.rail} I = {t.power_w:.17g} / max({v}, {self.floor_v})")
        lines.append(".nodeset " + " ".join(f"V({n})={v:.17g}" for n, v in sorted(nodeset.items())))
        lines += [".control", "set filetype=ascii", "op", f"write {rawfile}", "quit 0"]
        lines += [".endc", ".end", ""]
        return "\n".join(lines)


# --------------------------------------------------------------------------- compile


def _need(obj: Any, key: str, path: str, kind: type = float) -> Any:
    if not isinstance(obj, dict) or key not in obj:
        raise InputError.single(None, f"{path}.{key}" if path else key, "is required")
    value = obj[key]
    ok = isinstance(value, kind) or (kind is float and isinstance(value, int))
    if not ok or isinstance(value, bool) is not (kind is bool):
        raise InputError.single(None, f"{path}.{key}", f"expected {kind.__name__}, got {value!r}")
    return float(value) if kind is float else value


class _Nodes:
    """Union-find over (layer, conductor, position) keys: zero-resistance ties share a node."""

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


def _key(layer: str, cond: str, pos: float, ohm_per_km: dict[tuple[str, str], float]) -> Any:
    return (layer, cond) if ohm_per_km[(layer, cond)] == 0 else (layer, cond, pos)


def snapshot_to_netlist(data: dict[str, Any]) -> SpiceNetlist:
    """Compile a snapshot dict into a :class:`SpiceNetlist` (nodes exact, ties shared)."""
    nominal = _need(data, "nominal_voltage_v", "")
    vmax = _need(data, "max_voltage_v", "")
    lengths: dict[str, float] = {}
    ohm: dict[tuple[str, str], float] = {}
    for i, c in enumerate(data.get("conductors", [])):
        cid = _need(c, "id", f"conductors[{i}]", str)
        lengths[cid] = _need(c, "length_m", f"conductors[{i}]")
        ohm[("c", cid)] = _need(c, "catenary_ohm_per_km", f"conductors[{i}]")
        ohm[("r", cid)] = _need(c, "rail_ohm_per_km", f"conductors[{i}]")
    points: dict[str, set[float]] = {cid: set() for cid in lengths}

    def place(path: str, cond: Any, pos: float) -> None:
        if cond not in lengths:
            raise InputError.single(None, path, f"unknown conductor {cond!r}")
        if not 0 <= pos <= lengths[cond]:
            raise InputError.single(None, path, f"position {pos} m outside 0..{lengths[cond]} m")
        points[cond].add(pos)

    nodes = _Nodes()
    ties: list[tuple[str, str, float, dict[str, Any]]] = []  # (group, path, pos, item)
    for group in ("substations", "paralleling_posts", "storage"):
        for i, item in enumerate(data.get(group, [])):
            path = f"{group}[{i}]"
            pos = _need(item, "position_m", path)
            conds = _need(item, "conductors", path, list)
            for cond in conds:
                place(f"{path}.conductors", cond, pos)
            for layer in ("c", "r"):
                for cond in conds[1:]:
                    nodes.union(_key(layer, conds[0], pos, ohm), _key(layer, cond, pos, ohm))
            ties.append((group, path, pos, item))
    train_items = list(enumerate(data.get("trains", [])))
    for i, t in train_items:
        place(f"trains[{i}].conductor", _need(t, "conductor", f"trains[{i}]", str),
              _need(t, "position_m", f"trains[{i}]"))  # fmt: skip
    raw_resistors: list[tuple[Any, Any, float]] = []
    for cid, pts in points.items():
        ordered = sorted(pts)
        for layer in ("c", "r"):
            for a, b in zip(ordered, ordered[1:], strict=False):
                ka, kb = _key(layer, cid, a, ohm), _key(layer, cid, b, ohm)
                if ohm[(layer, cid)] > 0:
                    raw_resistors.append((ka, kb, ohm[(layer, cid)] * (b - a) / 1000.0))
                nodes.find(ka), nodes.find(kb)
            if len(ordered) == 1:
                nodes.find(_key(layer, cid, ordered[0], ohm))
    names = _name_nodes(nodes, ohm, ties, train_items, raw_resistors)

    def node(layer: str, cond: str, pos: float) -> str:
        return names[nodes.find(_key(layer, cond, pos, ohm))]

    sources = []
    for group, path, pos, item in ties:
        if group == "paralleling_posts":
            continue
        c0 = item["conductors"][0]
        is_sub = group == "substations"
        sources.append(
            _Source(
                id=_need(item, "id", path, str),
                kind="substation" if is_sub else "storage",
                pos=node("c", c0, pos),
                neg=node("r", c0, pos),
                emf_v=_need(item, "no_load_voltage_v" if is_sub else "open_circuit_voltage_v", path),
                resistance_ohm=_need(
                    item, "internal_resistance_ohm" if is_sub else "series_resistance_ohm", path
                ),
                reversible=bool(item.get("reversible", True)) if is_sub else True,
            )
        )
    trains = tuple(
        _Train(
            id=_need(t, "id", f"trains[{i}]", str),
            cat=node("c", t["conductor"], float(t["position_m"])),
            rail=node("r", t["conductor"], float(t["position_m"])),
            power_w=_need(t, "power_w", f"trains[{i}]"),
            max_voltage_v=float(t.get("max_voltage_v", vmax)),
        )
        for i, t in train_items
    )
    resistors = tuple(
        _Resistor(names[nodes.find(a)], names[nodes.find(b)], r)
        for a, b, r in raw_resistors
        if nodes.find(a) != nodes.find(b)
    )
    cat_nodes = frozenset(n for root, n in names.items() if root[0] == "c" and n != "0")
    return SpiceNetlist("netsim power snapshot", resistors, tuple(sources), trains, cat_nodes, nominal)


def _name_nodes(
    nodes: _Nodes,
    ohm: dict[tuple[str, str], float],
    ties: list[tuple[str, str, float, dict[str, Any]]],
    train_items: list[tuple[int, dict[str, Any]]],
    raw_resistors: list[tuple[Any, Any, float]],
) -> dict[tuple[Any, ...], str]:
    """SPICE names for the union-find roots; one rail node per connected island is ground "0".

    Naming several islands' rails "0" joins them at a single node only, which carries no
    current (no loop closes through it), so each island just gets its own reference.
    """
    island = _Nodes()
    for a, b, _ in raw_resistors:
        island.union(nodes.find(a), nodes.find(b))
    for group, _, pos, item in ties:
        if group != "paralleling_posts":
            c0 = item["conductors"][0]
            island.union(nodes.find(_key("c", c0, pos, ohm)), nodes.find(_key("r", c0, pos, ohm)))
    for _, t in train_items:
        c, p = t["conductor"], float(t["position_m"])
        island.union(nodes.find(_key("c", c, p, ohm)), nodes.find(_key("r", c, p, ohm)))
    # rail roots first, so that an island is grounded on a rail whenever it has one
    roots = sorted({nodes.find(k) for k in list(nodes.parent)}, key=lambda r: (r[0], repr(r)))
    roots.sort(key=lambda r: r[0] != "r")
    names: dict[tuple[Any, ...], str] = {}
    grounded: set[tuple[Any, ...]] = set()
    for root in roots:
        isl = island.find(root)
        if isl not in grounded:
            grounded.add(isl)
            names[root] = "0"
        else:
            names[root] = f"{root[0]}{len(names)}"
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


def _ngspice_op(netlist_text: str, timeout_s: float, exe: str) -> dict[str, float]:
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
            raise SolverError(f"ngspice failed (exit {exc.returncode}): {exc.stderr[-800:]}") from exc
        raw = Path(tmp) / "result.raw"
        log = proc.stdout + proc.stderr
        if not raw.exists() or "simulation(s) aborted" in log or "solution failed" in log:
            raise SolverError(f"ngspice found no operating point: {log[-800:]}")
        return parse_ascii_raw(raw.read_text())


def _volt(vec: dict[str, float], node: str) -> float:
    return 0.0 if node == "0" else vec[f"v({node})"]


@dataclass(frozen=True, slots=True)
class _Reading:
    source_v: tuple[float, ...]
    source_a: tuple[float, ...]  # out of the source into the catenary
    train_v: tuple[float, ...]
    train_a: tuple[float, ...]  # consumer frame: from catenary into the train
    conductor_w: float  # Joule losses of the catenary and rail segments


def _read(net: SpiceNetlist, state: SpiceState, vec: dict[str, float]) -> _Reading:
    src_a = tuple(
        -vec[f"i(vs{k})"] if (s.reversible or state.conducting[k]) else 0.0
        for k, s in enumerate(net.sources)
    )
    return _Reading(
        source_v=tuple(_volt(vec, s.pos) - _volt(vec, s.neg) for s in net.sources),
        source_a=src_a,
        train_v=tuple(_volt(vec, t.cat) - _volt(vec, t.rail) for t in net.trains),
        train_a=tuple(vec[f"i(vm{k})"] for k in range(len(net.trains))),
        conductor_w=math.fsum(
            (_volt(vec, x.a) - _volt(vec, x.b)) ** 2 / x.ohm for x in net.resistors
        ),
    )


def _violations(net: SpiceNetlist, state: SpiceState, r: _Reading) -> list[tuple[float, str, int]]:
    """Every broken complementarity condition as (size, "source"/"train", index)."""
    vtol = STATE_VOLTAGE_TOL * net.nominal_voltage_v
    out: list[tuple[float, str, int]] = []
    for k, s in enumerate(net.sources):
        if s.reversible:
            continue
        if state.conducting[k] and r.source_a[k] < -STATE_CURRENT_TOL_A:
            out.append((-r.source_a[k] * max(s.resistance_ohm, 1e-3), "source", k))
        elif not state.conducting[k] and r.source_v[k] < s.emf_v - vtol:
            out.append((s.emf_v - r.source_v[k], "source", k))
    for k, t in enumerate(net.trains):
        if t.power_w >= 0:
            continue
        if not state.curtailed[k] and r.train_v[k] > t.max_voltage_v + vtol:
            out.append((r.train_v[k] - t.max_voltage_v, "train", k))
        elif state.curtailed[k]:
            injected = -r.train_a[k]
            full = -t.power_w / t.max_voltage_v
            if injected < -STATE_CURRENT_TOL_A or injected > full + STATE_CURRENT_TOL_A:
                excess = max(-injected, injected - full)
                out.append((excess * t.max_voltage_v / net.nominal_voltage_v, "train", k))
    return out


def _toggle(state: SpiceState, flips: list[tuple[float, str, int]]) -> SpiceState:
    cond, curt = list(state.conducting), list(state.curtailed)
    for _, what, k in flips:
        if what == "source":
            cond[k] = not cond[k]
        else:
            curt[k] = not curt[k]
    return replace(state, conducting=tuple(cond), curtailed=tuple(curt))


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
    state, seen, one_at_a_time = netlist.initial_state(), set(), False
    for rounds in range(1, MAX_ACTIVE_SET_ROUNDS + 1):
        left = deadline - time.monotonic()
        if left <= 0:
            raise SolverError(f"ngspice cross-check exceeded {timeout_s:.1f} s")
        reading = _read(netlist, state, _ngspice_op(netlist.render(state), left, exe))
        low = [t.id for t, v in zip(netlist.trains, reading.train_v, strict=True)
               if v <= netlist.floor_v]  # fmt: skip
        if low:
            raise SolverError(f"voltage collapse at train(s) {', '.join(low)} (no solution)")
        flips = _violations(netlist, state, reading)
        if not flips:
            return _result(netlist, state, reading, rounds)
        seen.add(state)
        one_at_a_time = one_at_a_time or _toggle(state, flips) in seen
        state = _toggle(state, [max(flips)] if one_at_a_time else flips)
        if state in seen:
            raise SolverError("diode/curtailment active set cycles; no consistent state found")
    raise SolverError(f"active set did not settle in {MAX_ACTIVE_SET_ROUNDS} ngspice runs")


def _result(net: SpiceNetlist, state: SpiceState, r: _Reading, rounds: int) -> dict[str, Any]:
    trains = []
    for k, t in enumerate(net.trains):
        v, i = r.train_v[k], r.train_a[k]
        curtailed = max(0.0, v * i - t.power_w) if state.curtailed[k] else 0.0
        trains.append({"id": t.id, "voltage_v": v, "current_a": i, "power_w": v * i,
                       "curtailed_w": curtailed, "limited": state.curtailed[k]})  # fmt: skip
    groups: dict[str, list[dict[str, Any]]] = {"substation": [], "storage": []}
    for k, s in enumerate(net.sources):
        v, i = r.source_v[k], r.source_a[k]
        row: dict[str, Any] = {"id": s.id, "voltage_v": v, "current_a": i, "power_w": v * i}
        if s.kind == "substation":
            row["conducting"] = i > STATE_CURRENT_TOL_A if s.reversible else state.conducting[k]
        groups[s.kind].append(row)
    losses = r.conductor_w
    delivered = sum(row["power_w"] for g in groups.values() for row in g)
    consumed = sum(row["power_w"] for row in trains)
    return {
        "converged": True,
        "iterations": rounds,
        "ngspice_runs": rounds,
        "trains": trains,
        "substations": groups["substation"],
        "storage": groups["storage"],
        "losses_w": losses,
        "balance_error_w": delivered - consumed - losses,
    }


def solve_with_ngspice(data: dict[str, Any], *, timeout_s: float = 60.0) -> dict[str, Any]:
    """``snapshot_to_netlist`` then ``run_ngspice``: the independent twin of the solver."""
    return run_ngspice(snapshot_to_netlist(data), timeout_s)
