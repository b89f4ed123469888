"""Constant φ and w: the interval sum and the simulation equal the single closed form."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.traffic.braking import BrakingCase, braking_interval, braking_simulation
from netsim.traffic.braking.interval import interval_edges_kmh
from netsim.traffic.braking.motion import G_M_PER_S2, XI_NUMERATOR

from .conftest import constant_table, make_case

PHI, W = 0.25, 4.0


def closed_form(
    v1_kmh: float, v2_kmh: float, factor: float, grade_permille: float
) -> tuple[float, float]:
    """SI: a = g·(φϑ + (w + i)/1000)/(1+γ); S = (v1² − v2²)/(2a), t = (v1 − v2)/a."""
    a = G_M_PER_S2 * (PHI * 0.65 + (W + grade_permille) / 1000.0) / factor
    v1, v2 = v1_kmh / 3.6, v2_kmh / 3.6
    return (v1**2 - v2**2) / (2 * a), (v1 - v2) / a


def constant_case(**overrides: object) -> BrakingCase:
    data: dict[str, object] = {
        "friction": {"table": constant_table(PHI)},
        "resistance": {"table": constant_table(W)},
        "gradient_permille": 0,
        "include_preparation": False,
    }
    return make_case(**(data | overrides))


@pytest.mark.parametrize("factor", [1.0, 1.041, 1.084])
@pytest.mark.parametrize("step", [10.0, 7.0, 160.0])
def test_interval_sum_equals_closed_form(factor: float, step: float) -> None:
    xi_si = 12.96 * G_M_PER_S2 / factor  # the exact constant behind the paper's 127
    result = braking_interval(constant_case(rotating_mass_factor=factor, step_kmh=step, xi=xi_si))
    s, t = closed_form(160, 0, factor, 0)
    assert result.actual_distance_m == pytest.approx(s, rel=1e-12)
    assert result.total_time_s == pytest.approx(t, rel=1e-12)


def test_default_xi_is_the_papers_127() -> None:
    """Without ``xi`` the interval method uses 127/(1+γ): 0.11 % longer than SI with g = 9.81."""
    result = braking_interval(constant_case())
    s, _ = closed_form(160, 0, 1.084, 0)
    assert result.xi == pytest.approx(XI_NUMERATOR / 1.084)
    assert result.actual_distance_m == pytest.approx(s * 12.96 * G_M_PER_S2 / 127.0, rel=1e-12)


@pytest.mark.parametrize("grade", [-10.0, 0.0, 12.0])
def test_gradient_and_final_speed(grade: float) -> None:
    factor = 1.084
    case = constant_case(gradient_permille=grade, to_kmh=35, xi=12.96 * G_M_PER_S2 / factor)
    s, t = closed_form(160, 35, factor, grade)
    interval = braking_interval(case)
    assert interval.actual_distance_m == pytest.approx(s, rel=1e-12)
    assert interval.total_time_s == pytest.approx(t, rel=1e-12)
    assert interval.intervals.to_kmh[-1] == 35.0


def test_simulation_matches_closed_form_with_constant_forces() -> None:
    case = constant_case(method="simulation", gradient_permille=-10)
    s, t = closed_form(160, 0, 1.084, -10)
    result = braking_simulation(case)
    assert result.actual_distance_m == pytest.approx(s, rel=1e-9)
    assert result.total_time_s == pytest.approx(t, rel=1e-9)
    np.testing.assert_allclose(result.intervals.friction, PHI, rtol=1e-12)


def test_interval_edges() -> None:
    np.testing.assert_allclose(interval_edges_kmh(160, 0, 10), np.arange(160, -1, -10))
    np.testing.assert_allclose(interval_edges_kmh(25, 0, 10), [25, 15, 5, 0])
    np.testing.assert_allclose(interval_edges_kmh(100, 40, 100), [100, 40])


def test_mean_deceleration_eq13_on_the_level_equals_constant_deceleration() -> None:
    """On the level with constant forces, eq. 13 returns the constant deceleration itself."""
    factor = 1.084
    result = braking_interval(constant_case(xi=12.96 * G_M_PER_S2 / factor))
    a = G_M_PER_S2 * (PHI * 0.65 + W / 1000.0) / factor
    assert result.mean_deceleration_m_per_s2 == pytest.approx(a, rel=1e-12)


def test_mean_deceleration_eq13_removes_the_gradient() -> None:
    """Eq. 13 adds −g·i/(1+γ): the deceleration brakes + resistance give, as on the level."""
    factor = 1.084
    xi = 12.96 * G_M_PER_S2 / factor
    level = braking_interval(constant_case(xi=xi))
    descent = braking_interval(constant_case(xi=xi, gradient_permille=-10))
    assert descent.actual_distance_m > level.actual_distance_m
    assert descent.mean_deceleration_m_per_s2 == pytest.approx(
        level.mean_deceleration_m_per_s2, rel=1e-12
    )
