"""Energy: the mechanical and electrical ledgers close; efficiencies; storage; SUMO sync."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.efforts import EffortPlan
from netsim.traffic.forces import G_M_PER_S2
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import EnergyLedger, TrainState, sync_from_sumo
from tests.traffic.conftest import Run, drive_run, stock_dict

HILLY = LineProfile.from_ranges(
    start_m=0.0,
    end_m=30_000.0,
    gradients=[(2000.0, 6000.0, 12.0), (6000.0, 9000.0, -15.0), (12_000.0, 14_000.0, 8.0)],
    curves=[(3000.0, 4000.0, 600.0), (10_000.0, 11_000.0, 1200.0)],
    speed_limits=[(0.0, 30_000.0, 160.0), (9000.0, 10_000.0, 90.0)],
)


def _stock(**overrides: object) -> RollingStock:
    return RollingStock.model_validate(stock_dict(**overrides), strict=False)


def _mechanical_residual(run: Run) -> np.ndarray:
    e = run.state.energy
    dke = run.state.kinetic_energy_j(run.fleet) - run.state.kinetic_initial_j
    works = (
        e.traction_wheel_j
        - e.electric_brake_wheel_j
        - e.pneumatic_heat_j
        - e.resistance_j
        - e.gradient_j
        + e.correction_j
    )
    return dke - works  # type: ignore[no-any-return]


def _electrical_residual(e: EnergyLedger) -> np.ndarray:
    left = e.line_traction_j - e.regen_accepted_j + e.storage_discharge_j - e.storage_charge_j
    right = (
        e.traction_wheel_j
        - e.electric_brake_wheel_j
        + e.conversion_loss_j
        + e.auxiliaries_j
        + e.rheostat_j
    )
    return left - right  # type: ignore[no-any-return]


def _hilly_run(stock: RollingStock, **kw: object) -> Run:
    return drive_run(
        [stock, stock],
        HILLY,
        dt_s=1.0,
        duration_s=3000.0,
        position_m=[500.0, 1500.0],
        stop_m=[20_000.0, 25_000.0],
        **kw,
    )  # type: ignore[arg-type]


def test_work_energy_balance_closes_to_round_off_over_a_run() -> None:
    run = _hilly_run(_stock())
    e = run.state.energy
    scale = e.traction_wheel_j
    assert np.all(scale > 1e8)  # a real run: hundreds of MJ
    np.testing.assert_array_less(np.abs(_mechanical_residual(run)), 1e-9 * scale)
    np.testing.assert_array_less(np.abs(_electrical_residual(e)), 1e-9 * scale)
    assert np.all(e.pneumatic_heat_j > 0) and np.all(e.electric_brake_wheel_j > 0)


def test_gradient_work_matches_the_potential_energy_change() -> None:
    run = _hilly_run(_stock())
    fleet, state = run.fleet, run.state

    # mean elevation of each train body, start and end (exact: gradients constant there)
    def mean_h(head: np.ndarray) -> np.ndarray:
        tail = head - fleet.length_m
        return 0.5 * (HILLY.elevation_at(head) + HILLY.elevation_at(tail))  # type: ignore[no-any-return]

    dpe = fleet.mass_kg * G_M_PER_S2 * (mean_h(state.position_m) - mean_h(run.position_m[0]))
    # the integrator takes the gradient at the predicted mid-step position; over the whole
    # run the booked gradient work differs from m·g·Δh by less than 0.1 % of the climb work
    climb = fleet.mass_kg * G_M_PER_S2 * 12e-3 * 4000
    np.testing.assert_array_less(np.abs(state.energy.gradient_j - dpe), 1e-3 * climb)


def test_efficiency_chain_round_trip() -> None:
    stock = _stock(efficiency={"mechanical": 0.95, "electrical": 0.9}, auxiliary_power_w=0.0)
    run = _hilly_run(stock)
    e = run.state.energy
    # no storage, ideal line: pantograph energy = wheel/(η_m η_e) in traction; regenerated
    # = wheel·η_m·η_e in braking, so the losses are exactly those two terms
    eta = 0.95 * 0.9
    traction_loss = e.traction_wheel_j * (1 / eta - 1)
    brake_loss = e.electric_brake_wheel_j * (1 - eta)
    np.testing.assert_allclose(e.conversion_loss_j, traction_loss + brake_loss, rtol=1e-9)
    # the line sees the net of the two per step (traction fades while braking builds up)
    np.testing.assert_allclose(
        e.line_traction_j - e.regen_offered_j,
        e.traction_wheel_j / eta - e.electric_brake_wheel_j * eta,
        rtol=1e-9,
    )
    np.testing.assert_allclose(e.regen_accepted_j, e.regen_offered_j)


def test_efficiency_tables_by_speed_and_current_are_used() -> None:
    stock = _stock(
        efficiency={
            "mechanical": {"speed_kmh": [0.0, 200.0], "efficiency": [0.9, 0.98]},
            "electrical": {"current_a": [0.0, 2000.0], "efficiency": [0.8, 0.95]},
        }
    )
    run = _hilly_run(stock)
    e = run.state.energy
    np.testing.assert_array_less(np.abs(_electrical_residual(e)), 1e-9 * e.traction_wheel_j)
    ratio = e.traction_wheel_j / (e.line_traction_j - e.auxiliaries_j * 0)  # overall
    assert np.all((ratio > 0.9 * 0.8 * 0.9) & (ratio < 0.98 * 0.95))


def test_auxiliaries_are_drawn_all_the_time() -> None:
    run = _hilly_run(_stock(auxiliary_power_w=250_000.0))
    np.testing.assert_allclose(run.state.energy.auxiliaries_j, 250_000.0 * run.state.time_s)


def test_line_refusing_regeneration_burns_it_in_the_rheostat() -> None:
    def half_line(plan: EffortPlan, state: TrainState) -> tuple[np.ndarray, np.ndarray]:
        return np.full(len(state.speed_m_per_s), 3000.0), 0.5 * plan.electrical.regen_offered_w

    braking = stock_dict()["braking"]
    braking["electric"]["rheostat_max_power_w"] = 1e7
    run = _hilly_run(_stock(braking=braking), line=half_line)
    e = run.state.energy
    np.testing.assert_allclose(e.regen_accepted_j + e.rheostat_j, e.regen_offered_j, rtol=1e-12)
    # the line took half the start-of-step power; the step's real regeneration is a little
    # lower (the train slows within the step), so slightly more than half is accepted
    share = e.rheostat_j / e.regen_offered_j
    assert np.all((share > 0.45) & (share <= 0.5))
    np.testing.assert_array_less(np.abs(_electrical_residual(e)), 1e-9 * e.traction_wheel_j)
    np.testing.assert_array_less(np.abs(_mechanical_residual(run)), 1e-9 * e.traction_wheel_j)


def test_without_rheostat_the_pneumatic_brake_takes_over() -> None:
    def refusing_line(plan: EffortPlan, state: TrainState) -> tuple[np.ndarray, np.ndarray]:
        return np.full(len(state.speed_m_per_s), 3000.0), np.zeros(len(state.speed_m_per_s))

    accepting = _hilly_run(_stock())
    refused = _hilly_run(_stock(), line=refusing_line)
    e = refused.state.energy
    assert np.all(e.regen_accepted_j == 0.0)
    # the cut is computed with the start-of-step power; what the step really generated
    # beyond it (µJ..J) is booked as burned on board
    assert np.all(e.rheostat_j < 1e-6 * e.pneumatic_heat_j)
    # the electric brake only covers auxiliaries now; pneumatic heat takes the rest
    assert np.all(e.pneumatic_heat_j > 2 * accepting.state.energy.pneumatic_heat_j)
    # and the trains still stop on their marks
    np.testing.assert_array_less(np.abs(refused.state.position_m - [20_000.0, 25_000.0]), 1.0)


def test_delivered_power_below_demand_cuts_traction() -> None:
    """The line delivers what the power solver's limitation table allows at 2200 V (2/7 of
    the demand on a 2000→2700 V ramp): traction is cut to that, the trip takes longer and
    the mechanical ledger still closes. The table is the power solver's (its one owner)."""
    from netsim.power.limitation import Limitation

    table = Limitation.from_tables([((2000.0, 2700.0), (0.0, 1.0))])

    def weak_line(plan: EffortPlan, state: TrainState) -> tuple[np.ndarray, np.ndarray]:
        n = len(state.speed_m_per_s)
        voltage = np.full(n, 2200.0)
        share = table.take(np.zeros(n, np.int64)).at(voltage)
        return voltage, plan.electrical.regen_offered_w, plan.electrical.line_draw_w * share

    stock = _stock()
    strong = _hilly_run(stock)
    weak = _hilly_run(stock, line=weak_line)
    # at 2200 V only 2/7 of the power: the same trip takes much longer
    assert weak.time_s[-1] > 1.2 * strong.time_s[-1]
    np.testing.assert_array_less(
        np.abs(_mechanical_residual(weak)), 1e-9 * strong.state.energy.traction_wheel_j
    )


def test_onboard_storage_takes_regeneration_first_and_gives_it_back() -> None:
    stock = _stock(
        onboard_storage={
            "capacity_kwh": 50.0,
            "max_power_w": 1.0e6,
            "efficiency": 0.9,
            "soc_initial": 0.5,
        }
    )
    run = _hilly_run(stock)
    e = run.state.energy
    assert np.all(e.storage_charge_j > 0) and np.all(e.storage_discharge_j > 0)
    np.testing.assert_array_less(np.abs(_electrical_residual(e)), 1e-9 * e.traction_wheel_j)
    cap = 50.0 * 3.6e6
    soc_change = (0.9 * e.storage_charge_j - e.storage_discharge_j / 0.9) / cap
    np.testing.assert_allclose(run.state.storage_soc, 0.5 + soc_change, atol=1e-12)
    assert np.all((run.state.storage_soc >= 0.1 - 1e-12) & (run.state.storage_soc <= 0.9 + 1e-12))


def test_sync_from_sumo_books_the_difference() -> None:
    run = _hilly_run(_stock())
    fleet, state = run.fleet, run.state
    state.speed_m_per_s[:] = [20.0, 30.0]
    before = state.kinetic_energy_j(fleet).copy()
    sync_from_sumo(
        fleet, state, speed_m_per_s=np.array([18.0, 30.0]), position_m=state.position_m.copy()
    )
    assert state.speed_m_per_s[0] == 18.0
    np.testing.assert_allclose(state.energy.correction_j, state.kinetic_energy_j(fleet) - before)
    assert state.energy.correction_j[0] == pytest.approx(
        -0.5 * fleet.inertial_mass_kg[0] * (400 - 324)
    )


def test_sync_from_sumo_of_some_trains_leaves_the_others() -> None:
    run = _hilly_run(_stock())
    fleet, state = run.fleet, run.state
    state.speed_m_per_s[:] = [20.0, 30.0]
    x0 = state.position_m.copy()
    sync_from_sumo(
        fleet, state, speed_m_per_s=np.array([25.0]), position_m=np.array([x0[1] + 3.0]),
        trains=np.array([1]),
    )  # fmt: skip
    assert list(state.speed_m_per_s) == [20.0, 25.0]
    assert list(state.position_m) == [x0[0], x0[1] + 3.0]
    assert state.energy.correction_j[0] == 0.0
    assert state.energy.correction_j[1] == pytest.approx(
        0.5 * fleet.inertial_mass_kg[1] * (625 - 900)
    )
