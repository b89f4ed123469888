"""The driver with the real physics: stops within 1 m, never over a limit, modes."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import SIGNAL_SLOT, DriverAction, DriverMode, driver_actions
from netsim.traffic.line_profile import LineProfile
from tests.traffic.conftest import drive_run, stock_dict

LIMITS = [(0.0, 20_000.0, 160.0), (5000.0, 6000.0, 100.0), (8000.0, 8500.0, 60.0)]


def _stock() -> RollingStock:
    return RollingStock.model_validate(stock_dict(), strict=False)


def _line(
    gradient_permille: float, limits: list[tuple[float, float, float]] = LIMITS
) -> LineProfile:
    grads = [(0.0, 20_000.0, gradient_permille)] if gradient_permille else []
    return LineProfile.from_ranges(
        start_m=0.0, end_m=20_000.0, gradients=grads, speed_limits=limits
    )


def _limit_at(head_m: np.ndarray, direction: float, length_m: float = 200.0) -> np.ndarray:
    """Lowest limit over the train's body (head to tail)."""
    v = np.full_like(head_m, np.inf)
    tail = head_m - direction * length_m
    lo_body, hi_body = np.minimum(head_m, tail), np.maximum(head_m, tail)
    for a, b, kmh in LIMITS:
        overlap = (hi_body >= a) & (lo_body <= b)
        v = np.where(overlap, np.minimum(v, kmh / 3.6), v)
    return v


@pytest.mark.parametrize("gradient_permille", [0.0, 10.0, -10.0])
@pytest.mark.parametrize("dt_s", [1.0, 0.5])
def test_stops_within_1_m_and_never_over_a_limit(gradient_permille: float, dt_s: float) -> None:
    run = drive_run(
        [_stock()],
        _line(gradient_permille),
        dt_s=dt_s,
        duration_s=2000.0,
        position_m=[1000.0],
        stop_m=[12_000.0],
    )
    assert run.state.speed_m_per_s[0] == 0.0
    assert abs(run.state.position_m[0] - 12_000.0) < 1.0
    over = run.speed_m_per_s[:, 0] - _limit_at(run.position_m[:, 0], 1.0)
    assert over.max() <= 1e-9, f"{over.max() * 3.6:.3f} km/h over a limit"
    # it really ran at the limits, not crawling (within 2 km/h of 160 somewhere)
    assert run.speed_m_per_s.max() > (158.0 / 3.6)


@pytest.mark.parametrize("dt_s", [1.0, 0.5])
def test_down_direction_stops_and_respects_limits(dt_s: float) -> None:
    run = drive_run(
        [_stock()],
        _line(10.0),
        dt_s=dt_s,
        duration_s=2000.0,
        position_m=[15_000.0],
        direction=[-1.0],
        stop_m=[3000.0],
    )
    assert abs(run.state.position_m[0] - 3000.0) < 1.0
    over = run.speed_m_per_s[:, 0] - _limit_at(run.position_m[:, 0], -1.0)
    assert over.max() <= 1e-9


def test_many_trains_at_once_each_stop_at_their_own_point() -> None:
    starts = [500.0, 2000.0, 4000.0, 7000.0]
    stops = [9000.0, 9500.0, 11_000.0, 14_000.0]
    run = drive_run(
        [_stock()] * 4, _line(-10.0), dt_s=1.0, duration_s=2000.0, position_m=starts, stop_m=stops
    )
    np.testing.assert_array_less(np.abs(run.state.position_m - np.array(stops)), 1.0)


def test_a_red_signal_target_stops_the_train_before_it() -> None:
    # a target (position, 0) in SIGNAL_SLOT, as SUMO would report a red signal
    from netsim.traffic.driver import set_target
    from netsim.traffic.simulate import step
    from netsim.traffic.state import Commands

    run = drive_run(
        [_stock()],
        _line(0.0),
        dt_s=1.0,
        duration_s=60.0,
        position_m=[1000.0],
        stop_m=[15_000.0],
        until_stopped=False,
    )
    fleet, state, driver = run.fleet, run.state, run.driver
    profile = _line(0.0)
    signal = float(state.position_m[0]) + 1500.0
    set_target(
        driver,
        fleet,
        state,
        profile,
        slot=SIGNAL_SLOT,
        trains=np.array([0]),
        position_m=np.array([signal]),
        speed_m_per_s=np.zeros(1),
    )
    from netsim.traffic.envelope import EnvelopeSpec, build_envelopes

    env = build_envelopes(profile, [EnvelopeSpec(1.0, 200.0, 200 / 3.6, 0.6, 1.05)])
    cmd = Commands.zeros(1)
    for _ in range(600):
        step(fleet, state, profile, dt_s=1.0, commands=cmd, driver=driver, envelopes=env)
    assert state.speed_m_per_s[0] == 0.0
    assert signal - 1.0 < state.position_m[0] <= signal + 1e-6


def test_coasting_saves_energy_and_still_stops_on_the_mark() -> None:
    line = _line(0.0, [(0.0, 20_000.0, 160.0)])
    full = drive_run(
        [_stock()], line, dt_s=1.0, duration_s=2000.0, position_m=[1000.0], stop_m=[12_000.0]
    )
    coast = drive_run(
        [_stock()],
        line,
        dt_s=1.0,
        duration_s=2000.0,
        position_m=[1000.0],
        stop_m=[12_000.0],
        mode=DriverMode.COAST,
    )
    assert abs(coast.state.position_m[0] - 12_000.0) < 1.0
    assert DriverAction.COAST in coast.action
    e_full = full.state.energy.line_traction_j[0]
    e_coast = coast.state.energy.line_traction_j[0]
    assert e_coast < 0.97 * e_full  # energy saved ...
    assert coast.time_s[-1] > full.time_s[-1]  # ... at the cost of running time
    # one coasting phase, then braking: no coast/brake/traction chatter
    changes = np.count_nonzero(np.diff(coast.action[:, 0]))
    assert changes <= 6, coast.action[:, 0]


def test_cruise_holds_the_cruising_speed() -> None:
    run = drive_run(
        [_stock()],
        _line(0.0, [(0.0, 20_000.0, 160.0)]),
        dt_s=1.0,
        duration_s=300.0,
        position_m=[1000.0],
        mode=DriverMode.CRUISE,
        until_stopped=False,
    )
    # new_driver(cruise_speed=inf) by default: set one and continue
    from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
    from netsim.traffic.simulate import step
    from netsim.traffic.state import Commands

    driver, state, fleet = run.driver, run.state, run.fleet
    driver.cruise_speed_m_per_s[:] = 120 / 3.6
    profile = _line(0.0, [(0.0, 20_000.0, 160.0)])
    env = build_envelopes(profile, [EnvelopeSpec(1.0, 200.0, 200 / 3.6, 0.6, 1.05)])
    cmd = Commands.zeros(1)
    speeds = []
    for _ in range(150):
        step(fleet, state, profile, dt_s=1.0, commands=cmd, driver=driver, envelopes=env)
        speeds.append(state.speed_m_per_s[0])
    assert speeds[-1] == pytest.approx(120 / 3.6, abs=0.05)
    assert max(speeds[-60:]) <= 120 / 3.6 + 1e-6
    assert driver_actions(cmd)[0] in (DriverAction.CRUISE, DriverAction.BRAKE)


def test_reversal_at_a_terminus_then_back_to_the_start() -> None:
    from netsim.traffic.driver import STOP_SLOT, reverse_trains, set_target
    from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
    from netsim.traffic.simulate import step
    from netsim.traffic.state import Commands

    profile = _line(5.0)
    out = drive_run(
        [_stock()], profile, dt_s=1.0, duration_s=2000.0, position_m=[1000.0], stop_m=[12_000.0]
    )
    fleet, state, driver = out.fleet, out.state, out.driver
    specs = [EnvelopeSpec(d, 200.0, 200 / 3.6, 0.6, 1.05) for d in (1.0, -1.0)]
    env = build_envelopes(profile, specs)
    driver.envelope_row[:] = env.row_offset(np.array([0]))
    reverse_trains(fleet, state, driver, np.array([0]), envelope_row=env.row_offset(np.array([1])))
    assert state.direction[0] == -1.0
    assert state.position_m[0] == pytest.approx(12_000.0 - 200.0, abs=1.0)  # head at the old tail
    set_target(
        driver,
        fleet,
        state,
        profile,
        slot=STOP_SLOT,
        trains=np.array([0]),
        position_m=np.array([1000.0]),
        speed_m_per_s=np.zeros(1),
    )
    cmd = Commands.zeros(1)
    over = 0.0
    for _ in range(2000):
        step(fleet, state, profile, dt_s=1.0, commands=cmd, driver=driver, envelopes=env)
        over = max(over, float(state.speed_m_per_s[0] - _limit_at(state.position_m, -1.0)[0]))
        if state.speed_m_per_s[0] == 0.0 and abs(state.position_m[0] - 1000.0) < 1.0:
            break
    assert abs(state.position_m[0] - 1000.0) < 1.0
    assert over <= 1e-9


@pytest.mark.parametrize("gradient_permille", [-10.0, 10.0])
def test_slow_effort_lag_still_keeps_limits_and_stops(gradient_permille: float) -> None:
    slow = RollingStock.model_validate(stock_dict(effort_time_constant_s=3.0), strict=False)
    run = drive_run(
        [slow],
        _line(gradient_permille),
        dt_s=1.0,
        duration_s=2000.0,
        position_m=[1000.0],
        stop_m=[12_000.0],
    )
    assert abs(run.state.position_m[0] - 12_000.0) < 1.0
    over = run.speed_m_per_s[:, 0] - _limit_at(run.position_m[:, 0], 1.0)
    assert over.max() <= 1e-9
