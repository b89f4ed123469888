"""Blending policies: electric first, proportional, pneumatic only; service and emergency."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, new_state
from tests.traffic.conftest import StockFactory

SPEED = 100 / 3.6
M_INERTIAL = 400_000 * 1.05


def _split(stock: object, fractions: list[float], *, emergency: bool = False):  # type: ignore[no-untyped-def]
    n = len(fractions)
    fleet = compile_fleet([stock] * n)  # type: ignore[list-item]
    state = new_state(fleet, position_m=np.full(n, 500.0), speed_m_per_s=np.full(n, SPEED))
    ctx = observe(fleet, state, LineProfile.flat(length_m=10_000.0))
    cmd = Commands.zeros(n)
    cmd.brake_fraction[:] = fractions
    cmd.emergency[:] = emergency
    plan = prepare_efforts(fleet, state, ctx, cmd, dt_s=1.0)
    return ctx, plan


def _instant(make_stock: StockFactory, blending: str) -> object:
    return make_stock(
        effort_time_constant_s=0.0,
        braking={
            "electric": {
                "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [200.0, 200.0]},
                "max_power_w": 5.0e6,
            },
            "pneumatic": {
                "service_deceleration_m_per_s2": 0.8,
                "emergency_deceleration_m_per_s2": 1.2,
            },
            "blending": blending,
        },
        adhesion={"model": "muller", "mu0": 0.5, "k_per_kmh": 0.0},
    )


def test_electric_first_uses_electric_up_to_its_power_limit(make_stock: StockFactory) -> None:
    ctx, plan = _split(_instant(make_stock, "electric_first"), [0.1, 0.3, 1.0])
    e_max = min(200e3, 5e6 / SPEED)  # 180 kN: the 5 MW power limit binds at 100 km/h
    assert ctx.electric_brake_max_n[0] == pytest.approx(e_max, rel=1e-3)
    total_max = e_max + M_INERTIAL * 0.8
    total = plan.brake_mean_n
    np.testing.assert_allclose(total / ctx.brake_max_service_n, [0.1, 0.3, 1.0])
    assert ctx.brake_max_service_n[0] == pytest.approx(total_max, rel=1e-3)
    np.testing.assert_allclose(
        plan.electric_brake_mean_n, np.minimum(total, ctx.electric_brake_max_n)
    )
    assert plan.pneumatic_brake_mean_n[0] == 0.0  # 10 %: all electric
    assert plan.pneumatic_brake_mean_n[2] == pytest.approx(M_INERTIAL * 0.8, rel=1e-3)


def test_proportional_keeps_both_brakes_at_the_same_share(make_stock: StockFactory) -> None:
    ctx, plan = _split(_instant(make_stock, "proportional"), [0.1, 0.5, 1.0])
    e_share = plan.electric_brake_mean_n / ctx.electric_brake_max_n
    p_share = plan.pneumatic_brake_mean_n / (M_INERTIAL * 0.8)
    np.testing.assert_allclose(e_share, [0.1, 0.5, 1.0], rtol=1e-9)
    np.testing.assert_allclose(p_share, e_share, rtol=1e-9)


def test_pneumatic_only_regenerates_nothing(make_stock: StockFactory) -> None:
    _, plan = _split(_instant(make_stock, "pneumatic_only"), [0.2, 1.0])
    np.testing.assert_array_equal(plan.electric_brake_mean_n, 0.0)
    np.testing.assert_array_equal(plan.electrical.regen_offered_w, 0.0)
    assert plan.brake_mean_n[1] == pytest.approx(M_INERTIAL * 0.8)


def test_emergency_uses_the_emergency_pneumatic_effort(make_stock: StockFactory) -> None:
    _, service = _split(_instant(make_stock, "electric_first"), [1.0])
    _, emergency = _split(_instant(make_stock, "electric_first"), [1.0], emergency=True)
    extra = emergency.brake_mean_n[0] - service.brake_mean_n[0]
    assert extra == pytest.approx(M_INERTIAL * (1.2 - 0.8), rel=1e-9)


def test_braking_is_capped_by_adhesion(make_stock: StockFactory) -> None:
    stock = make_stock(
        adhesion={"model": "muller", "mu0": 0.08, "k_per_kmh": 0.0}, effort_time_constant_s=0.0
    )
    _, plan = _split(stock, [1.0])
    assert plan.brake_mean_n[0] == pytest.approx(400_000 * 9.80665 * 0.08)
