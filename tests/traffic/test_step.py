"""``plan_step`` and ``move_step`` (one compiled call each) are the sequences of the stages
they replace in the engine's step: ``observe``, ``drive``, the brakes held where SUMO
holds a train and ``prepare_efforts``; ``apply_line_response`` and ``advance``; on the
running slots only."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import STOP_SLOT, drive, new_driver, set_target
from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.simulate import step
from netsim.traffic.state import Commands, new_state
from netsim.traffic.step import move_step, plan_step
from tests.traffic.conftest import stock_dict

HOLD = 0.8


def _setup(n: int = 5):
    stock = RollingStock.model_validate(stock_dict(), strict=False)
    profile = LineProfile.from_ranges(
        start_m=0.0, end_m=30_000.0, gradients=[(0.0, 12_000.0, 8.0), (12_000.0, 30_000.0, -5.0)],
        speed_limits=[(0.0, 30_000.0, 160.0), (9000.0, 11_000.0, 80.0)],
    )  # fmt: skip
    fleet = compile_fleet([stock] * n)
    dirs = np.array([1.0, 1.0, -1.0, 1.0, -1.0][:n])
    state = new_state(fleet, position_m=np.linspace(1000.0, 25_000.0, n), direction=dirs)
    specs = [EnvelopeSpec(float(d), stock.length_m, stock.max_speed_kmh / 3.6,
                          stock.braking.service_deceleration_m_per_s2, stock.rotating_mass_factor)
             for d in dirs]  # fmt: skip
    envelopes = build_envelopes(profile, specs)
    driver = new_driver(fleet, envelopes.row_offset(np.arange(n)))
    stops = state.position_m + dirs * np.array([1500.0, 4000.0, 2500.0, 900.0, 6000.0][:n])
    set_target(driver, fleet, state, profile, slot=STOP_SLOT, trains=np.arange(n),
               position_m=stops, speed_m_per_s=np.zeros(n))  # fmt: skip
    return fleet, state, profile, driver, envelopes


@pytest.mark.parametrize("dt_s", [1.0, 0.5])
def test_plan_step_is_observe_drive_hold_prepare(dt_s: float) -> None:
    fleet, state, profile, driver, envelopes = _setup()
    cmd = Commands.zeros(fleet.n)
    trains = np.array([0, 2, 3, 4], np.intp)  # slot 1 is not running
    stopped = np.array([False, True, False, False])
    checked = 0
    for k in range(120):  # accelerating, cruising, braking to the stops, standing
        if k % 10 == 0:
            a = (copy.deepcopy(state), copy.deepcopy(driver), copy.deepcopy(cmd))
            b = copy.deepcopy(a)
            st, dr, cm = a
            ctx = observe(fleet, st, profile, dt_s=dt_s, trains=trains)
            drive(fleet, st, ctx, dr, envelopes, dt_s=dt_s, out=cm, trains=trains)
            held = trains[stopped]
            cm.fractions[0, held] = 0.0
            cm.fractions[1, held] = HOLD
            plan = prepare_efforts(fleet, st, ctx, cm, dt_s=dt_s, trains=trains)
            want = (plan.electrical.line_draw_w - plan.electrical.regen_offered_w)[trains]
            ctx2, plan2, demand = plan_step(
                fleet, b[0], profile, b[1], envelopes, b[2], dt_s=dt_s, trains=trains,
                stopped=stopped, hold_brake=HOLD,
            )  # fmt: skip
            assert np.array_equal(ctx2.values, ctx.values)
            assert np.array_equal(plan2.values, plan.values)
            assert plan2.dt_s == plan.dt_s
            assert np.array_equal(demand, want)
            assert np.array_equal(b[2].fractions, cm.fractions)
            assert np.array_equal(b[2].emergency, cm.emergency)
            assert np.array_equal(b[1].values, dr.values, equal_nan=True)  # (NaN: no target)
            checked += bool(np.any(demand > 0.0)) + bool(np.any(demand < 0.0))
        step(fleet, state, profile, dt_s=dt_s, commands=cmd, driver=driver, envelopes=envelopes)
    assert checked >= 6  # states with trains drawing and with trains braking electrically


@pytest.mark.parametrize("answered", [True, False])
def test_move_step_is_line_response_then_advance(answered: bool) -> None:
    """With the line's answer (voltages, delivered power: some trains drawing less than
    they asked, some regenerating with part refused) or an ideal supply (None)."""
    fleet, state, profile, driver, envelopes = _setup()
    cmd = Commands.zeros(fleet.n)
    trains = np.array([0, 2, 3, 4], np.intp)
    rng = np.random.default_rng(7)
    checked = 0
    for k in range(120):
        ctx, plan, demand = plan_step(
            fleet, state, profile, driver, envelopes, cmd, dt_s=1.0, trains=trains,
            stopped=np.zeros(trains.size, np.bool_), hold_brake=HOLD,
        )  # fmt: skip
        if k % 10 == 0:
            voltage = rng.uniform(2000.0, 3900.0, trains.size)
            power = demand * rng.uniform(0.3, 1.0, trains.size)  # delivered / accepted
            line = (voltage, power) if answered else None
            a = copy.deepcopy((state, plan, ctx))
            b = copy.deepcopy(a)
            st, pl, cx = a
            if line is not None:
                apply_line_response(
                    fleet, st, pl, cx, pantograph_voltage_v=voltage,
                    accepted_regen_w=np.maximum(-power, 0.0),
                    delivered_power_w=np.maximum(power, 0.0), trains=trains,
                )  # fmt: skip
            advance(fleet, st, pl, cx, trains=trains)
            speed = move_step(fleet, b[0], b[1], b[2], trains=trains, line=line)
            assert np.array_equal(b[0].values, st.values)
            assert np.array_equal(b[0].energy.values, st.energy.values)
            assert np.array_equal(b[1].values, pl.values)
            assert b[1].line_limited == pl.line_limited == answered
            assert b[0].time_s == st.time_s
            assert np.array_equal(speed, st.speed_m_per_s[trains])
            checked += bool(np.any(power < 0.0))
        step(fleet, state, profile, dt_s=1.0, commands=cmd, driver=driver, envelopes=envelopes)
    assert checked >= 2  # states with regeneration refused in part
