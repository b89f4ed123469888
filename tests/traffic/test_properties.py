"""Properties that must hold for any requests: energy closes, speeds stay ≥ 0, efforts
stay within their limits (hypothesis draws the requests, gradients and steps)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.simulate import step
from netsim.traffic.state import Commands, new_state
from tests.traffic.conftest import stock_dict

STOCK = RollingStock.model_validate(
    stock_dict(
        onboard_storage={"capacity_kwh": 20.0, "max_power_w": 5e5},
        braking={
            "electric": {
                "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [200.0, 150.0]},
                "max_power_w": 4e6,
            },
            "pneumatic": {
                "service_deceleration_m_per_s2": 0.8,
                "emergency_deceleration_m_per_s2": 1.2,
            },
            "blending": "proportional",
        },
    ),
    strict=False,
)

requests = st.lists(
    st.tuples(
        st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.booleans(), st.integers(1, 40)
    ),  # traction, brake, emergency, steps
    min_size=1,
    max_size=8,
)


@settings(max_examples=40, deadline=None)
@given(
    plan=requests,
    gradient=st.floats(-30.0, 30.0),
    dt_s=st.sampled_from([0.2, 0.5, 1.0, 2.0]),
    v0=st.floats(0.0, 50.0),
)
def test_any_requests_keep_the_ledgers_closed_and_the_state_physical(
    plan: list[tuple[float, float, bool, int]], gradient: float, dt_s: float, v0: float
) -> None:
    fleet = compile_fleet([STOCK, STOCK])
    profile = LineProfile.from_ranges(
        start_m=0.0,
        end_m=200_000.0,
        gradients=[(0.0, 100_000.0, gradient), (100_000.0, 200_000.0, -gradient)],
        curves=[(50_000.0, 60_000.0, 700.0)],
    )
    state = new_state(
        fleet, position_m=np.array([50_000.0, 99_000.0]), speed_m_per_s=np.array([v0, v0])
    )
    cmd = Commands.zeros(2)
    for traction, brake, emergency, steps in plan:
        cmd.traction_fraction[:] = traction
        cmd.brake_fraction[:] = brake
        cmd.emergency[:] = emergency
        for _ in range(steps):
            res = step(fleet, state, profile, dt_s=dt_s, commands=cmd)
            assert np.all(state.speed_m_per_s >= 0.0)
            assert np.all(
                res.plan.traction_mean_n <= res.context.traction_max_n * (1 + 1e-12) + 1.0
            )
            assert np.all(res.plan.electric_brake_mean_n <= res.context.electric_brake_max_n + 1e-6)
            assert np.all((state.storage_soc >= 0.1 - 1e-9) & (state.storage_soc <= 0.9 + 1e-9))
    e = state.energy
    scale = (
        1e6
        + e.traction_wheel_j
        + e.pneumatic_heat_j
        + e.electric_brake_wheel_j
        + np.abs(e.gradient_j)
    )
    dke = state.kinetic_energy_j(fleet) - state.kinetic_initial_j
    mech = (
        e.traction_wheel_j
        - e.electric_brake_wheel_j
        - e.pneumatic_heat_j
        - e.resistance_j
        - e.gradient_j
    )
    np.testing.assert_array_less(np.abs(dke - mech), 1e-9 * scale)
    left = e.line_traction_j - e.regen_accepted_j + e.storage_discharge_j - e.storage_charge_j
    right = (
        e.traction_wheel_j
        - e.electric_brake_wheel_j
        + e.conversion_loss_j
        + e.auxiliaries_j
        + e.rheostat_j
    )
    np.testing.assert_array_less(np.abs(left - right), 1e-9 * scale)
    assert np.all(e.pneumatic_heat_j >= 0.0) and np.all(e.resistance_j >= 0.0)
