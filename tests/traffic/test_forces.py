"""Effort limits: power, adhesion (Muller, Curtius–Kniffler, table) and the Davis law."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.quantities import MAX_POWER_W
from netsim.traffic.efforts import observe
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.forces import davis_resistance_n
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import new_state
from tests.traffic.conftest import StockFactory

G = 9.80665
SPEEDS_KMH = np.array([0.0, 20.0, 50.0, 100.0, 150.0, 200.0])  # on the 0.05 km/h grid


def _limits(stock: object) -> tuple[np.ndarray, np.ndarray]:
    fleet = compile_fleet([stock] * len(SPEEDS_KMH))  # type: ignore[list-item]
    state = new_state(
        fleet, position_m=np.full(len(SPEEDS_KMH), 500.0), speed_m_per_s=SPEEDS_KMH / 3.6
    )
    ctx = observe(fleet, state, LineProfile.flat(length_m=10_000.0))
    return ctx.traction_max_n, ctx.brake_max_service_n


@pytest.mark.parametrize(
    ("adhesion", "mu"),
    [
        ({"model": "muller", "mu0": 0.33, "k_per_kmh": 0.008}, lambda v: 0.33 / (1 + 0.008 * v)),
        ({"model": "curtius_kniffler", "scale": 0.9}, lambda v: 0.9 * (7.5 / (v + 44) + 0.161)),
        (
            {"model": "table", "speed_kmh": [0.0, 100.0, 300.0], "mu": [0.3, 0.2, 0.1]},
            lambda v: np.interp(v, [0.0, 100.0, 300.0], [0.3, 0.2, 0.1]),
        ),
    ],
)
def test_adhesion_caps_traction_and_braking(make_stock: StockFactory, adhesion, mu) -> None:  # type: ignore[no-untyped-def]
    # efforts far above adhesion so that μ(v) is what binds
    stock = make_stock(
        adhesion=adhesion,
        traction={
            "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [3000.0, 3000.0]},
            "max_power_w": MAX_POWER_W,
            "motored_weight_share": 0.4,
        },
        braking={
            "electric": {
                "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [3000.0, 3000.0]},
                "max_power_w": MAX_POWER_W,
            },
            "pneumatic": {
                "service_deceleration_m_per_s2": 5.0,
                "emergency_deceleration_m_per_s2": 5.0,
            },
        },
    )
    traction, brake = _limits(stock)
    weight = 400_000.0 * G
    expected_mu = mu(SPEEDS_KMH)
    np.testing.assert_allclose(traction, 0.4 * weight * expected_mu, rtol=1e-12)
    np.testing.assert_allclose(brake, weight * expected_mu, rtol=1e-12)


def test_traction_is_effort_table_then_power_limited(make_stock: StockFactory) -> None:
    stock = make_stock(
        traction={
            "effort": {"speed_kmh": [0.0, 100.0, 200.0], "force_kn": [300.0, 250.0, 200.0]},
            "max_power_w": 6e6,
            "motored_weight_share": 1.0,
        },
        adhesion={"model": "muller", "mu0": 1.0, "k_per_kmh": 0.0},
    )
    traction, _ = _limits(stock)
    v = SPEEDS_KMH / 3.6
    table = np.interp(SPEEDS_KMH, [0.0, 100.0, 200.0], [300e3, 250e3, 200e3])
    with np.errstate(divide="ignore"):
        expected = np.minimum(table, np.where(v > 0, 6e6 / v, np.inf))
    np.testing.assert_allclose(traction, expected, rtol=1e-12)
    assert traction[-1] == pytest.approx(6e6 / (200 / 3.6))  # power-limited at the top


def test_off_grid_speed_is_within_nearest_node_tolerance(make_stock: StockFactory) -> None:
    stock = make_stock()
    fleet = compile_fleet([stock])
    state = new_state(fleet, position_m=np.array([500.0]), speed_m_per_s=np.array([123.456 / 3.6]))
    ctx = observe(fleet, state, LineProfile.flat(length_m=10_000.0))
    exact = min(300e3, 6e6 / (123.456 / 3.6))
    assert ctx.traction_max_n[0] == pytest.approx(exact, rel=3e-4)


def test_davis_resistance_and_curve_and_gradient(make_stock: StockFactory) -> None:
    v = np.array([0.0, 10.0, 50.0])
    r = davis_resistance_n(v, np.full(3, 4000.0), np.full(3, 60.0), np.full(3, 7.0))
    np.testing.assert_allclose(r, 4000 + 60 * v + 7 * v**2)
    # train (200 m) entirely on +5 ‰ inside a 500 m curve: m·g·5‰ and m·g·(800/500)‰
    fleet = compile_fleet([make_stock()])
    profile = LineProfile.from_ranges(
        start_m=0.0,
        end_m=5000.0,
        gradients=[(1000.0, 3000.0, 5.0)],
        curves=[(1000.0, 3000.0, 500.0)],
    )
    up = new_state(fleet, position_m=np.array([2000.0]))
    ctx = observe(fleet, up, profile)
    assert ctx.grade_force_n[0] == pytest.approx(400_000 * G * 0.005)
    assert ctx.curve_force_n[0] == pytest.approx(400_000 * G * 0.0016)
    # running down the same place the gradient changes sign, the curve does not
    down = new_state(fleet, position_m=np.array([2000.0]), direction=np.array([-1.0]))
    ctx = observe(fleet, down, profile)
    assert ctx.grade_force_n[0] == pytest.approx(-400_000 * G * 0.005)
    assert ctx.curve_force_n[0] == pytest.approx(400_000 * G * 0.0016)
    # head 50 m past the start of the gradient: the mean over 200 m is a quarter of it
    half = new_state(fleet, position_m=np.array([1050.0]))
    assert observe(fleet, half, profile).grade_force_n[0] == pytest.approx(
        400_000 * G * 0.005 * 50 / 200
    )


def test_mixed_fleet_reads_each_trains_own_tables(make_stock: StockFactory) -> None:
    fast = make_stock(max_speed_kmh=200.0)
    slow = make_stock(
        max_speed_kmh=120.0,
        traction={
            "effort": {"speed_kmh": [0.0, 120.0], "force_kn": [150.0, 100.0]},
            "max_power_w": 2e6,
            "motored_weight_share": 1.0,
        },
    )
    speeds = np.array([50.0, 50.0, 100.0, 100.0]) / 3.6
    mixed = compile_fleet([fast, slow, slow, fast])
    state = new_state(mixed, position_m=np.full(4, 500.0), speed_m_per_s=speeds)
    got = observe(mixed, state, LineProfile.flat(length_m=10_000.0)).traction_max_n
    for i, stock in enumerate([fast, slow, slow, fast]):
        alone = compile_fleet([stock])
        one = new_state(alone, position_m=np.array([500.0]), speed_m_per_s=speeds[i : i + 1])
        expected = observe(alone, one, LineProfile.flat(length_m=10_000.0)).traction_max_n[0]
        assert got[i] == expected
    assert got[1] != got[0]  # the types really differ
