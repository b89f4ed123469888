"""Cross-check against netsim's train dynamics (``netsim.traffic``, written independently).

The dynamics step models the friction brake as a constant force m·(1+γ)·a_emergency; the
braking calculator's simulation gets the same force from a constant friction table
(φ·ϑ·m·g = m·(1+γ)·a). Same train (the kiss-3kv scenario's KISS: mass, 1+γ, Davis
resistance), level track, no preparation, no effort lag, adhesion not limiting: the two
integrators (Heun with exact stop there, RK4 here) and the interval method must stop the
train at the same point.
"""

from __future__ import annotations

import numpy as np
import pytest

from netsim.scenario import load_scenario
from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.braking import braking_interval, braking_simulation
from netsim.traffic.braking.motion import G_M_PER_S2
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.simulate import step
from netsim.traffic.state import Commands, new_state

from .conftest import REPO, constant_table, make_case

V0_KMH = 160.0


def _dynamics_stop(stock: RollingStock, dt_s: float) -> float:
    """Emergency stop with netsim.traffic's real step; returns the stopping distance, m."""
    data = stock.model_dump()
    data["effort_time_constant_s"] = 0.0
    data["adhesion"] = {"model": "table", "speed_kmh": [0.0, 400.0], "mu": [0.9, 0.9]}
    data["braking"]["electric"] = None
    data["braking"]["blending"] = "pneumatic_only"
    fleet = compile_fleet([RollingStock.model_validate(data)])
    state = new_state(fleet, position_m=np.array([0.0]), speed_m_per_s=np.array([V0_KMH / 3.6]))
    commands = Commands.zeros(1)
    commands.brake_fraction[:] = 1.0
    commands.emergency[:] = True
    profile = LineProfile.flat(length_m=5000.0)
    for _ in range(100_000):
        if state.speed_m_per_s[0] <= 0.0:
            break
        step(fleet, state, profile, dt_s=dt_s, commands=commands)
    assert state.speed_m_per_s[0] == 0.0
    return float(state.position_m[0])


def test_braking_simulation_agrees_with_train_dynamics() -> None:
    stock = load_scenario(REPO / "timetables" / "kiss-3kv.yaml").rolling_stock["kiss"]
    factor = stock.rotating_mass_factor
    a_e = stock.braking.pneumatic.emergency_deceleration_m_per_s2
    davis = stock.davis
    case = make_case(
        method="simulation",
        mass_t=stock.tare_mass_t + stock.load_mass_t,
        rotating_mass_factor=factor,
        from_kmh=V0_KMH,
        gradient_permille=0,
        include_preparation=False,
        friction={"table": constant_table(factor * a_e / (0.65 * G_M_PER_S2))},
        resistance={"davis": davis.model_dump()},
    )
    ours = braking_simulation(case)
    fine_interval = braking_interval(
        case.model_copy(
            update={"step_kmh": 0.25, "evaluate_at": "mean", "xi": 12.96 * G_M_PER_S2 / factor}
        )
    )
    theirs = _dynamics_stop(stock, dt_s=0.01)
    # bounds: resistance between its values at standstill and at v0 adds to the brake
    v0, inertial = V0_KMH / 3.6, case.mass_t * 1e3 * factor
    a_low = a_e + davis.a_n / inertial
    a_high = (
        a_e + (davis.a_n + davis.b_n_per_m_per_s * v0 + davis.c_n_per_m_per_s2 * v0**2) / inertial
    )
    assert v0**2 / (2 * a_high) < theirs < v0**2 / (2 * a_low)
    assert ours.actual_distance_m == pytest.approx(theirs, rel=1e-6)
    assert fine_interval.actual_distance_m == pytest.approx(theirs, rel=1e-6)
