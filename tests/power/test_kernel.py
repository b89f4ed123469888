"""The steady kernel and the fused passes give the general path's results (the same compiled
rules, laws and insertion, orchestrated pass by pass in Python: ``use_kernel=False``), and
are used."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from netsim.power import PowerSolver, compile_network, kernel, steady
from netsim.power import laws as L
from netsim.power import solver as solver_module
from netsim.power.result import PowerResult
from netsim.power.synthetic import multi_track_line

LIMITS = {"max_voltage_v": 3900.0, "min_voltage_v": 2000.0, "zero_power_voltage_v": 1000.0}
LENGTH = 60_000.0


def _steps(n_trains: int, steps: int, seed: int) -> Iterator[tuple[np.ndarray, ...]]:
    """Trains shuttling on a double track, traction and braking phases (diodes block, trains
    curtail), one pair meeting at one point (co-located regeneration: general path)."""
    rng = np.random.default_rng(seed)
    cond = rng.integers(0, 2, n_trains)
    pos = rng.uniform(0.0, LENGTH, n_trains)
    phase = rng.uniform(0.0, 2.0 * np.pi, n_trains)
    direction = np.where(cond == 0, 1.0, -1.0)
    for k in range(steps):
        pos = np.clip(pos + 150.0 * direction, 0.0, LENGTH)
        direction[(pos <= 0.0) | (pos >= LENGTH)] *= -1.0
        power = 5e6 * np.sin(phase + 0.07 * k)
        if k % 25 == 0:  # two regenerating trains at one point
            pos[1], cond[1], power[0], power[1] = pos[0], cond[0], -2e6, -3e6
        yield cond.copy(), pos.copy(), power


def _run(enabled: bool, seed: int) -> list[PowerResult]:
    net = compile_network(multi_track_line(length_m=LENGTH, n_substations=4, n_posts=4))
    solver = PowerSolver(net, method="fast", use_kernel=enabled)
    return [solver.solve(c, x, p, **LIMITS) for c, x, p in _steps(12, 160, seed)]


def _scale(r: PowerResult, name: str, current_a: float = 0.0) -> float:
    of = {
        "v": (r.node_voltage_v, r.train_voltage_v),
        "a": (r.train_current_a, r.source_current_a),
        "w": (r.train_requested_w, r.source_power_w),
    }
    unit = name.rsplit("_", 1)[-1]
    arrays = of[unit] if unit in of else (getattr(r, name),)
    at_least = current_a if unit == "a" else 0.0
    if unit == "w" and current_a:
        at_least = current_a * _scale(r, "voltage_v")
    return max(*(float(np.max(np.abs(a), initial=0.0)) for a in arrays), at_least, 1.0)


def _same(a: PowerResult, b: PowerResult, *, current_a: float = 0.0) -> None:
    """``a`` is ``b`` to 1e-12 of each quantity's scale; ``current_a``: the scale of currents
    is at least this (e.g. the Norton currents E/R a compensated formulation cancels)."""
    for f in dataclasses.fields(PowerResult):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, np.ndarray) and va.dtype.kind == "f":
            # 1e-12 of the quantity's scale in this result (currents near zero, e.g. of an
            # idle substation, or a free train's curtailment, are rounding noise of that scale)
            scale = _scale(b, f.name, current_a)
            np.testing.assert_allclose(va, vb, rtol=1e-12, atol=1e-12 * scale, err_msg=f.name)
        elif isinstance(va, float):
            # losses are a difference of MW-sized terms (Tellegen): 1e-12 of the power scale
            scale = _scale(b, "power_w", current_a) if f.name.startswith("losses") else abs(vb)
            assert va == pytest.approx(vb, rel=1e-12, abs=1e-12 * scale), f.name
        elif isinstance(va, np.ndarray):
            np.testing.assert_array_equal(va, vb, err_msg=f.name)
        elif f.name != "iterations":  # a hair of residual can cost one Newton step more
            assert va == vb, f.name


@pytest.mark.parametrize("seed", [1, 2])
def test_kernels_give_the_reference_results_over_a_run(seed: int) -> None:
    before = dict(kernel.STATS)
    fast = _run(True, seed)
    used = {k: kernel.STATS[k] - before[k] for k in kernel.STATS}
    ref = _run(False, seed)
    modes = {(tuple(r.train_mode), tuple(r.source_mode)) for r in ref}
    assert len(modes) > 20  # the run goes through many mode sets
    assert any((r.train_mode == L.T_AT_LIMIT).any() for r in ref)
    assert any((r.source_mode == L.S_OFF).any() for r in ref)
    for a, b in zip(fast, ref, strict=True):
        _same(a, b)
    # the steady kernel solved many steps (this run changes modes often), the pass kernel
    # passes of the rest
    assert used["steady"] > 0.3 * len(fast)
    assert used["steady_fallback"] > 0
    assert used["kernel"] > 0
    assert used["steady_resumed"] > 0  # diode mode changes resumed in the steady kernel


def test_steady_stepping_runs_in_the_kernel() -> None:
    """The benchmark's scenario: after the cold first solve, steps are steady-kernel steps."""
    net = compile_network(multi_track_line(length_m=LENGTH, n_substations=4, n_posts=4))
    solver = PowerSolver(net, method="fast")
    pos = np.linspace(1000.0, LENGTH - 1000.0, 10)
    cond = np.arange(10) % 2
    solver.solve(cond, pos, np.full(10, 2e6), **LIMITS)
    before = kernel.STATS["steady"]
    for k in range(50):
        res = solver.solve(cond, pos + 10.0 * k, np.full(10, 2e6), **LIMITS)
        assert res.converged
    assert kernel.STATS["steady"] - before == 50


@pytest.mark.parametrize("control", ["passive", "converter"])
def test_kernels_match_the_reference_with_storage_and_soc_integration(control: str) -> None:
    """Storage (its OCV moves with the SOC between steps), per-train limit arrays and on-board
    absorption: the kernels where their preconditions hold, the reference elsewhere."""
    from tests.power.test_stepping import drive, network_with_storage

    runs = []
    for enabled in (True, False):
        solver = PowerSolver(network_with_storage(control), method="fast", use_kernel=enabled)
        out = []
        for cond, pos, power in drive(solver, 120, 2.0):
            vmax = np.full(4, 3900.0) - 50.0 * np.arange(4)
            res = solver.solve(
                cond, pos, power, **{**LIMITS, "max_voltage_v": vmax}, onboard_max_w=2e5
            )
            solver.advance(res, 2.0)
            out.append(res)
        runs.append(out)
    for a, b in zip(*runs, strict=True):
        _same(a, b)


def test_a_storage_unit_at_its_charging_power_limit_is_solved_in_the_steady_kernel() -> None:
    """A converter storage unit absorbing at its power limit is a constant-power terminal at
    its busbar (``FastCore.power_terminal_network``): the steady kernel solves those steps
    (they went to the general path before) and gives the general path's answers."""
    from tests.power.test_stepping import drive, network_with_storage

    runs: list[list[PowerResult]] = []
    at_limit = steady_at_limit = 0
    for enabled in (True, False):
        solver = PowerSolver(network_with_storage("converter"), method="fast", use_kernel=enabled)
        out = []
        for cond, pos, power in drive(solver, 300, 2.0):
            before = kernel.STATS["steady"]
            res = solver.solve(cond, pos, 1.5 * power, **LIMITS)
            solver.advance(res, 2.0)
            if enabled and (res.source_mode == L.S_P_IN).any():
                at_limit += 1
                steady_at_limit += kernel.STATS["steady"] - before
            out.append(res)
        runs.append(out)
    assert at_limit >= 20  # the drive takes the unit to its limit often
    assert steady_at_limit >= 0.8 * at_limit  # (a mode change on the way there: general path)
    for a, b in zip(*runs, strict=True):
        _same(a, b)


def _lone_braking(
    net: Any, *, steps: int, x0_m: float, dx_m: float, p0_w: float, sources: list[int]
) -> tuple[list[list[PowerResult]], int, float]:
    """A lone train braking ever harder as it runs along track 1, ``steps`` solves with the
    kernels and as many without; every step the train is at its maximum voltage and the
    sources in modes ``sources``. The two runs, the steps the steady kernel solved, and the
    largest Norton current E/R (the scale a compensated formulation cancels)."""
    runs: list[list[PowerResult]] = []
    steady_steps = 0
    for enabled in (True, False):
        solver = PowerSolver(net, method="fast", use_kernel=enabled)
        out = []
        for k in range(steps):
            before = kernel.STATS["steady"]
            pos, power = np.array([x0_m + dx_m * k]), np.array([p0_w - 1e4 * k])
            res = solver.solve(np.zeros(1, np.int64), pos, power, **LIMITS)
            assert res.converged and res.train_mode[0] == L.T_AT_LIMIT
            assert list(res.source_mode) == sources
            solver.advance(res, 1.0)
            steady_steps += kernel.STATS["steady"] - before if enabled else 0
            out.append(res)
        runs.append(out)
    sp = solver.storage.source_params(net.tables.substations)
    return runs, steady_steps, float(np.max(sp.e_v / sp.r_ohm))


def test_a_lone_train_braking_on_blocked_diodes_is_solved_in_the_steady_kernel() -> None:
    """Every diode blocks while a lone train regenerates: no section has a conducting
    source and the train, at its maximum voltage, pins the catenary. The general path
    solves that with every substation a compensating terminal on the base network
    (``FastCore._solve_compensated``); the steady kernel does the same, and gives the
    general path's answers."""
    net = compile_network(multi_track_line(length_m=LENGTH, n_substations=4, n_posts=4))
    every_off = [L.S_OFF] * net.n_sources  # every diode blocks
    runs, steady_steps, norton_a = _lone_braking(
        net, steps=40, x0_m=10_000.0, dx_m=200.0, p0_w=-2e6, sources=every_off
    )
    assert steady_steps == 39  # every step after the cold first one
    # the compensators cancel each substation's Norton current E/R (45 kA): the currents,
    # about 0 here, agree to rounding of that scale
    for a, b in zip(*runs, strict=True):
        _same(a, b, current_a=norton_a)


def test_braking_into_a_storage_unit_at_its_limit_on_blocked_diodes_is_checked_and_solved(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The metro's case: every diode blocks while a lone train brakes into a converter
    storage unit absorbing at its power limit; the train pins the catenary at its maximum
    voltage. The compensated formulation with a source on a limit piece needs the check on
    the full netlist (``solver._verified``): the steady kernel's answer gets it, and is the
    general path's."""
    from netsim.power.snapshot import parse_snapshot, snapshot_tables
    from tests.power.builders import line, sub

    storage = {
        "id": "B", "chainage_m": 20000.0, "tracks": ["T1"], "series_resistance_ohm": 0.05,
        "technology": "battery", "capacity_kwh": 500.0, "soc_initial": 0.5,
        "efficiency": 0.95, "max_power_w": 1.0e6,
        "open_circuit_voltage": {"soc": [0.0, 1.0], "voltage_v": [3300.0, 3800.0]},
        "control": {"mode": "converter", "charge_above_v": 3650.0, "discharge_below_v": 3400.0},
    }  # fmt: skip
    checked = [0]
    real = steady._verified

    def counted(*args: Any) -> bool:
        checked[0] += 1
        return real(*args)

    monkeypatch.setattr(steady, "_verified", counted)
    data = line(subs=[sub("S1", 0.0), sub("S2", 40000.0)], storage=[storage])
    net = compile_network(snapshot_tables(parse_snapshot(data)))
    runs, steady_steps, norton_a = _lone_braking(
        net, steps=30, x0_m=15_000.0, dx_m=100.0, p0_w=-3e6,
        sources=[L.S_OFF, L.S_OFF, L.S_P_IN],
    )  # fmt: skip
    assert steady_steps == 29 and checked[0] == 29
    for a, b in zip(*runs, strict=True):
        _same(a, b, current_a=norton_a)


def test_converter_steps_whose_sources_keep_their_pieces_end_in_the_kernel(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """With a converter storage unit (not a ``simple`` network) the kernel checks the
    sources' pieces itself (``rules.source_modes``, the rule the general path calls): a step
    where none changes piece ends in the kernel (status 0), not back in Python for the
    re-selection (status 6). Its answers are the general path's (above)."""
    from tests.power.test_stepping import drive, network_with_storage

    statuses: list[int] = []
    real, real_solve = steady._step, steady.steady_solve
    in_steady = [False]  # the steady step's calls, not the continuation's probes

    def spy(*args: Any) -> Any:
        out = real(*args)
        if in_steady[0]:
            statuses.append(int(out[0]))
        return out

    def steady_solve(*args: Any, **kw: Any) -> Any:
        in_steady[0] = True
        try:
            return real_solve(*args, **kw)
        finally:
            in_steady[0] = False

    monkeypatch.setattr(steady, "_step", spy)
    monkeypatch.setattr(solver_module, "steady_solve", steady_solve)
    solver = PowerSolver(network_with_storage("converter"), method="fast")
    assert not solver.storage.source_params(solver.net.tables.substations).simple
    for cond, pos, power in drive(solver, 120, 2.0):
        solver.advance(solver.solve(cond, pos, power, **LIMITS), 2.0)
    assert statuses.count(0) >= 0.8 * len(statuses) > 80


def test_the_collapse_search_probes_in_the_kernel_give_the_reference_answer(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A lone train asking 1.5x what one substation can deliver collapses; the load-factor
    search's probes run in the steady kernel (``steady_search.probe`` and ``search``) and the
    answer is the one of the general path, which runs every probe in Python."""
    from netsim.power.snapshot import parse_snapshot, snapshot_tables
    from tests.power.builders import line, sub, train

    x, e = 30000.0, 3600.0
    p_max = e * e / (4.0 * (0.08 + 0.045e-3 * x))
    in_kernel = [0]
    real, real_search = solver_module.steady_probe, solver_module.steady_search

    def counted(*args: Any, **kw: Any) -> Any:
        out = real(*args, **kw)
        in_kernel[0] += out is not None
        return out

    def counted_search(*args: Any) -> Any:  # the probes the kernel's own loop solved
        out = real_search(*args)
        in_kernel[0] += 0 if out is None else out[1]
        return out

    monkeypatch.setattr(solver_module, "steady_probe", counted)
    monkeypatch.setattr(solver_module, "steady_search", counted_search)
    net = compile_network(
        snapshot_tables(parse_snapshot(line(subs=[sub("S", 0.0)], trains=[train("A", x, 0.0)])))
    )
    results = []
    for enabled in (True, False):
        solver = PowerSolver(net, method="fast", use_kernel=enabled)
        res = solver.solve(
            np.zeros(1, np.int64), np.array([x]), np.array([1.5 * p_max]), max_voltage_v=3900.0
        )
        assert res.status == "voltage_collapse"
        results.append(res)
    assert in_kernel[0] >= 5  # the search's probes, with the kernel on
    _same(*results)


@pytest.mark.parametrize("m", [1, 3, 8, 20])
def test_the_newton_systems_elimination_solves_as_lapack_does(m: int) -> None:
    """``kernel.dense_solve`` (the terminals' Newton steps) against numpy's LAPACK solve on
    random systems that need pivoting (a zero on the diagonal), to rounding; a singular
    system and one with a NaN are refused."""
    rng = np.random.default_rng(m)
    a = rng.normal(size=(m, m)) + m * np.eye(m)
    if m > 1:
        a[0, 0] = 0.0  # the first pivot is another row's
    b = rng.normal(size=m)
    x, work = b.copy(), a.copy()
    assert kernel.dense_solve(work, x)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a @ x, b, rtol=1e-10, atol=1e-10)
    if m > 1:
        singular = a.copy()
        singular[1] = singular[0]
        assert not kernel.dense_solve(singular, b.copy())
    bad = a.copy()
    bad[-1, -1] = np.nan
    assert not kernel.dense_solve(bad, b.copy())
