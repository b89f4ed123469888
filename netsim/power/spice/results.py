"""Reading an operating point back: element voltages and currents, residual, result dict."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from netsim.power.spice.netlist import FREE, SpiceNetlist, SpiceState, Train
from netsim.power.spice.sources import S_DIS, S_IN, S_OFF, S_ON, S_OUT, S_PIN, S_POUT, Source

#: the solver's names of the source pieces (its ``binding`` column)
SOURCE_BINDING = {S_ON: "conducting", S_OFF: "blocked", S_OUT: "current_limit",
                  S_IN: "return_current_limit", S_POUT: "power_limit",
                  S_PIN: "power_limit_in", S_DIS: "discharging"}  # fmt: skip
STORAGE_BINDING = SOURCE_BINDING | {S_OFF: "off", S_IN: "current_limit_in"}

__all__ = ["Reading", "read_state", "residual_a", "result_dict", "volt"]


def volt(vec: dict[str, float], node: str) -> float:
    """Node voltage; NaN for a node that only a blocked rectifier touched (left floating)."""
    return 0.0 if node == "0" else vec.get(f"v({node})", math.nan)


@dataclass(frozen=True, slots=True)
class Reading:
    source_v: tuple[float, ...]
    source_a: tuple[float, ...]  # out of the source into the catenary
    train_v: tuple[float, ...]
    train_a: tuple[float, ...]  # consumer frame: from catenary into the train
    losses_w: dict[str, float]  # Joule losses of the catenary ("c") and rail ("r") side


def source_current_a(s: Source, mode: int, vec: dict[str, float], k: int, floor_v: float) -> float:
    """Current out of source ``k`` into its catenary busbar, on its piece."""
    if mode in (S_ON, S_DIS):
        return -vec[f"i(vs{k})"]
    u = max(volt(vec, s.pos) - volt(vec, s.neg), floor_v)
    return {S_OFF: 0.0, S_OUT: s.max_out_a, S_IN: -s.max_in_a, S_POUT: s.max_out_w / u,
            S_PIN: -s.max_in_w / u}[mode]  # fmt: skip


def read_state(net: SpiceNetlist, state: SpiceState, vec: dict[str, float]) -> Reading:
    src_a = tuple(source_current_a(s, m, vec, k, net.floor_v) for k, (s, m) in
                  enumerate(zip(net.sources, state.source_mode, strict=True)))  # fmt: skip
    return Reading(
        source_v=tuple(volt(vec, s.pos) - volt(vec, s.neg) for s in net.sources),
        source_a=src_a,
        train_v=tuple(volt(vec, t.cat) - volt(vec, t.rail) if t.fed else 0.0 for t in net.trains),
        train_a=tuple(vec[f"i(vm{k})"] if t.fed else 0.0 for k, t in enumerate(net.trains)),
        losses_w={
            layer: math.fsum(
                (volt(vec, x.a) - volt(vec, x.b)) ** 2 / x.ohm
                for x in net.resistors
                if x.layer == layer
            )
            for layer in "cr"
        },
    )


def _free_law_a(t: Train, v: float, floor_v: float) -> float:
    """The FREE train law in Python: the same formula as the B-source, for the residual."""
    return t.power_w * limitation_share(t, v) / max(v, floor_v)


def limitation_share(t: Train, v: float) -> float:
    """The share of its power a consuming train may draw at ``v`` (1 when regenerating)."""
    if not (t.power_w > 0 and t.limit_v):
        return 1.0
    share = t.limit_f[0]
    for j in range(len(t.limit_v) - 1):
        (ua, ub), (fa, fb) = t.limit_v[j : j + 2], t.limit_f[j : j + 2]
        share += (fb - fa) * min(1.0, max(0.0, (v - ua) / (ub - ua)))
    return share


def residual_a(net: SpiceNetlist, state: SpiceState, vec: dict[str, float]) -> float:
    """Largest Kirchhoff/element-law mismatch (A) of ngspice's answer, recomputed here."""
    kcl: dict[str, float] = {}

    def flow(a: str, b: str, amps: float) -> None:  # ``amps`` leave node a, enter node b
        kcl[a] = kcl.get(a, 0.0) - amps
        kcl[b] = kcl.get(b, 0.0) + amps

    for x in net.resistors:
        flow(x.a, x.b, (volt(vec, x.a) - volt(vec, x.b)) / x.ohm)
    law = [0.0]
    for k, s in enumerate(net.sources):
        mode = state.source_mode[k]
        amps = source_current_a(s, mode, vec, k, net.floor_v)  # out into its positive busbar
        flow(s.neg, s.pos, amps)
        if mode in (S_ON, S_DIS) and s.resistance_ohm > 0:
            v = volt(vec, s.pos) - volt(vec, s.neg)
            emf = s.emf_v if mode == S_ON else s.discharge_below_v
            law.append(abs(amps - (emf - v) / s.resistance_ohm))
    for k, t in enumerate(net.trains):
        if not t.fed:
            continue
        amps, v = vec[f"i(vm{k})"], volt(vec, t.cat) - volt(vec, t.rail)
        flow(t.cat, t.rail, amps)
        if state.train_mode[k] == FREE:
            law.append(abs(amps - _free_law_a(t, v, net.floor_v)))
    kcl.pop("0", None)  # ground closes each island's balance
    return max([*law, *(abs(x) for x in kcl.values())])


def result_dict(
    net: SpiceNetlist, state: SpiceState, r: Reading, rounds: int, residual_a: float
) -> dict[str, Any]:
    trains = [_train_row(t, state.train_mode[k], r.train_v[k], r.train_a[k])
              for k, t in enumerate(net.trains)]  # fmt: skip
    groups: dict[str, list[dict[str, Any]]] = {"substation": [], "storage": []}
    for k, s in enumerate(net.sources):
        v, i = r.source_v[k], r.source_a[k]
        row: dict[str, Any] = {"id": s.id, "voltage_v": v, "current_a": i}
        row["power_w"] = v * i if i else 0.0
        if s.kind == "substation":
            mode = state.source_mode[k]
            row["conducting"] = mode != S_OFF
            row["binding"] = SOURCE_BINDING[mode]
            if s.converter:  # an inverter threshold: rectifying, idle, inverting
                row["binding"] = {S_DIS: "conducting", S_ON: "inverting"}.get(mode, row["binding"])
        else:
            row["binding"] = STORAGE_BINDING[state.source_mode[k]]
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


def _train_row(t: Train, mode: int, v: float, i: float) -> dict[str, Any]:
    limited = t.fed and t.power_w > 0 and limitation_share(t, v) < 1.0 - 1e-12  # rounding
    binding = "free" if mode == FREE else "max_voltage"
    binding = "unfed" if not t.fed else "low_voltage_limitation" if limited else binding
    return {"id": t.id, "voltage_v": v, "current_a": i, "power_w": v * i,
            "requested_w": t.requested_w, "onboard_storage_w": t.onboard_w,
            "curtailed_w": max(0.0, v * i - t.power_w) if mode else 0.0,
            "limited": limited, "unfed": not t.fed, "binding": binding}  # fmt: skip
