"""The time-stepped simulation against the interval method, closed forms and energy."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.errors import SolverError
from netsim.traffic.braking import (
    BrakingCase,
    braking_interval,
    braking_simulation,
    load_case,
    solve,
)
from netsim.traffic.braking import simulation as sim_module
from netsim.traffic.braking.motion import G_M_PER_S2
from netsim.traffic.braking.simulation import simulate_stops
from netsim.traffic.braking.sweep import sweep_initial_speed

from .conftest import TABLE2_DIR, constant_table, make_case

STEPS_KMH = [20.0, 10.0, 5.0, 2.5, 1.25]


def _continuous(**overrides: object) -> dict[str, object]:
    """Seed 001 formulas (continuous φ and w), ξ pinned so both methods share the constant."""
    return {"xi": 117.0, "include_preparation": False} | overrides


@pytest.fixture(scope="module")
def reference() -> float:
    return braking_simulation(make_case(method="simulation", **_continuous())).actual_distance_m


def test_interval_mean_speed_converges_to_simulation_at_second_order(reference: float) -> None:
    errors = []
    for step in STEPS_KMH:
        result = braking_interval(make_case(step_kmh=step, evaluate_at="mean", **_continuous()))
        errors.append(abs(result.actual_distance_m - reference))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 3.5)
    assert np.all(ratios < 4.5)
    assert errors[-1] / reference < 2e-6


def test_interval_upper_and_lower_bracket_the_simulation_at_first_order(reference: float) -> None:
    """φ falls and the net force falls with speed here: upper-speed values overestimate S."""
    uppers, lowers = [], []
    for step in STEPS_KMH:
        uppers.append(braking_interval(make_case(step_kmh=step, **_continuous())).actual_distance_m)
        lower = make_case(step_kmh=step, evaluate_at="lower", **_continuous())
        lowers.append(braking_interval(lower).actual_distance_m)
    up, low = np.array(uppers) - reference, reference - np.array(lowers)
    assert np.all(up > 0) and np.all(low > 0)
    np.testing.assert_allclose(up[:-1] / up[1:], 2.0, rtol=0.15)
    np.testing.assert_allclose(low[:-1] / low[1:], 2.0, rtol=0.15)


def test_time_converges_too(reference: float) -> None:
    sim = braking_simulation(make_case(method="simulation", **_continuous()))
    fine = braking_interval(make_case(step_kmh=0.5, evaluate_at="mean", **_continuous()))
    assert fine.total_time_s == pytest.approx(sim.total_time_s, rel=1e-5)
    assert sim.actual_distance_m == reference


def test_time_step_convergence() -> None:
    coarse = braking_simulation(
        make_case(method="simulation", simulation={"time_step_s": 0.2}, **_continuous())
    )
    fine = braking_simulation(
        make_case(method="simulation", simulation={"time_step_s": 0.005}, **_continuous())
    )
    assert coarse.actual_distance_m == pytest.approx(fine.actual_distance_m, rel=1e-6)


@pytest.mark.parametrize("grade", [-10.0, 0.0, 15.0])
def test_energy_balance(grade: float) -> None:
    """½m(1+γ)v0² = brake work + resistance work + m·g·i·S (SI, no ξ pinned)."""
    case = make_case(method="simulation", include_preparation=False, gradient_permille=grade)
    result = braking_simulation(case)
    m = case.mass_t * 1e3
    kinetic = 0.5 * m * case.rotating_mass_factor * (case.from_kmh / 3.6) ** 2
    table = result.intervals
    resistance = m * G_M_PER_S2 / 1000 * float(np.sum(table.resistance_n_per_kn * table.distance_m))
    gravity = m * G_M_PER_S2 * grade / 1000 * result.actual_distance_m
    assert result.brake_energy_mj * 1e6 + resistance + gravity == pytest.approx(kinetic, rel=1e-6)


def test_preparation_is_coasting_with_gradient() -> None:
    """Brakes off for t_h under constant w and i: v and x follow constant acceleration."""
    w, grade, t_h = 4.0, -20.0, 3.337
    case = make_case(
        method="simulation",
        gradient_permille=grade,
        preparation_time_s=t_h,
        friction={"table": constant_table(0.25)},
        resistance={"table": constant_table(w)},
    )
    result = braking_simulation(case)
    a = -G_M_PER_S2 * (w + grade) / 1000 / case.rotating_mass_factor  # > 0: speeding up
    v0 = case.from_kmh / 3.6
    assert result.preparation_distance_m == pytest.approx(v0 * t_h + 0.5 * a * t_h**2, rel=1e-12)
    assert result.intervals.from_kmh[0] == pytest.approx((v0 + a * t_h) * 3.6, rel=1e-12)
    interval = braking_interval(case)
    assert interval.preparation_distance_m == pytest.approx(v0 * t_h)
    assert result.preparation_distance_m > interval.preparation_distance_m


def test_batch_equals_single_runs_and_factor_order() -> None:
    case = make_case(method="simulation", plot={"min_kmh": 40, "step_kmh": 40})
    sweep = sweep_initial_speed(case, (1.084, 1.041))
    np.testing.assert_allclose(sweep.speeds_kmh, [40, 80, 120, 160])
    single = braking_simulation(case)
    assert sweep.distance_m[0, -1] == pytest.approx(single.total_distance_m, rel=1e-12)
    assert sweep.time_s[0, -1] == pytest.approx(single.total_time_s, rel=1e-12)
    mid = braking_simulation(
        case.model_copy(update={"from_kmh": 80.0, "rotating_mass_factor": 1.041})
    )
    assert sweep.distance_m[1, 1] == pytest.approx(mid.total_distance_m, rel=1e-12)
    assert np.all(sweep.distance_m[1] < sweep.distance_m[0])
    assert np.all(np.diff(sweep.distance_m, axis=1) > 0)


def test_interval_sweep_matches_single_runs() -> None:
    case = make_case(plot={"min_kmh": 20, "step_kmh": 30})
    sweep = sweep_initial_speed(case, (1.084,))
    np.testing.assert_allclose(sweep.speeds_kmh, [20, 50, 80, 110, 140, 160])
    for k, v in enumerate(sweep.speeds_kmh):
        result = braking_interval(case.model_copy(update={"from_kmh": float(v)}))
        assert sweep.distance_m[0, k] == result.total_distance_m


def test_table2_case_simulated_is_shorter_than_interval() -> None:
    """Table 2 takes φ at the upper speed (its lowest φ): continuous φ stops sooner."""
    case = load_case(TABLE2_DIR / "kiss-table2-existing.yaml")
    interval = solve(case)
    simulated = solve(case.model_copy(update={"method": "simulation"}))
    assert simulated.actual_distance_m < interval.actual_distance_m
    assert simulated.actual_distance_m == pytest.approx(interval.actual_distance_m, rel=0.015)


def test_train_that_cannot_stop_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sim_module, "MAX_TIME_S", 5.0)
    with pytest.raises(SolverError, match="not stopped"):
        simulate_stops(
            np.array([100.0]),
            preparation_time_s=np.array([0.0]),
            final_speed_kmh=0.0,
            accel_on=lambda v, t: np.full_like(v, 0.01),
            accel_off=lambda v, t: np.zeros_like(v),
            time_step_s=0.1,
        )


def _ramp_case(build_up_s: float, t_h: float) -> BrakingCase:
    return make_case(
        method="simulation",
        gradient_permille=0,
        preparation_time_s=t_h,
        friction={"table": constant_table(0.25)},
        resistance={"table": constant_table(4.0)},
        simulation={"time_step_s": 0.01, "brake_build_up_s": build_up_s},
    )


def test_linear_brake_build_up_matches_closed_form() -> None:
    """Ramp 0 → B over t_b after t_h, constant w: piecewise-polynomial motion, exact."""
    t_h, t_b = 2.0, 3.333
    case = _ramp_case(t_b, t_h)
    kappa = G_M_PER_S2 / 1000 / case.rotating_mass_factor
    a_r, a_b = kappa * 4.0, kappa * 1000 * 0.25 * 0.65
    v0 = case.from_kmh / 3.6
    v_h = v0 - a_r * t_h
    x_ramp = v_h * t_b - a_r * t_b**2 / 2 - a_b * t_b**2 / 6
    v_b = v_h - a_r * t_b - a_b * t_b / 2
    braking = x_ramp + v_b**2 / (2 * (a_r + a_b))
    time = t_h + t_b + v_b / (a_r + a_b)
    result = braking_simulation(case)
    assert result.actual_distance_m == pytest.approx(braking, rel=1e-7)
    assert result.total_time_s == pytest.approx(time, rel=1e-7)


def test_build_up_equals_step_at_half_time_minus_a_b_tb2_over_24() -> None:
    """Equivalent response time t_h + t_b/2 (EN 14531 style): same speed after the build-up,
    distance longer by exactly a_b·t_b²/24."""
    t_h, t_b = 2.0, 4.0
    ramp = braking_simulation(_ramp_case(t_b, t_h))
    step = braking_simulation(_ramp_case(0.0, t_h + t_b / 2))
    case = _ramp_case(t_b, t_h)
    a_b = G_M_PER_S2 / 1000 / case.rotating_mass_factor * 1000 * 0.25 * 0.65
    assert step.total_distance_m - ramp.total_distance_m == pytest.approx(
        a_b * t_b**2 / 24, rel=1e-5
    )
    assert step.total_time_s == pytest.approx(ramp.total_time_s, abs=1e-6)


def test_train_slowed_to_final_speed_during_preparation() -> None:
    """Uphill with auto-stop: coasting alone reaches to_kmh before the brakes act."""
    case = make_case(
        method="simulation", from_kmh=20, to_kmh=19, gradient_permille=40, auto_stop=True
    )
    result = braking_simulation(case)
    assert result.actual_distance_m == 0.0
    assert result.mean_deceleration_m_per_s2 == 0.0
    assert len(result.intervals.distance_m) == 0
    assert result.total_time_s == result.preparation_time_s
    assert result.preparation_distance_m < case.from_kmh / 3.6 * result.preparation_time_s
