"""Stepping API: warm-started solves, storage SOC integration and the energy ledger."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.power import EnergyLedger, PowerSolver, check_result, compile_network
from netsim.power.snapshot import parse_snapshot, snapshot_tables
from netsim.power.synthetic import multi_track_line
from tests.power.builders import line, sub

LIMITS = {"max_voltage_v": 3900.0, "min_voltage_v": 2000.0, "zero_power_voltage_v": 1000.0}


def network_with_storage(control: str = "passive", **storage_fields: object):
    storage = {
        "id": "B",
        "chainage_m": 20000.0,
        "tracks": ["T1"],
        "series_resistance_ohm": 0.05,
        "technology": "battery",
        "capacity_kwh": 50.0,
        "soc_initial": 0.5,
        "soc_min": 0.0,
        "soc_max": 1.0,
        "efficiency": 0.95,
        "parallel_resistance_ohm": 5000.0,
        "open_circuit_voltage": {"soc": [0.0, 1.0], "voltage_v": [3300.0, 3800.0]},
    }
    if control == "converter":
        storage.update(
            control={"mode": "converter", "charge_above_v": 3650.0, "discharge_below_v": 3400.0},
            max_power_w=1.5e6,
        )
    storage.update(storage_fields)
    data = line(subs=[sub("S1", 0.0), sub("S2", 40000.0, reversible=True)], storage=[storage])
    return compile_network(snapshot_tables(parse_snapshot(data)))


def drive(solver: PowerSolver, steps: int, dt: float, seed: int = 3):
    """Four trains shuttling along the line with traction and braking phases."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, 40000.0, 4)
    speed = rng.choice([-30.0, 30.0], 4)
    phase = rng.uniform(0.0, 2 * np.pi, 4)
    for k in range(steps):
        pos = pos + speed * dt
        bounce = (pos < 0.0) | (pos > 40000.0)
        speed[bounce] *= -1.0
        pos = np.clip(pos, 0.0, 40000.0)
        power = 4e6 * np.sin(phase + 0.05 * k)
        yield np.zeros(4, np.int64), pos.copy(), power


@pytest.mark.parametrize("method", ["fast", "sparse"])
@pytest.mark.parametrize("control", ["passive", "converter"])
def test_ledger_closes_and_soc_follows_eq9(method: str, control: str) -> None:
    net = network_with_storage(control)
    solver = PowerSolver(net, method=method)
    ledger = EnergyLedger.for_network(net, n_trains=4)
    dt, soc0 = 1.0, float(solver.storage.soc[0])
    stored = 0.0
    for cond, pos, power in drive(solver, 120, dt):
        res = solver.solve(cond, pos, power, **LIMITS)
        assert res.converged, res.message
        assert check_result(solver, res, cond, pos).ok()
        step = solver.advance(res, dt)
        stored += float(step.stored_change_j[0])
        ledger.add(res, dt, step)
    assert ledger.closure_relative() <= 1e-9
    # SOC integrates the stored energy: SOC - SOC0 = stored / E_max
    assert float(solver.storage.soc[0]) - soc0 == pytest.approx(stored / (50.0 * 3.6e6), rel=1e-12)
    assert ledger.storage_charged_j.sum() > 0.0 and ledger.storage_discharged_j.sum() > 0.0
    # regeneration destinations add up to what the line accepted
    parts = (
        ledger.regen_to_trains_j
        + ledger.regen_to_storage_j
        + ledger.regen_to_grid_j
        + ledger.regen_to_losses_j
    )
    assert parts == pytest.approx(ledger.regen_line_j, rel=1e-12)
    assert ledger.regen_total_j == pytest.approx(
        ledger.regen_line_j + ledger.regen_burned_j + ledger.regen_onboard_j
    )
    # storage energy balance: terminal in - out = stored change + losses
    terminal = ledger.storage_charged_j.sum() - ledger.storage_discharged_j.sum()
    assert terminal == pytest.approx(
        ledger.storage_stored_change_j.sum() + ledger.storage_losses_j.sum(), rel=1e-9
    )
    assert ledger.storage_losses_j.sum() > 0.0
    # the per-train accounts split the same totals
    acc = ledger.trains
    for name in ("traction_j", "regen_line_j", "regen_burned_j", "regen_to_trains_j",
                 "regen_to_storage_j", "regen_to_grid_j", "regen_to_losses_j"):  # fmt: skip
        assert getattr(acc, name).sum() == pytest.approx(getattr(ledger, name), rel=1e-12), name
    assert acc.traction_from_regen_j.sum() == pytest.approx(ledger.regen_to_trains_j, rel=1e-12)
    assert np.all(acc.mean_useful_voltage_v >= acc.min_voltage_v)


def test_passive_storage_soc_step_by_hand() -> None:
    net = network_with_storage()
    solver = PowerSolver(net, method="sparse")
    res = solver.solve(np.array([0]), np.array([20000.0]), np.array([3e6]), **LIMITS)
    i_in = -res.source_current_a[2]  # charging current of the storage (after 2 substations)
    e = 3300.0 + 0.5 * 500.0
    p_src = e * i_in - e * e / 5000.0
    d = (0.95 * p_src if p_src > 0 else p_src / 0.95) * 10.0
    solver.advance(res, 10.0)
    assert float(solver.storage.soc[0]) == pytest.approx(0.5 + d / (50.0 * 3.6e6), rel=1e-12)
    assert res.source_voltage_v[2] == pytest.approx(e - 0.05 * res.source_current_a[2], rel=1e-12)


@pytest.mark.parametrize("method", ["fast", "sparse"])
def test_warm_start_gives_the_cold_start_answer(method: str) -> None:
    net = compile_network(multi_track_line(length_m=60000.0, n_substations=4, n_posts=3))
    warm = PowerSolver(net, method=method)
    cold = PowerSolver(net, method=method)
    rng = np.random.default_rng(5)
    cond = rng.integers(0, 2, 8)
    pos = rng.uniform(0.0, 60000.0, 8)
    power = rng.uniform(-4e6, 5e6, 8)
    for _ in range(30):
        pos = np.clip(pos + rng.uniform(-100.0, 100.0, 8), 0.0, 60000.0)
        rw = warm.solve(cond, pos, power, **LIMITS)
        rc = cold.solve(cond, pos, power, warm=False, **LIMITS)
        np.testing.assert_allclose(rw.train_voltage_v, rc.train_voltage_v, rtol=0, atol=1e-8)
        np.testing.assert_array_equal(rw.train_mode, rc.train_mode)
        assert check_result(warm, rw, cond, pos).ok()


def test_fast_and_sparse_agree_over_a_run() -> None:
    net = compile_network(multi_track_line(length_m=80000.0, n_substations=5, n_posts=4))
    fast, sparse = PowerSolver(net, method="fast"), PowerSolver(net, method="sparse")
    rng = np.random.default_rng(11)
    cond = rng.integers(0, 2, 12)
    pos = rng.uniform(0.0, 80000.0, 12)
    for k in range(20):
        pos = np.clip(pos + 50.0, 0.0, 80000.0)
        power = 6e6 * np.sin(np.arange(12) + 0.3 * k)
        rf = fast.solve(cond, pos, power, **LIMITS)
        rs = sparse.solve(cond, pos, power, **LIMITS)
        np.testing.assert_allclose(rf.train_voltage_v, rs.train_voltage_v, rtol=0, atol=4e-9 * 3600)
        np.testing.assert_allclose(
            rf.source_current_a, rs.source_current_a, rtol=0, atol=1e-9 * 1e4
        )
        np.testing.assert_array_equal(rf.source_mode, rs.source_mode)
        assert rf.losses_w == pytest.approx(rs.losses_w, rel=1e-9, abs=1e-3)


@pytest.mark.parametrize("method", ["fast", "sparse"])
def test_colocated_regenerating_trains_share_the_limit_pro_rata(method: str) -> None:
    # three trains pile up at the line end (positions clipped), two regenerating against a
    # diode substation far away: they sit at one point at 3900 V and split what the line takes
    net = compile_network(multi_track_line(length_m=60000.0, n_substations=2, n_posts=1))
    solver = PowerSolver(net, method=method)
    cond = np.zeros(3, np.int64)
    for k in range(5):
        pos = np.full(3, 60000.0)
        power = np.array([-3e6, -1e6, 0.5e6 + 1e5 * k])
        res = solver.solve(cond, pos, power, **LIMITS)
        assert res.converged, res.message
        assert check_result(solver, res, cond, pos).ok()
        if res.train_mode[0] == 1:  # at the limit: curtailment in proportion to the requests
            assert res.train_curtailed_w[0] == pytest.approx(
                3.0 * res.train_curtailed_w[1], rel=1e-9
            )
        assert res.train_voltage_v[0] == res.train_voltage_v[1]


def test_regenerating_trains_on_two_tracks_at_a_paralleling_post() -> None:
    # the post merges both tracks' nodes: two trains there are one electrical point
    net = compile_network(multi_track_line(length_m=60000.0, n_substations=2, n_posts=1))
    post = float(net.tables.ties.position_m[0])
    for method in ("fast", "sparse"):
        solver = PowerSolver(net, method=method)
        cond, pos = np.array([0, 1]), np.array([post, post])
        res = solver.solve(cond, pos, np.array([-6e6, -2e6]), **LIMITS)
        assert res.converged, res.message
        assert check_result(solver, res, cond, pos).ok()
        assert res.train_curtailed_w[0] == pytest.approx(3.0 * res.train_curtailed_w[1], rel=1e-9)
