"""The integrator against closed-form solutions (the numbers docs/validation.md quotes)."""

from __future__ import annotations

import math

import pytest

from netsim.traffic import closed_form as cf


@pytest.mark.parametrize("dt_s", [0.5, 1.0, 2.0])
def test_constant_force_is_exact(dt_s: float) -> None:
    r = cf.constant_force(dt_s)
    assert r.speed_error_m_per_s < 1e-9
    assert r.position_error_m < 1e-8


def test_coasting_against_a_plus_c_v2_is_second_order() -> None:
    fine, one, coarse = cf.coasting(0.5), cf.coasting(1.0), cf.coasting(2.0)
    # at 1 s the speed is right to 1e-4 m/s and the position to 5 cm after 1000 s
    assert one.speed_error_m_per_s < 1e-4
    assert one.position_error_m < 0.05
    # halving the step divides the error by ~4 (Heun)
    assert 3.0 < one.speed_error_m_per_s / fine.speed_error_m_per_s < 5.0
    assert 3.0 < coarse.speed_error_m_per_s / one.speed_error_m_per_s < 5.0


@pytest.mark.parametrize("gradient_permille", [-10.0, 0.0, 10.0])
@pytest.mark.parametrize("dt_s", [0.5, 1.0, 2.0])
def test_braking_to_a_stop_on_a_gradient(gradient_permille: float, dt_s: float) -> None:
    r = cf.braking_on_gradient(dt_s, gradient_permille)
    # constant deceleration: the stop inside the step is interpolated exactly
    assert r.speed_error_m_per_s < 1e-9
    assert r.position_error_m < 1e-8


def test_braking_distance_formula_itself() -> None:
    # s = v0²/(2(a + g·i/(1+γ))) on −10 ‰ with a = 0.8 m/s², v0 = 40 m/s, 1+γ = 1.06
    r = cf.braking_on_gradient(1.0, -10.0, v0=40.0)
    expected = 40.0**2 / (2 * (0.8 - 9.80665 * 0.010 / 1.06))
    assert r.value == pytest.approx(expected, rel=1e-12)


def test_first_order_lag_reaches_63_percent_after_tau() -> None:
    r = cf.effort_lag(1.0, tau_s=5.0)
    share = r.value
    assert share == pytest.approx(1 - math.exp(-1), abs=1e-9)
    assert r.speed_error_m_per_s < 1e-9  # mean effort over each step is exact
    assert r.position_error_m < 0.05
