"""Snapshot dict -> :class:`SpiceNetlist`: points of interest, exact ties, islands, grounds."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from netsim.errors import InputError, SolverError
from netsim.power.spice.netlist import Nodes, Resistor, SpiceNetlist, Train
from netsim.power.spice.sources import Source

__all__ = ["snapshot_to_netlist"]


#: snapshot keys the export models (docs/power.md, the scenario's power_supply schema);
#: any other key is a feature of the solver that this cross-check does not reproduce
#: (refused with a SolverError naming it).
_MODELLED = {
    "substations": {"id", "name", "chainage_m", "tracks", "no_load_voltage_v",
                    "internal_resistance_ohm", "type", "current_limit_a", "inverter_voltage_v",
                    "return_current_limit_a", "power_rating_w", "in_service"},
    "paralleling_posts": {"id", "chainage_m", "tracks", "resistance_ohm",
                          "rail_resistance_ohm", "bond_rails", "in_service"},
    "section_gaps": {"id", "track", "chainage_m"},
    "storage": {"id", "chainage_m", "tracks", "series_resistance_ohm", "technology",
                "open_circuit_voltage_v", "open_circuit_voltage", "rated_voltage_v",
                "capacity_kwh", "soc_initial", "soc_min", "soc_max", "parallel_resistance_ohm",
                "efficiency", "control", "max_power_w", "max_charge_power_w",
                "max_discharge_power_w", "max_current_a", "max_charge_current_a",
                "max_discharge_current_a", "in_service"},
    "conductors": {"track", "catenary_resistance_ohm_per_km", "rail_resistance_ohm_per_km"},
}  # fmt: skip
_TRAIN_KEYS = {"id", "track", "chainage_m", "power_w", "max_voltage_v",
               "traction_current_limitation", "onboard_storage_max_w"}  # fmt: skip
_SUPPLY_KEYS = {"max_voltage_v", "min_voltage_v", "zero_power_voltage_v",
                "low_voltage_limitation", "traction_current_limitation", *_MODELLED}  # fmt: skip
_TOP_LEVEL = {"nominal_voltage_v", "tracks", "power_supply", "trains", "description"}

#: EN 50163 defaults by nominal voltage (docs/power.md): Umin1, Umax2
_EN50163 = {3000.0: (2000.0, 3900.0), 1500.0: (1000.0, 1950.0), 750.0: (500.0, 1000.0)}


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
    supply = data.get("power_supply") or {}
    for where, keys, known in (("", data, _TOP_LEVEL), ("power_supply.", supply, _SUPPLY_KEYS)):
        for key in keys:
            if key not in known:
                raise SolverError(f"{where}{key} is not modelled by the SPICE export")
    groups = [(f"power_supply.{g}", supply.get(g) or [], keys) for g, keys in _MODELLED.items()]
    for group, items, keys in [*groups, ("trains", data.get("trains") or [], _TRAIN_KEYS)]:
        for i, item in enumerate(items):
            for key, value in item.items():
                if key not in keys:
                    raise SolverError(
                        f"{group}[{i}].{key} = {value!r} is not modelled by the SPICE export"
                    )


def _flat(data: dict[str, Any]) -> dict[str, Any]:
    """The snapshot read into this export's own flat layout (conductors with their length,
    positions, the storage control and limits per direction spelt out; elements out of
    service dropped), independently of the solver's compile."""
    supply = _need(data, "power_supply", "", dict)
    lengths = {t["id"]: t["length_m"] for t in _need(data, "tracks", "", list)}
    conductors = [{"id": c["track"], "length_m": lengths.get(c["track"], 0.0),
                   "catenary_ohm_per_km": c.get("catenary_resistance_ohm_per_km"),
                   "rail_ohm_per_km": c.get("rail_resistance_ohm_per_km")}
                  for c in supply.get("conductors") or []]  # fmt: skip

    def sited(item: dict[str, Any]) -> dict[str, Any]:
        out = {k: v for k, v in item.items() if k not in ("chainage_m", "tracks", "in_service")}
        return out | {"position_m": item.get("chainage_m"), "conductors": item.get("tracks")}

    def live(group: str) -> list[dict[str, Any]]:
        return [sited(x) for x in supply.get(group) or [] if x.get("in_service", True)]

    subs = []
    for s in live("substations"):
        s["reversible"] = s.pop("type", "diode") == "reversible"
        s["max_current_a"] = s.pop("current_limit_a", None)
        s["max_return_current_a"] = s.pop("return_current_limit_a", None)
        subs.append(s)
    storage = []
    for st in live("storage"):
        control = st.pop("control", {"mode": "passive"})
        st |= {"control": control.get("mode"), "model": st.pop("technology", None),
               "initial_soc": st.pop("soc_initial", 0.5), "soc_min": st.get("soc_min", 0.05),
               "soc_max": st.get("soc_max", 0.95), "max_voltage_v": st.pop("rated_voltage_v", None),
               "charge_above_v": control.get("charge_above_v"),
               "discharge_below_v": control.get("discharge_below_v")}  # fmt: skip
        table = st.pop("open_circuit_voltage", None)
        if table is not None:
            pairs = zip(table["soc"], table["voltage_v"], strict=True)
            st["ocv_table"] = [{"soc": a, "voltage_v": b} for a, b in pairs]
        for kind in ("power_w", "current_a"):
            both = st.pop(f"max_{kind}", None)
            for way in ("charge", "discharge"):
                st[f"max_{way}_{kind}"] = st.get(f"max_{way}_{kind}", both)
        storage.append(st)
    nominal = _need(data, "nominal_voltage_v", "")
    umin1, umax2 = _EN50163.get(nominal, (nominal * 2 / 3, nominal * 1.3))
    rule = {"max_voltage_v": supply.get("max_voltage_v", umax2),
            "min_voltage_v": supply.get("min_voltage_v", umin1),
            "zero_power_voltage_v": supply.get("zero_power_voltage_v", nominal / 3),
            "low_voltage_limitation": supply.get("low_voltage_limitation", True),
            "traction_current_limitation": supply.get("traction_current_limitation")}  # fmt: skip
    trains = [{k: v for k, v in t.items() if k not in ("track", "chainage_m")}
              | {"conductor": t.get("track"), "position_m": t.get("chainage_m")}
              for t in data.get("trains") or []]  # fmt: skip
    gaps = [{"conductor": g.get("track"), "position_m": g.get("chainage_m")}
            for g in supply.get("section_gaps") or []]  # fmt: skip
    return {"nominal_voltage_v": nominal, **rule, "conductors": conductors, "substations": subs,
            "paralleling_posts": live("paralleling_posts"), "section_gaps": gaps,
            "storage": storage, "trains": trains}  # fmt: skip


@dataclass
class _Compiler:
    """Keys: ("c", cond, x, "l"|"r") catenary either side of a point (split at a section
    gap), ("r", cond, x) rail, ("bus", post, layer) the busbar of a resistive post."""

    lengths: dict[str, float]
    ohm_per_km: dict[tuple[str, str], float]
    gaps: set[tuple[str, float]]
    nodes: Nodes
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

    Defaults follow the snapshot format (docs/power.md): max_voltage_v EN 50163 Umax2,
    min_voltage_v Umin1, zero_power_voltage_v 1/3 x nominal.
    """
    _check_modelled(data)
    data = _flat(data)
    nominal = _need(data, "nominal_voltage_v", "")
    comp = _Compiler({}, {}, set(), Nodes(), [])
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


# id, kind, catenary key, rail key, emf, resistance, reversible, max out / in current
RawSource = tuple[tuple[Any, ...], tuple[Any, ...], dict[str, Any]]  # keys, Source fields


def _limit(item: dict[str, Any], key: str, path: str) -> float:
    value = _need(item, key, path, float, None)
    return math.inf if value is None else float(value)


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
        fields = _substation(item, path) if group == "substations" else _storage(item, path)
        sources.append((comp.at("c", conds[0], pos)[0], comp.at("r", conds[0], pos)[0], fields))
    return sources


def _substation(item: dict[str, Any], path: str) -> dict[str, Any]:
    reversible = _need(item, "reversible", path, bool, False)
    return {"id": _need(item, "id", path, str), "kind": "substation",
            "emf_v": _need(item, "no_load_voltage_v", path),
            "resistance_ohm": _need(item, "internal_resistance_ohm", path),
            "reversible": reversible, "max_out_a": _limit(item, "max_current_a", path),
            "max_in_a": _limit(item, "max_return_current_a", path) if reversible else 0.0,
            } | _inverter(item, path, reversible)  # fmt: skip


def _inverter(item: dict[str, Any], path: str, reversible: bool) -> dict[str, Any]:
    """An inverter threshold makes the substation a dead-band converter: rectifying below
    its no-load voltage (the discharge piece), idle, returning above the threshold."""
    if item.get("inverter_voltage_v") is None or not reversible:
        return {}
    return {"emf_v": _need(item, "inverter_voltage_v", path),
            "discharge_below_v": _need(item, "no_load_voltage_v", path)}  # fmt: skip


def _storage(item: dict[str, Any], path: str) -> dict[str, Any]:
    """Storage at its initial SOC: the terminal characteristic of docs/power.md (series
    resistance, self-discharge and efficiency only act on the SOC, not in a snapshot)."""
    soc = _need(item, "initial_soc", path, float, 0.5)
    model = _need(item, "model", path, str, "thevenin")
    if model == "battery":
        table = sorted((float(p["soc"]), float(p["voltage_v"])) for p in item["ocv_table"])
        emf = float(np.interp(soc, [p[0] for p in table], [p[1] for p in table]))
    elif model == "supercapacitor":
        emf = _need(item, "max_voltage_v", path) * math.sqrt(max(soc, 0.0))
    else:
        emf = _need(item, "open_circuit_voltage_v", path)
    converter = _need(item, "control", path, str, "passive") == "converter"
    return {"id": _need(item, "id", path, str), "kind": "storage",
            "emf_v": _need(item, "charge_above_v", path) if converter else emf,
            "discharge_below_v": _need(item, "discharge_below_v", path) if converter else math.nan,
            "resistance_ohm": _need(item, "series_resistance_ohm", path),
            "reversible": soc < _need(item, "soc_max", path, float, 1.0),
            "can_deliver": soc > _need(item, "soc_min", path, float, 0.0),
            "max_out_a": _limit(item, "max_discharge_current_a", path),
            "max_in_a": _limit(item, "max_charge_current_a", path),
            "max_out_w": _limit(item, "max_discharge_power_w", path),
            "max_in_w": _limit(item, "max_charge_power_w", path)}  # fmt: skip


def _finish(
    comp: _Compiler, data: dict[str, Any], nominal: float, raw: list[RawSource]
) -> SpiceNetlist:
    """Name the nodes (one ground per island), locate the trains, mark unfed ones."""
    find = comp.nodes.find
    fed = Nodes()  # islands through conductors and sources only: which trains are fed
    for a, b, *_ in comp.branches:
        fed.union(find(a), find(b))
    for pos, neg, _ in raw:
        fed.union(find(pos), find(neg))
    sourced = {fed.find(find(pos)) for pos, _, _ in raw}
    located = []
    for i, t in enumerate(data.get("trains") or []):
        x = float(t["position_m"])  # at a section gap: on its higher-chainage side
        cat, rail = find(("c", t["conductor"], x, "r")), find(("r", t["conductor"], x))
        is_fed = fed.find(cat) == fed.find(rail) and fed.find(cat) in sourced
        located.append((i, t, cat, rail, is_fed, _train_law(data, t, nominal)))
        if is_fed:
            fed.union(cat, rail)
    names = _name_nodes(comp, fed)
    trains = tuple(
        _train(t, f"trains[{i}]", cat=names[cat], rail=names[rail], law=law, fed=is_fed, data=data)
        for i, t, cat, rail, is_fed, law in located
    )
    sources = tuple(
        Source(pos=names[find(pos)], neg=names[find(neg)], **fields) for pos, neg, fields in raw
    )
    resistors = tuple(
        Resistor(names[find(a)], names[find(b)], ohm, layer)
        for a, b, ohm, layer in comp.branches
        if find(a) != find(b)
    )
    cat_nodes = frozenset(n for n in names.values() if n.startswith("c"))
    return SpiceNetlist("netsim power snapshot", resistors, sources, trains, cat_nodes, nominal)


def _train_law(data: dict[str, Any], t: dict[str, Any], nominal: float) -> dict[str, Any]:
    """A train's voltage cap and low-voltage limitation points (docs/power.md: its own table,
    else the supply's table, else the supply's ramp; low_voltage_limitation false: none)."""
    own_max = t.get("max_voltage_v")
    law: dict[str, Any] = {"max_voltage_v": float(own_max or data["max_voltage_v"])}
    table = t.get("traction_current_limitation") or data.get("traction_current_limitation")
    if not data["low_voltage_limitation"]:
        law["points"] = ((), ())
    elif table is not None:
        law["points"] = (tuple(map(float, table["voltage_v"])),
                         tuple(map(float, table["power_fraction"])))  # fmt: skip
    else:
        zero, full = float(data["zero_power_voltage_v"]), float(data["min_voltage_v"])
        law["points"] = ((zero, full), (0.0, 1.0))
    return law


def _train(
    t: dict[str, Any],
    path: str,
    *,
    cat: str,
    rail: str,
    law: dict[str, Any],
    fed: bool,
    data: dict[str, Any],
) -> Train:
    """One train; regeneration first fills on-board storage, the line gets the rest."""
    requested = _need(t, "power_w", path)
    onboard = min(max(-requested, 0.0), _need(t, "onboard_storage_max_w", path, float, 0.0))
    return Train(id=_need(t, "id", path, str), cat=cat, rail=rail, power_w=requested + onboard,
                 max_voltage_v=law["max_voltage_v"], limit_v=law["points"][0],
                 limit_f=law["points"][1], fed=fed,
                 requested_w=requested, onboard_w=onboard)  # fmt: skip


def _name_nodes(comp: _Compiler, island: Nodes) -> dict[tuple[Any, ...], str]:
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
