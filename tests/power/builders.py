"""Snapshot builders and the solve-and-check helper shared by the power tests."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from netsim.power import laws as L
from netsim.power.checks import check_result
from netsim.power.result import PowerResult
from netsim.power.snapshot import (
    Snapshot,
    parse_snapshot,
    snapshot_network,
    snapshot_trains,
    solve_snapshot,
)
from netsim.power.solver import PowerSolver
from netsim.power.tables import IntArray

TOL = 1e-9


#: snapshot keys that belong to its power_supply section
SUPPLY_KEYS = frozenset({
    "max_voltage_v", "min_voltage_v", "zero_power_voltage_v", "low_voltage_limitation",
    "traction_current_limitation", "conductors", "substations", "paralleling_posts",
    "section_gaps", "storage",
})  # fmt: skip


def snapshot(
    tracks: dict[str, float], *, nominal_v: float = 3000.0, trains: Any = (), **supply: Any
) -> dict[str, Any]:
    """A snapshot dict: tracks (id -> length m), power_supply keys, trains."""
    return {
        "nominal_voltage_v": nominal_v,
        "tracks": [{"id": t, "length_m": x} for t, x in tracks.items()],
        "power_supply": supply,
        "trains": list(trains),
    }


def conductor(track: str, cat: float = 0.034, rail: float = 0.011) -> dict[str, Any]:
    return {
        "track": track,
        "catenary_resistance_ohm_per_km": cat,
        "rail_resistance_ohm_per_km": rail,
    }


def line(
    *,
    length_m: float = 40000.0,
    cat: float = 0.034,
    rail: float = 0.011,
    subs: list[dict[str, Any]] | None = None,
    trains: list[dict[str, Any]] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """A single-track snapshot dict (track 'T1'); low-voltage limitation off unless asked.
    Keys of ``extra`` go to the power_supply section (``SUPPLY_KEYS``) or the top level."""
    supply: dict[str, Any] = {
        "max_voltage_v": 3900,
        "low_voltage_limitation": False,
        "conductors": [conductor("T1", cat, rail)],
        "substations": subs or [],
    }
    supply |= {k: v for k, v in extra.items() if k in SUPPLY_KEYS}
    data = snapshot({"T1": length_m}, trains=trains or [], **supply)
    data |= {k: v for k, v in extra.items() if k not in SUPPLY_KEYS}
    return data


def sub(
    sid: str,
    x: float,
    *,
    e: float = 3600.0,
    r: float = 0.08,
    cond: str = "T1",
    reversible: bool = False,
    **kw: Any,
) -> dict[str, Any]:
    return {
        "id": sid,
        "chainage_m": x,
        "tracks": [cond],
        "no_load_voltage_v": e,
        "internal_resistance_ohm": r,
        "type": "reversible" if reversible else "diode",
        **kw,
    }


def storage(
    sid: str, x: float, *, e: float, r: float, cond: str = "T1", **kw: Any
) -> dict[str, Any]:
    """A passive Thevenin storage unit (SOC window 0-1)."""
    return {
        "id": sid,
        "chainage_m": x,
        "tracks": [cond],
        "technology": "thevenin",
        "open_circuit_voltage_v": e,
        "series_resistance_ohm": r,
        "soc_min": 0.0,
        "soc_max": 1.0,
        **kw,
    }


def train(tid: str, x: float, p: float, *, cond: str = "T1", **kw: Any) -> dict[str, Any]:
    return {"id": tid, "track": cond, "chainage_m": x, "power_w": p, **kw}


def solve_checked(data: dict[str, Any], method: str) -> tuple[PowerSolver, PowerResult, Snapshot]:
    """Solve with one path and assert KCL and the power balance to 1e-9."""
    snap = parse_snapshot(data, file="<test>")
    solver, res = solve_snapshot(snap, method=method)
    cond, pos = snapshot_trains(snap, snapshot_network(snap))
    rep = check_result(solver, res, cond, pos)
    assert rep.kcl_relative <= TOL, f"KCL violated: {rep.kcl_relative:.3g}"
    assert rep.balance_relative <= TOL, f"power balance violated: {rep.balance_relative:.3g}"
    throughput = float(np.sum(np.abs(res.source_power_w)) + np.sum(np.abs(res.train_power_w)))
    assert abs(rep.losses_w - res.losses_w) <= TOL * max(4e5, throughput)  # floor: 100 A at 4 kV
    for arr in (
        res.train_voltage_v,
        res.train_current_a,
        res.source_voltage_v,
        res.source_current_a,
    ):
        assert np.all(np.isfinite(arr))
    return solver, res, snap


def solve_both(data: dict[str, Any]) -> PowerResult:
    """Solve with both paths, check each, assert they agree; return the sparse result."""
    _, res_s, _ = solve_checked(data, "sparse")
    _, res_f, _ = solve_checked(data, "fast")
    assert res_s.status == res_f.status
    if res_s.status == "voltage_collapse":
        assert res_f.max_load_factor == pytest.approx(res_s.max_load_factor, abs=2e-7)
        return res_s
    scale = max(1.0, float(np.max(np.abs(res_s.source_voltage_v), initial=1.0)))
    np.testing.assert_allclose(
        res_f.train_voltage_v, res_s.train_voltage_v, rtol=0, atol=1e-9 * scale
    )
    np.testing.assert_allclose(
        res_f.source_voltage_v, res_s.source_voltage_v, rtol=0, atol=1e-9 * scale
    )
    i_scale = max(100.0, float(np.max(np.abs(res_s.source_current_a), initial=1.0)))
    np.testing.assert_allclose(
        res_f.train_current_a, res_s.train_current_a, rtol=0, atol=1e-9 * i_scale
    )
    np.testing.assert_array_equal(
        _boundary_off(res_f, i_scale), _boundary_off(res_s, i_scale), err_msg="train modes"
    )
    np.testing.assert_array_equal(res_f.source_mode, res_s.source_mode)
    return res_s


def _boundary_off(res: PowerResult, i_scale: float) -> IntArray:
    """Train modes with the one degenerate pair merged: a regenerating train at its maximum
    voltage that the line accepts nothing from is both "at the limit, all curtailed" and
    "off" (the two pieces meet there); both paths may report either."""
    mode = res.train_mode.copy()
    idle = np.abs(res.train_current_a) <= 1e-9 * i_scale
    mode[(mode == L.T_AT_LIMIT) & idle] = L.T_OFF
    return mode


def add_track(
    data: dict[str, Any], tid: str, length_m: float, *, cat: float = 0.034, rail: float = 0.011
) -> dict[str, Any]:
    """A further track with its conductor in a snapshot dict (returned for chaining)."""
    data["tracks"].append({"id": tid, "length_m": length_m})
    data["power_supply"]["conductors"].append(conductor(tid, cat, rail))
    return data
