"""Snapshot load flow: read, check, compile, solve one instant, report.

``load_snapshot(path)`` validates a YAML/JSON snapshot (field checks by the
models in :mod:`netsim.power.snapshot_model`, cross-references here), and
``solve_snapshot_data(data)`` returns the ``netsim power solve --json`` result.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from netsim.errors import InputError, Problem
from netsim.loading import Document, read_document, validate
from netsim.power import laws as L
from netsim.power.limitation import Limitation
from netsim.power.netlist import power_balance
from netsim.power.result import PowerResult
from netsim.power.snapshot_model import Snapshot
from netsim.power.solver import PowerSolver, compile_network
from netsim.power.tables import (
    OCV_CONSTANT,
    OCV_SQRT,
    OCV_TABLE,
    ConductorTable,
    FeedTable,
    GapTable,
    NetworkTables,
    StorageTable,
    TieTable,
)

__all__ = [
    "Snapshot",
    "load_snapshot",
    "snapshot_tables",
    "solve_snapshot",
    "solve_snapshot_data",
    "train_limitation",
]

KWH = 3.6e6


def load_snapshot(path: str | Path) -> Snapshot:
    """Read and validate a snapshot file; every problem is reported at once."""
    return _checked(read_document(path))


def _checked(doc: Document) -> Snapshot:
    snap = validate(Snapshot, doc)
    problems = _cross_check(snap, doc)
    if problems:
        raise InputError(problems)
    return snap


def _cross_check(snap: Snapshot, doc: Document) -> list[Problem]:
    out: list[Problem] = []

    def bad(path: tuple[str | int, ...], msg: str) -> None:
        from netsim.loading import format_path

        out.append(Problem(doc.file, format_path(path), msg, doc.line_of(path)))

    lengths = {c.id: c.length_m for c in snap.conductors}
    for key in ("conductors", "substations", "paralleling_posts", "storage", "trains"):
        seen: dict[str, int] = {}
        for k, item in enumerate(getattr(snap, key)):
            if item.id in seen:
                bad((key, k, "id"), f"duplicate id '{item.id}' (also {key}[{seen[item.id]}])")
            seen.setdefault(item.id, k)

    def check_at(path: tuple[str | int, ...], cond: str, x: float) -> None:
        if cond not in lengths:
            known = ", ".join(sorted(lengths))
            bad(path, f"unknown conductor '{cond}' (known: {known})")
        elif x > lengths[cond]:
            bad(
                path,
                f"position {x:g} m is beyond the length of conductor '{cond}' "
                f"({lengths[cond]:g} m)",
            )

    for key in ("substations", "paralleling_posts", "storage"):
        for k, item in enumerate(getattr(snap, key)):
            for j, c in enumerate(item.conductors):
                check_at((key, k, "conductors", j), c, item.position_m)
            if len(set(item.conductors)) != len(item.conductors):
                bad((key, k, "conductors"), "a conductor is listed twice")
    for k, g in enumerate(snap.section_gaps):
        check_at(("section_gaps", k, "conductor"), g.conductor, g.position_m)
    for k, t in enumerate(snap.trains):
        check_at(("trains", k, "conductor"), t.conductor, t.position_m)
    _check_limitation(snap, bad)
    return out


def _check_limitation(snap: Snapshot, bad: Any) -> None:
    """Every train's low-voltage rule is a ramp with zero power below full power, or a table."""
    tables = [snap.traction_current_limitation is not None]
    tables += [t.traction_current_limitation is not None for t in snap.trains]
    if not snap.low_voltage_limitation:
        for k, given in enumerate(tables):
            if given:
                path = ("trains", k - 1) if k else ()
                bad((*path, "traction_current_limitation"),
                    "given, but low_voltage_limitation is false (no limitation)")  # fmt: skip
        return
    if snap.traction_current_limitation is None and 0.0 < snap.min_v <= snap.zero_v:
        bad(("zero_power_voltage_v",), f"must be below min_voltage_v ({snap.min_v:g} V)")
        return
    for k, t in enumerate(snap.trains):
        volts, fractions = _train_rule(snap, t)
        zero, full = volts[0], volts[-1]
        if fractions == [0.0, 1.0] and len(volts) == 2 and 0.0 < full <= zero:
            own_zero = t.zero_power_voltage_v is not None
            field = "zero_power_voltage_v" if own_zero else "min_voltage_v"
            bad(("trains", k, field),
                f"zero_power_voltage_v ({zero:g} V) must be below min_voltage_v "
                f"({full:g} V) for this train")  # fmt: skip


def _train_rule(snap: Snapshot, t: Any) -> tuple[list[float], list[float]]:
    """A train's limitation table: its own table, its own ramp (breakpoints defaulting to the
    snapshot's), the snapshot's table, or the snapshot's ramp, in that order. A ramp with
    ``min_voltage_v`` 0 is no limitation."""
    own = t.min_voltage_v is not None or t.zero_power_voltage_v is not None
    table = t.traction_current_limitation or (None if own else snap.traction_current_limitation)
    if table is not None:
        return list(table.voltage_v), list(table.power_fraction)
    zero = t.zero_power_voltage_v if t.zero_power_voltage_v is not None else snap.zero_v
    full = t.min_voltage_v if t.min_voltage_v is not None else snap.min_v
    return [zero, full], [0.0, 1.0]


def train_limitation(snap: Snapshot) -> Limitation:
    """The low-voltage limitation tables of the snapshot's trains (validated snapshot)."""
    n = len(snap.trains)
    if not snap.low_voltage_limitation:
        return Limitation.none(n)
    rows = []
    for t in snap.trains:
        u, f = _train_rule(snap, t)
        rows.append(([0.0], [1.0]) if f == [0.0, 1.0] and u[1] <= 0.0 else (u, f))
    return Limitation.from_tables(rows)


def _f(values: list[float | None], default: float) -> np.ndarray:
    return np.array([default if v is None else v for v in values], np.float64)


def snapshot_tables(snap: Snapshot) -> NetworkTables:
    """Element tables (SI units) of a validated snapshot."""
    cidx = {c.id: k for k, c in enumerate(snap.conductors)}
    cs = snap.conductors
    conductors = ConductorTable(
        tuple(c.id for c in cs),
        _f([c.length_m for c in cs], 0.0),
        _f([c.catenary_ohm_per_km / 1000.0 for c in cs], 0.0),
        _f([c.rail_ohm_per_km / 1000.0 for c in cs], 0.0),
    )
    ss = snap.substations
    subs = FeedTable(
        tuple(s.id for s in ss),
        _f([s.position_m for s in ss], 0.0),
        tuple(tuple(cidx[c] for c in s.conductors) for s in ss),
        _f([s.no_load_voltage_v for s in ss], 0.0),
        _f([s.internal_resistance_ohm for s in ss], 0.0),
        np.array([s.reversible for s in ss], bool),
        _f([s.max_current_a for s in ss], math.inf),
        _f([s.max_return_current_a for s in ss], math.inf),
        _f([s.inverter_voltage_v for s in ss], math.nan),
    )
    pp = snap.paralleling_posts
    ties = TieTable(
        tuple(p.id for p in pp),
        _f([p.position_m for p in pp], 0.0),
        tuple(tuple(cidx[c] for c in p.conductors) for p in pp),
        _f([p.resistance_ohm for p in pp], 0.0),
        _f([p.rail_resistance_ohm for p in pp], 0.0),
        np.array([p.bond_rails for p in pp], bool),
    )
    gaps = GapTable(
        np.array([cidx[g.conductor] for g in snap.section_gaps], np.int64),
        _f([g.position_m for g in snap.section_gaps], 0.0),
    )
    return NetworkTables(conductors, subs, ties, gaps, _storage_table(snap, cidx))


def _storage_table(snap: Snapshot, cidx: dict[str, int]) -> StorageTable:
    st = snap.storage
    kinds = {"thevenin": OCV_CONSTANT, "battery": OCV_TABLE, "supercapacitor": OCV_SQRT}
    ocv = [s.max_voltage_v if s.model == "supercapacitor" else s.open_circuit_voltage_v for s in st]
    ocv = [v if v is not None else (s.charge_above_v or 0.0) for v, s in zip(ocv, st, strict=True)]
    cap = [
        s.capacity_kwh * KWH if s.capacity_kwh is not None and s.model != "thevenin" else None
        for s in st
    ]
    conv = np.array([s.control == "converter" for s in st], bool)
    return StorageTable(
        ids=tuple(s.id for s in st),
        position_m=_f([s.position_m for s in st], 0.0),
        conductors=tuple(tuple(cidx[c] for c in s.conductors) for s in st),
        series_resistance_ohm=_f([s.series_resistance_ohm for s in st], 0.0),
        parallel_resistance_ohm=_f([s.parallel_resistance_ohm for s in st], math.inf),
        converter=conv,
        ocv_kind=np.array([kinds[s.model] for s in st], np.int64),
        open_circuit_voltage_v=_f(ocv, 0.0),
        ocv_soc=tuple(_f([p.soc for p in s.ocv_table or []], 0.0) for s in st),
        ocv_voltage_v=tuple(_f([p.voltage_v for p in s.ocv_table or []], 0.0) for s in st),
        capacity_j=_f(cap, math.inf),
        initial_soc=_f([s.initial_soc for s in st], 0.5),
        soc_min=_f([s.soc_min for s in st], 0.0),
        soc_max=_f([s.soc_max for s in st], 1.0),
        efficiency=_f([s.efficiency for s in st], 1.0),
        max_charge_power_w=_f([s.max_charge_power_w for s in st], math.inf),
        max_discharge_power_w=_f([s.max_discharge_power_w for s in st], math.inf),
        max_charge_current_a=_f([s.max_charge_current_a for s in st], math.inf),
        max_discharge_current_a=_f([s.max_discharge_current_a for s in st], math.inf),
        charge_above_v=_f([s.charge_above_v for s in st], 0.0),
        discharge_below_v=_f([s.discharge_below_v for s in st], 0.0),
    )


def solve_snapshot(snap: Snapshot, *, method: str = "auto") -> tuple[PowerSolver, PowerResult]:
    """Compile and solve a validated snapshot."""
    tables = snapshot_tables(snap)
    solver = PowerSolver(compile_network(tables), method=method)
    cidx = {c.id: k for k, c in enumerate(snap.conductors)}
    tr = snap.trains
    res = solver.solve(
        np.array([cidx[t.conductor] for t in tr], np.int64),
        _f([t.position_m for t in tr], 0.0),
        _f([t.power_w for t in tr], 0.0),
        max_voltage_v=_f([t.max_voltage_v for t in tr], snap.max_v),
        limitation=train_limitation(snap),
        onboard_max_w=_f([t.onboard_storage_max_w for t in tr], 0.0),
        warm=False,
    )
    return solver, res


def solve_snapshot_data(
    data: dict[str, Any], *, file: str = "<snapshot>", method: str = "auto"
) -> dict[str, Any]:
    """Validate a snapshot given as plain data, solve it, return the ``--json`` result."""
    snap = _checked(Document(file, data, {}))
    solver, res = solve_snapshot(snap, method=method)
    return result_dict(snap, solver, res)


def result_dict(snap: Snapshot, solver: PowerSolver, res: PowerResult) -> dict[str, Any]:
    """The ``--json`` result (keys documented in docs/power.md)."""
    ns = solver.n_substations
    names = {
        L.T_FREE: "free",
        L.T_AT_LIMIT: "max_voltage",
        L.T_OFF: "max_voltage",
        L.T_UNFED: "unfed",
    }
    trains = []
    for k, t in enumerate(snap.trains):
        mode = int(res.train_mode[k])
        binding = names[mode]
        if mode == L.T_FREE and res.train_limited[k]:
            binding = "low_voltage_limitation"
        trains.append(
            {
                "id": t.id,
                "voltage_v": float(res.train_voltage_v[k]),
                "current_a": float(res.train_current_a[k]),
                "power_w": float(res.train_power_w[k]),
                "requested_w": float(res.train_requested_w[k]),
                "curtailed_w": float(res.train_curtailed_w[k]),
                "onboard_storage_w": float(res.train_onboard_w[k]),
                "limited": bool(res.train_limited[k]),
                "unfed": mode == L.T_UNFED,
                "binding": binding,
            }
        )
    subs = []
    for k, s in enumerate(snap.substations):
        mode = int(res.source_mode[k])
        if s.inverter_voltage_v is not None:  # converter pieces of a dead-band substation
            mode = {L.S_REG_OUT: L.S_BASE, L.S_BASE: INVERTING}.get(mode, mode)
        subs.append(
            {
                "id": s.id,
                "voltage_v": float(res.source_voltage_v[k]),
                "current_a": float(res.source_current_a[k]),
                "power_w": float(res.source_power_w[k]),
                "conducting": mode != L.S_OFF,
                "binding": _sub_binding(mode),
            }
        )
    storage = []
    for k, st in enumerate(snap.storage):
        j = ns + k
        storage.append(
            {
                "id": st.id,
                "voltage_v": float(res.source_voltage_v[j]),
                "current_a": float(res.source_current_a[j]),
                "power_w": float(res.source_power_w[j]),
                "soc": float(solver.storage.soc[k]),
                "binding": L.SOURCE_MODE_NAMES[int(res.source_mode[j])],
            }
        )
    return {
        "converged": res.converged,
        "status": res.status,
        "message": res.message,
        "iterations": res.iterations,
        "max_load_factor": res.max_load_factor,
        "trains": trains,
        "substations": subs,
        "storage": storage,
        "losses_w": res.losses_w,
        "losses_catenary_w": res.losses_catenary_w,
        "losses_rail_w": res.losses_rail_w,
        "balance_error_w": balance_error(solver, snap, res),
    }


#: pseudo-mode of the result: a dead-band substation's inverter piece
INVERTING = -1


def _sub_binding(mode: int) -> str:
    return {
        INVERTING: "inverting",
        L.S_BASE: "conducting",
        L.S_OFF: "blocked",
        L.S_I_OUT: "current_limit",
        L.S_I_IN: "return_current_limit",
    }.get(mode, L.SOURCE_MODE_NAMES[mode])


def balance_error(solver: PowerSolver, snap: Snapshot, res: PowerResult) -> float:
    """Sources - loads - line losses (W), with losses from branch currents of the full netlist."""
    from netsim.power.checks import node_state

    cidx = {c.id: k for k, c in enumerate(snap.conductors)}
    cond = np.array([cidx[t.conductor] for t in snap.trains], np.int64)
    v, elem_i, netlist = node_state(solver, res, cond, _f([t.position_m for t in snap.trains], 0.0))
    _, _, err = power_balance(netlist, v, elem_i)
    return -err
