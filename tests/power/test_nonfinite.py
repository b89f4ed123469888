"""The solver never returns a non-finite number: bad demands and NaN results are errors."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from netsim.errors import SolverError
from netsim.power import solver as solver_module
from netsim.power.result import PowerResult
from netsim.power.snapshot import parse_snapshot, snapshot_network, snapshot_trains
from netsim.power.solver import PowerSolver, compile_network

from .test_snapshot_cli import base


def _setup() -> tuple[PowerSolver, np.ndarray, np.ndarray]:
    snap = parse_snapshot(base())
    net = snapshot_network(snap)
    cond, pos = snapshot_trains(snap, net)
    return PowerSolver(compile_network(net.tables)), cond, pos


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_demand_is_a_solver_error(bad: float) -> None:
    solver, cond, pos = _setup()
    with pytest.raises(SolverError, match=r"train 0: power_w is"):
        solver.solve(cond, pos, np.array([bad]), max_voltage_v=3900.0)


def test_non_finite_position_is_a_solver_error() -> None:
    solver, cond, _ = _setup()
    with pytest.raises(SolverError, match=r"train 0: position_m is nan"):
        solver.solve(cond, np.array([np.nan]), np.array([1e6]), max_voltage_v=3900.0)


def _poisoned(real: Any) -> Any:
    def wrapped(*args: Any, **kwargs: Any) -> PowerResult | None:
        res = real(*args, **kwargs)
        if res is None:
            return None
        return dataclasses.replace(res, train_voltage_v=np.full_like(res.train_voltage_v, np.nan))

    return wrapped


@pytest.mark.parametrize(("path", "warm"), [("_result", False), ("steady_solve", True)])
def test_a_non_finite_result_is_never_returned(
    monkeypatch: pytest.MonkeyPatch, path: str, warm: bool
) -> None:
    """Both ways out of ``solve`` (the general active set and the compiled steady step) are
    checked: a NaN that reaches the result becomes an error, not ``converged``."""
    solver, cond, pos = _setup()
    p = np.array([2e6])
    solver.solve(cond, pos, p, max_voltage_v=3900.0)  # a warm start for the steady step
    monkeypatch.setattr(solver_module, path, _poisoned(getattr(solver_module, path)))
    with pytest.raises(SolverError, match="non-finite result"):
        solver.solve(cond, pos, p, max_voltage_v=3900.0, warm=warm)
