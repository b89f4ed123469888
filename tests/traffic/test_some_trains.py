"""The step's kernels on some trains only (the engine's running slots): the same numbers
for those trains as a step of every train, and nothing changed for the others."""

from __future__ import annotations

import numpy as np

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import STOP_SLOT, DriverState, drive, new_driver, set_target
from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.envelope import EnvelopeSpec, SpeedEnvelopes, build_envelopes
from netsim.traffic.fleet import Fleet, compile_fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.state import Commands, TrainState, new_state
from tests.traffic.conftest import stock_dict

PROFILE = LineProfile.from_ranges(
    start_m=0.0,
    end_m=20_000.0,
    gradients=[(3000.0, 6000.0, 10.0)],
    curves=[],
    speed_limits=[(0.0, 20_000.0, 160.0)],
)
#: a different pantograph voltage for each train (an index mix-up shows), and the line
#: delivering what each asks less 30 % of its motors' draw (traction cut to 70 %)
VOLTAGE_V = np.array([2900.0, 2600.0, 2300.0])
SHORTFALL = 0.3


def _setup() -> tuple[Fleet, TrainState, DriverState, SpeedEnvelopes, Commands]:
    stock = RollingStock.model_validate(stock_dict(), strict=False)
    fleet = compile_fleet([stock] * 3)
    state = new_state(fleet, position_m=np.array([500.0, 2500.0, 4500.0]))
    spec = EnvelopeSpec(1.0, stock.length_m, stock.max_speed_kmh / 3.6, 0.8, 1.05)
    envelopes = build_envelopes(PROFILE, [spec] * 3)
    driver = new_driver(fleet, envelopes.row_offset(np.arange(3)))
    set_target(driver, fleet, state, PROFILE, slot=STOP_SLOT, trains=np.arange(3),
               position_m=np.array([15_000.0, 16_000.0, 17_000.0]),
               speed_m_per_s=np.zeros(3))  # fmt: skip
    return fleet, state, driver, envelopes, Commands.zeros(3)


def _steps(trains: np.ndarray | None, steps: int) -> TrainState:
    fleet, state, driver, envelopes, cmd = _setup()
    which = np.arange(3) if trains is None else trains
    for _ in range(steps):
        ctx = observe(fleet, state, PROFILE, dt_s=1.0, trains=trains)
        drive(fleet, state, ctx, driver, envelopes, dt_s=1.0, out=cmd, trains=trains)
        plan = prepare_efforts(fleet, state, ctx, cmd, dt_s=1.0, trains=trains)
        elec = plan.electrical
        short = SHORTFALL * elec.motor_w[which]
        apply_line_response(
            fleet, state, plan, ctx,
            pantograph_voltage_v=VOLTAGE_V[which],
            accepted_regen_w=plan.electrical.regen_offered_w[which],
            delivered_power_w=elec.line_draw_w[which] - short,
            trains=trains,
        )  # fmt: skip
        advance(fleet, state, plan, ctx, trains=trains)
    return state


def test_a_step_of_some_trains_is_that_of_all_for_them_and_leaves_the_others() -> None:
    every = _steps(None, 200)
    some = _steps(np.array([0, 2], np.intp), 200)
    untouched = _setup()[1]
    assert every.speed_m_per_s[1] > 10.0  # the left-out train would have moved
    for k in (0, 2):
        np.testing.assert_array_equal(some.values[:, k], every.values[:, k])
        np.testing.assert_array_equal(some.energy.values[:, k], every.energy.values[:, k])
    np.testing.assert_array_equal(some.values[:, 1], untouched.values[:, 1])
    np.testing.assert_array_equal(some.energy.values[:, 1], 0.0)
    # the line's answer reached each train by its own entry (the voltage is kept for the
    # next step's efficiency estimate)
    assert list(some.pantograph_voltage_v[[0, 2]]) == [2900.0, 2300.0]
