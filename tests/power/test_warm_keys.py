"""The solver's warm start follows trains by key, not by their index in today's arrays."""

from __future__ import annotations

import numpy as np

from netsim.power import laws as L
from netsim.power.solver import PowerSolver, compile_network
from netsim.power.tables import ConductorTable, FeedTable, NetworkTables, TieTable


def _net() -> NetworkTables:
    """One 20 km track, diode substations at both ends (3600 V, 0.1 Ω)."""
    e = np.zeros(0)
    return NetworkTables(
        conductors=ConductorTable(("T1",), np.array([20000.0]), np.array([3.4e-5]), np.zeros(1)),
        substations=FeedTable(
            ("A", "B"),
            np.array([0.0, 20000.0]),
            ((0,), (0,)),
            np.full(2, 3600.0),
            np.full(2, 0.1),
            np.zeros(2, bool),
            np.full(2, np.inf),
            np.full(2, np.inf),
        ),
        ties=TieTable((), e, (), e, e, np.zeros(0, bool)),
    )


def _solve(solver: PowerSolver, x: list[float], p: list[float], keys: list[int] | None) -> object:
    n = len(x)
    return solver.solve(
        np.zeros(n, np.int64),
        np.array(x),
        np.array(p),
        max_voltage_v=3700.0,
        keys=None if keys is None else np.array(keys, np.int64),
    )


def test_reordered_and_new_trains_keep_their_own_warm_start() -> None:
    net = compile_network(_net())
    # a regenerating train at mid-span, curtailed at 3700 V, and a light consumer
    x, p = [10000.0, 2000.0], [-6e6, 0.3e6]
    warm = PowerSolver(net)
    first = _solve(warm, x, p, [7, 3])
    assert first.train_mode[0] == L.T_AT_LIMIT  # type: ignore[attr-defined]
    assert first.train_mode[1] == L.T_FREE  # type: ignore[attr-defined]
    # the same trains in the other order: each keeps its own mode and voltage
    swapped = _solve(warm, x[::-1], p[::-1], [3, 7])
    cold = _solve(PowerSolver(net), x[::-1], p[::-1], None)
    for name in ("train_voltage_v", "train_power_w", "train_mode"):
        np.testing.assert_allclose(getattr(swapped, name), getattr(cold, name), rtol=1e-9)
    assert warm._tr_keys is not None and list(warm._tr_keys) == [3, 7]
    # the curtailed train leaves, a new consumer enters at its index: it starts cold
    replaced = _solve(warm, [12000.0, 2000.0], [2e6, 0.3e6], [9, 3])
    cold = _solve(PowerSolver(net), [12000.0, 2000.0], [2e6, 0.3e6], None)
    np.testing.assert_allclose(replaced.train_voltage_v, cold.train_voltage_v, rtol=1e-9)  # type: ignore[attr-defined]
    assert replaced.train_mode[0] == L.T_FREE  # type: ignore[attr-defined]


def test_remap_gives_a_new_train_no_history_of_another() -> None:
    solver = PowerSolver(compile_network(_net()))
    _solve(solver, [10000.0, 2000.0], [-6e6, 0.3e6], [1, 2])
    solver._follow_keys(np.array([2, 5, 1], np.int64))
    assert solver._tr_mode is not None and solver._tr_u is not None
    assert solver._tr_mode[1] == L.T_FREE  # key 5 is new
    assert solver._tr_u[1] == solver.v_scale
    assert solver._tr_mode[2] == L.T_AT_LIMIT  # key 1 was the curtailed train
