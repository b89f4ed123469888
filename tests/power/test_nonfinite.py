"""The solver never returns a non-finite number: bad demands and NaN results are errors."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

import numpy as np
import pytest

from netsim.errors import SolverError
from netsim.power import solver as solver_module
from netsim.power import steady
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


def test_a_non_finite_result_of_the_general_path_is_never_returned(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The general active set's way out is checked: a NaN that reaches the result becomes
    an error, not ``converged``."""
    solver, cond, pos = _setup()
    p = np.array([2e6])
    solver.solve(cond, pos, p, max_voltage_v=3900.0)
    monkeypatch.setattr(solver_module, "_result", _poisoned(solver_module._result))
    with pytest.raises(SolverError, match="non-finite result"):
        solver.solve(cond, pos, p, max_voltage_v=3900.0, warm=False)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_warm_step_with_a_non_finite_demand_names_the_train(bad: float) -> None:
    """The compiled steady step hands a bad demand to the general path, which names it."""
    solver, cond, pos = _setup()
    solver.solve(cond, pos, np.array([2e6]), max_voltage_v=3900.0)
    solver.solve(cond, pos, np.array([2.1e6]), max_voltage_v=3900.0)  # steady from here
    with pytest.raises(SolverError, match=r"train 0: power_w is"):
        solver.solve(cond, pos, np.array([bad]), max_voltage_v=3900.0)


def _steady_args(monkeypatch: pytest.MonkeyPatch) -> tuple[Any, ...]:
    """The arguments of one real call of the steady kernel (a warm step of ``_setup``)."""
    seen: list[tuple[Any, ...]] = []
    real = steady._step

    def spy(*args: Any) -> Any:
        seen.append(args)
        return real(*args)

    solver, cond, pos = _setup()
    solver.solve(cond, pos, np.array([2e6]), max_voltage_v=3900.0)
    monkeypatch.setattr(steady, "_step", spy)
    res = solver.solve(cond, pos, np.array([2.1e6]), max_voltage_v=3900.0)
    assert seen and res.converged
    monkeypatch.setattr(steady, "_step", real)
    return seen[-1]


def _arg(name: str) -> int:
    """The position of the steady kernel's argument ``name``."""
    return list(inspect.signature(steady._step.py_func).parameters).index(name)


def _fresh(args: tuple[Any, ...]) -> list[Any]:
    out = list(args)
    seen = _arg("seen")
    out[seen] = np.zeros_like(args[seen])  # the kernel's record of mode sets tried
    return out


def test_the_steady_kernel_never_answers_with_a_non_finite_value(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Its answer is checked inside the kernel (a non-finite value hands the step to the
    general path, which reports it): a source law with a NaN gives finite train voltages
    but non-finite source currents, and the kernel must refuse it."""
    args = _steady_args(monkeypatch)
    assert steady._step(*_fresh(args))[0] == 0  # the captured call itself is solved
    poisoned = _fresh(args)
    src = _arg("src")
    e_v, *rest = args[src]
    poisoned[src] = (np.full_like(e_v, np.nan), *rest)
    out = steady._step(*poisoned)
    assert out[0] != 0
    for name, k in (("demand", _arg("line_p")), ("position", _arg("pos"))):
        bad = _fresh(args)
        bad[k] = np.full_like(args[k], np.nan)
        assert steady._step(*bad)[0] != 0, name
