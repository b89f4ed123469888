"""Snapshot builders and the solve-and-check helper shared by the power tests."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from netsim.loading import Document
from netsim.power import laws as L
from netsim.power.checks import check_result
from netsim.power.result import PowerResult
from netsim.power.snapshot import Snapshot, _checked, solve_snapshot
from netsim.power.solver import PowerSolver
from netsim.power.tables import IntArray

TOL = 1e-9


def line(
    *,
    length_m: float = 40000.0,
    cat: float = 0.034,
    rail: float = 0.011,
    subs: list[dict[str, Any]] | None = None,
    trains: list[dict[str, Any]] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """A single-track snapshot dict (conductor 'T1'); low-voltage limitation off unless asked."""
    data: dict[str, Any] = {
        "nominal_voltage_v": 3000,
        "max_voltage_v": 3900,
        "low_voltage_limitation": False,
        "conductors": [
            {"id": "T1", "length_m": length_m, "catenary_ohm_per_km": cat, "rail_ohm_per_km": rail}
        ],
        "substations": subs or [],
        "trains": trains or [],
    }
    data.update(extra)
    return data


def sub(
    sid: str, x: float, *, e: float = 3600.0, r: float = 0.08, cond: str = "T1", **kw: Any
) -> dict[str, Any]:
    return {
        "id": sid,
        "position_m": x,
        "conductors": [cond],
        "no_load_voltage_v": e,
        "internal_resistance_ohm": r,
        **kw,
    }


def train(tid: str, x: float, p: float, *, cond: str = "T1", **kw: Any) -> dict[str, Any]:
    return {"id": tid, "conductor": cond, "position_m": x, "power_w": p, **kw}


def solve_checked(data: dict[str, Any], method: str) -> tuple[PowerSolver, PowerResult, Snapshot]:
    """Solve with one path and assert KCL and the power balance to 1e-9."""
    snap = _checked(Document("<test>", data, {}))
    solver, res = solve_snapshot(snap, method=method)
    cidx = {c.id: k for k, c in enumerate(snap.conductors)}
    cond = np.array([cidx[t.conductor] for t in snap.trains], np.int64)
    pos = np.array([t.position_m for t in snap.trains], np.float64)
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
