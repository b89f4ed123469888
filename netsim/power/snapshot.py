"""Snapshot load flow: read, check, compile, solve one instant, report.

``load_snapshot(path)`` validates a YAML/JSON snapshot (its includes merged as in a
scenario; field checks by the models in :mod:`netsim.power.snapshot_model`, the power
supply's cross-references by :mod:`netsim.scenario.power_checks`, the trains' here), and
``solve_snapshot_data(data)`` returns the ``netsim power solve --json`` result. The
compile is :func:`netsim.power.from_scenario.supply_network`, the scenario's.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from netsim.errors import InputError, Problem
from netsim.loading import Document, PathKey, format_path, read_document, validate
from netsim.power import laws as L
from netsim.power.from_scenario import (
    ScenarioNetwork,
    supply_network,
    train_limitation,
    train_max_voltage,
)
from netsim.power.limitation import Limitation
from netsim.power.netlist import power_balance
from netsim.power.result import PowerResult
from netsim.power.snapshot_model import Snapshot
from netsim.power.solver import PowerSolver, compile_network
from netsim.power.tables import IntArray, NetworkTables
from netsim.scenario.load import assemble
from netsim.scenario.power_checks import (
    check_on_track,
    check_power_supply,
    check_track,
    check_train_limits,
)

__all__ = [
    "Snapshot",
    "load_snapshot",
    "parse_snapshot",
    "result_dict",
    "snapshot_limitation",
    "snapshot_network",
    "snapshot_tables",
    "snapshot_trains",
    "solve_snapshot",
    "solve_snapshot_data",
]


def load_snapshot(
    path: str | Path, *, warnings: list[Problem] | None = None, allow_outside: bool = False
) -> Snapshot:
    """Read and validate a snapshot file; every error is reported at once, warnings are
    appended to ``warnings`` when it is given. Includes follow the scenario's policy
    (``allow_outside`` as in ``load_scenario``)."""
    return _checked(read_document(path), warnings, allow_outside=allow_outside)


def parse_snapshot(data: dict[str, Any], *, file: str = "<snapshot>") -> Snapshot:
    """Validate a snapshot given as plain data (includes relative to ``file``)."""
    return _checked(Document(file, data, {}), None)


def _checked(
    doc: Document, warnings: list[Problem] | None, *, allow_outside: bool = False
) -> Snapshot:
    merged, locate = assemble(doc, allow_outside=allow_outside)
    snap = validate(Snapshot, merged, locate=locate)
    problems: list[Problem] = []
    found: list[Problem] = []

    def add(path: PathKey, msg: str) -> None:
        src = locate(path)
        problems.append(Problem(src.file, format_path(path), msg, src.line_of(path)))

    def warn(path: PathKey, msg: str) -> None:
        src = locate(path)
        found.append(Problem(src.file, format_path(path), msg, src.line_of(path), "warning"))

    lengths = snap.track_lengths()
    if snap.tracks is not None:
        counts = Counter(tr.id for tr in snap.tracks)
        for k, tr in enumerate(snap.tracks):
            if counts[tr.id] > 1:
                add(("tracks", k, "id"), f"duplicate track id '{tr.id}'")
    check_power_supply(add, snap.power_supply, lengths, snap.nominal_v, warn=warn)
    seen: dict[str, int] = {}
    for k, t in enumerate(snap.trains):
        if t.id in seen:
            add(("trains", k, "id"), f"duplicate train id '{t.id}' (also trains[{seen[t.id]}])")
        seen.setdefault(t.id, k)
        if check_track(add, ("trains", k, "track"), t.track, lengths):
            check_on_track(add, ("trains", k, "chainage_m"), t.chainage_m, [t.track], lengths)
        check_train_limits(
            add, warn, ("trains", k),
            max_field="max_voltage_v", max_v=t.max_voltage_v,
            table=t.traction_current_limitation, ps=snap.power_supply, nominal=snap.nominal_v,
        )  # fmt: skip
    if problems:
        raise InputError(problems)
    if warnings is not None:
        warnings.extend(found)
    return snap


def snapshot_network(snap: Snapshot) -> ScenarioNetwork:
    """The compiled power supply of a validated snapshot (the scenario's compile)."""
    return supply_network(snap.track_lengths(), snap.nominal_v, snap.power_supply)


def snapshot_tables(snap: Snapshot) -> NetworkTables:
    """Element tables (SI units) of a validated snapshot."""
    return snapshot_network(snap).tables


def snapshot_limitation(snap: Snapshot, net: ScenarioNetwork | None = None) -> Limitation:
    """The low-voltage limitation of the snapshot's trains (their own table, else the rule)."""
    net = net or snapshot_network(snap)
    return train_limitation([t.traction_current_limitation for t in snap.trains], net)


def snapshot_trains(snap: Snapshot, net: ScenarioNetwork) -> tuple[IntArray, np.ndarray]:
    """The trains' conductor indices and chainages (m)."""
    cond = np.array([net.conductor_of_track[t.track] for t in snap.trains], np.int64)
    return cond, np.array([t.chainage_m for t in snap.trains], np.float64)


def solve_snapshot(snap: Snapshot, *, method: str = "auto") -> tuple[PowerSolver, PowerResult]:
    """Compile and solve a validated snapshot."""
    net = snapshot_network(snap)
    solver = PowerSolver(compile_network(net.tables), method=method)
    cond, pos = snapshot_trains(snap, net)
    tr = snap.trains
    res = solver.solve(
        cond,
        pos,
        np.array([t.power_w for t in tr], np.float64),
        max_voltage_v=train_max_voltage([t.max_voltage_v for t in tr], net),
        limitation=snapshot_limitation(snap, net),
        onboard_max_w=np.array([t.onboard_storage_max_w for t in tr], np.float64),
        warm=False,
    )
    return solver, res


def solve_snapshot_data(
    data: dict[str, Any], *, file: str = "<snapshot>", method: str = "auto"
) -> dict[str, Any]:
    """Validate a snapshot given as plain data, solve it, return the ``--json`` result."""
    snap = parse_snapshot(data, file=file)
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
                "voltage_v": _num(res.train_voltage_v[k]),
                "current_a": _num(res.train_current_a[k]),
                "power_w": _num(res.train_power_w[k]),
                "requested_w": _num(res.train_requested_w[k]),
                "curtailed_w": _num(res.train_curtailed_w[k]),
                "onboard_storage_w": _num(res.train_onboard_w[k]),
                "limited": bool(res.train_limited[k]),
                "unfed": mode == L.T_UNFED,
                "binding": binding,
            }
        )
    tables = solver.net.tables
    inverter = tables.substations.inverter_threshold()
    subs = []
    for k, sid in enumerate(tables.substations.ids):
        mode = int(res.source_mode[k])
        if not np.isnan(inverter[k]):  # converter pieces of a dead-band substation
            mode = {L.S_REG_OUT: L.S_BASE, L.S_BASE: INVERTING}.get(mode, mode)
        subs.append(
            {
                "id": sid,
                "voltage_v": _num(res.source_voltage_v[k]),
                "current_a": _num(res.source_current_a[k]),
                "power_w": _num(res.source_power_w[k]),
                "conducting": mode != L.S_OFF,
                "binding": _sub_binding(mode),
            }
        )
    storage = []
    for k, st_id in enumerate(tables.storage.ids):
        j = ns + k
        storage.append(
            {
                "id": st_id,
                "voltage_v": _num(res.source_voltage_v[j]),
                "current_a": _num(res.source_current_a[j]),
                "power_w": _num(res.source_power_w[j]),
                "soc": _num(solver.storage.soc[k]),
                "binding": L.SOURCE_MODE_NAMES[int(res.source_mode[j])],
            }
        )
    return {
        "converged": res.converged,
        "status": res.status,
        "message": res.message,
        "iterations": res.iterations,
        "max_load_factor": _num(res.max_load_factor),
        "trains": trains,
        "substations": subs,
        "storage": storage,
        "losses_w": _num(res.losses_w),
        "losses_catenary_w": _num(res.losses_catenary_w),
        "losses_rail_w": _num(res.losses_rail_w),
        "balance_error_w": _num(balance_error(solver, snap, res)),
    }


def _num(value: float) -> float:
    """A result number for JSON: a Python float, and 0.0 rather than -0.0."""
    return float(value) + 0.0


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

    net = snapshot_network(snap)
    cond, pos = snapshot_trains(snap, net)
    v, elem_i, netlist = node_state(solver, res, cond, pos)
    _, _, err = power_balance(netlist, v, elem_i)
    return -err
