"""An ETR1000-like set accelerating 0 → 250 km/h at full effort (seed 000's validation
manoeuvre, Firenze–Roma), against an independent ODE solver and the published 0.7 m/s²."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.forces import G_M_PER_S2
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.simulate import step
from netsim.traffic.state import Commands, new_state
from tests.traffic.conftest import etr1000_dict

TOP = 250 / 3.6


def _netsim_run(dt_s: float) -> tuple[float, float, float]:
    """(time to 250 km/h, distance, acceleration in the first second)."""
    rs = RollingStock.model_validate(etr1000_dict(effort_time_constant_s=0.0), strict=False)
    fleet = compile_fleet([rs])
    state = new_state(fleet, position_m=np.array([300.0]))
    profile = LineProfile.flat(length_m=50_000.0)
    cmd = Commands.zeros(1)
    cmd.traction_fraction[:] = 1.0
    v_prev, t_prev, x_prev, first = 0.0, 0.0, 300.0, np.nan
    while state.speed_m_per_s[0] < TOP:
        v_prev, t_prev, x_prev = state.speed_m_per_s[0], state.time_s, state.position_m[0]
        step(fleet, state, profile, dt_s=dt_s, commands=cmd)
        if np.isnan(first):
            first = state.speed_m_per_s[0] / dt_s
    # interpolate the crossing inside the last step
    frac = (TOP - v_prev) / (state.speed_m_per_s[0] - v_prev)
    t = t_prev + frac * dt_s
    x = x_prev + frac * (state.position_m[0] - x_prev) - 300.0
    return t, x, first


def _reference() -> tuple[float, float]:
    """The same force law integrated by scipy's RK45 to 1e-10 (interpolated at 0.05 km/h
    like netsim's tables would not be: exact P/v and Muller μ)."""
    rs = RollingStock.model_validate(etr1000_dict(), strict=False)
    m = rs.mass_kg
    mi = m * rs.rotating_mass_factor
    d = rs.davis

    def force(v: float) -> float:
        v_kmh = v * 3.6
        mu = 0.3 / (1 + 0.008 * v_kmh)
        effort = min(370e3, 6.9e6 / v if v > 0 else np.inf, 0.5 * m * G_M_PER_S2 * mu)
        return effort - (d.a_n + d.b_n_per_m_per_s * v + d.c_n_per_m_per_s2 * v * v)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], force(y[1]) / mi]

    def reach(_t: float, y: np.ndarray) -> float:
        return y[1] - TOP

    reach.terminal = True  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (0, 2000), [0.0, 0.0], events=reach, rtol=1e-10, atol=1e-8)
    return float(sol.t_events[0][0]), float(sol.y_events[0][0][0])


def test_etr1000_0_to_250_kmh_matches_an_independent_solver_and_published_acceleration() -> None:
    t_ref, x_ref = _reference()
    t1, x1, a_start = _netsim_run(1.0)
    assert t1 == pytest.approx(t_ref, rel=2e-4)
    assert x1 == pytest.approx(x_ref, rel=2e-4)
    # published starting acceleration of the ETR1000: 0.7 m/s²
    assert a_start == pytest.approx(0.7, abs=0.03)
    # a high-speed EMU at 6.9 MW on 3 kV DC needs a few minutes and ~10 km for 250 km/h
    assert 120.0 < t1 < 300.0
    assert 5_000.0 < x1 < 15_000.0
