"""Brake preparation time and distance (seed 001 eqs. 7–8 and the pneumatic variants)."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.traffic.braking import braking_interval
from netsim.traffic.braking.friction import phi_seed001
from netsim.traffic.braking.preparation import (
    preparation_coefficients,
    preparation_time_s,
)

from .conftest import make_case

B_T = 1000.0 * 0.36 * (160 + 150) / (2 * 160 + 150) * 0.65  # φ at v_b = 160 km/h


def test_electropneumatic_eq8_with_phi_at_initial_speed() -> None:
    result = braking_interval(make_case())
    t_h = 2.0 - 3.0 * (-10.0) / B_T
    assert result.preparation_time_s == pytest.approx(t_h)
    assert result.preparation_distance_m == pytest.approx(160 / 3.6 * t_h)
    assert result.total_distance_m == pytest.approx(
        result.actual_distance_m + result.preparation_distance_m
    )
    assert result.total_time_s == pytest.approx(t_h + sum(result.intervals.time_s))


def test_auto_stop_adds_12_s() -> None:
    plain = braking_interval(make_case())
    auto = braking_interval(make_case(auto_stop=True))
    assert auto.preparation_time_s - plain.preparation_time_s == pytest.approx(12.0)
    assert auto.actual_distance_m == plain.actual_distance_m


def test_descent_lengthens_and_climb_shortens_preparation() -> None:
    times = [
        braking_interval(make_case(gradient_permille=i)).preparation_time_s for i in (-20, 0, 20)
    ]
    assert times[0] > times[1] > times[2]
    assert times[1] == pytest.approx(2.0)


@pytest.mark.parametrize(
    ("brake_type", "axles", "coefficients"),
    [
        ("electropneumatic", None, (2.0, 3.0)),
        ("pneumatic", None, (4.0, 5.0)),
        ("freight_pneumatic", 200, (7.0, 10.0)),
        ("freight_pneumatic", 201, (10.0, 15.0)),
        ("freight_pneumatic", 300, (10.0, 15.0)),
        ("freight_pneumatic", 301, (12.0, 18.0)),
    ],
)
def test_coefficients_by_brake_type_and_length(
    brake_type: str, axles: int | None, coefficients: tuple[float, float]
) -> None:
    assert preparation_coefficients(brake_type, axles=axles) == coefficients
    a, c = coefficients
    got = preparation_time_s(
        brake_type, gradient_permille=-8.0, specific_brake_force_n_per_kn=100.0, axles=axles
    )
    assert got == pytest.approx(a + c * 8.0 / 100.0)


def test_override_and_exclusion() -> None:
    assert braking_interval(make_case(preparation_time_s=7.5)).preparation_time_s == 7.5
    off = braking_interval(make_case(include_preparation=False))
    assert off.preparation_time_s == 0.0
    assert off.total_distance_m == off.actual_distance_m


def test_negative_formula_time_is_refused() -> None:
    with pytest.raises(ValueError, match="negative"):
        preparation_time_s(
            "electropneumatic", gradient_permille=90.0, specific_brake_force_n_per_kn=100.0
        )


def test_phi_seed001_is_decreasing_and_bounded() -> None:
    v = np.linspace(0, 400, 401)
    phi = phi_seed001(v)
    assert np.all(np.diff(phi) < 0)
    assert phi[0] == pytest.approx(0.36)
    assert np.all(phi > 0.18)  # limit 0.18 as v → ∞
