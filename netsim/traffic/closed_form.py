"""Closed-form checks of the integrator (run: ``python -m netsim.traffic.closed_form``).

Each check runs the real step (``prepare_efforts`` + ``advance``) with fixed requests
and compares speed and position with the analytic solution; the tests in
``tests/traffic/test_closed_form.py`` assert bounds on the same numbers, and
``docs/validation.md`` quotes this module's output.

1. constant force F, no resistance: v = F·t/(m(1+γ)), x = F·t²/(2m(1+γ))
2. coasting against A + C·v² on the level:
   v(t) = √(A/C)·tan(atan(v0·√(C/A)) − t·√(AC)/(m(1+γ))), x(t) = m(1+γ)/C·ln(cos θ(t)/cos θ0)
3. braking to a stop at constant braking deceleration a (F_B = m(1+γ)·a) on a constant
   gradient i: s = v0²/(2(a + g·i/(1+γ))) (the issue's v0²/(2(a + g·i)) when γ = 0)
4. first-order effort lag from 0 to F with time constant τ: F(τ) = 63.2 % of F and
   v(t) = F/(m(1+γ))·(t − τ(1 − e^(−t/τ))), x(t) = F/(m(1+γ))·(t²/2 − τt + τ²(1 − e^(−t/τ)))
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from netsim.quantities import MAX_POWER_W
from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.forces import G_M_PER_S2
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.state import Commands, new_state

__all__ = ["CheckResult", "all_checks", "main"]

MASS_T = 400.0
FACTOR = 1.06
M_INERTIAL = MASS_T * 1000.0 * FACTOR


@dataclass(frozen=True, slots=True)
class CheckResult:
    name: str
    dt_s: float
    duration_s: float
    speed_error_m_per_s: float  # max |v − v_exact| over the run
    position_error_m: float  # max |x − x_exact|
    detail: str = ""
    value: float = float("nan")  # the check's own figure (stopping distance, lag share)


def test_stock(
    *,
    force_kn: float = 100.0,
    a_n: float = 0.0,
    c_n: float = 0.0,
    pneumatic_m_per_s2: float = 0.8,
    tau_s: float = 0.0,
) -> RollingStock:
    """A train whose only forces are the ones a check switches on (high adhesion, no
    power limit, pneumatic brake only)."""
    data: dict[str, Any] = {
        "tare_mass_t": MASS_T,
        "length_m": 200.0,
        "rotating_mass_factor": FACTOR,
        "max_speed_kmh": 400.0,
        "davis": {"a_n": a_n, "b_n_per_m_per_s": 0.0, "c_n_per_m_per_s2": c_n},
        "traction": {
            "effort": {"speed_kmh": [0.0, 400.0], "force_kn": [force_kn, force_kn]},
            # the largest power a scenario may give (netsim.quantities): at 400 km/h it
            # allows 900 kN, above every effort these checks use, so it never binds
            "max_power_w": MAX_POWER_W,
            "motored_weight_share": 1.0,
        },
        "braking": {
            "pneumatic": {
                "service_deceleration_m_per_s2": pneumatic_m_per_s2,
                "emergency_deceleration_m_per_s2": pneumatic_m_per_s2,
            },
            "blending": "pneumatic_only",
        },
        "adhesion": {"model": "muller", "mu0": 1.0, "k_per_kmh": 0.0},
        "effort_time_constant_s": tau_s,
    }
    return RollingStock.model_validate(data, strict=False)


def _run(
    rs: RollingStock,
    profile: LineProfile,
    *,
    dt_s: float,
    duration_s: float,
    position_m: float,
    speed_m_per_s: float,
    traction: float,
    brake: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times, speeds, positions and applied traction after every step."""
    fleet = compile_fleet([rs])
    state = new_state(
        fleet, position_m=np.array([position_m]), speed_m_per_s=np.array([speed_m_per_s])
    )
    cmd = Commands.zeros(1)
    cmd.traction_fraction[:] = traction
    cmd.brake_fraction[:] = brake
    steps = round(duration_s / dt_s)
    out = np.zeros((4, steps + 1))
    out[:, 0] = (0.0, speed_m_per_s, position_m, 0.0)
    for k in range(1, steps + 1):
        ctx = observe(fleet, state, profile, dt_s=dt_s)
        plan = prepare_efforts(fleet, state, ctx, cmd, dt_s=dt_s)
        advance(fleet, state, plan, ctx)
        out[:, k] = (state.time_s, state.speed_m_per_s[0], state.position_m[0], state.traction_n[0])
    return out[0], out[1], out[2], out[3]


def constant_force(dt_s: float = 1.0, duration_s: float = 200.0) -> CheckResult:
    force_n = 100e3
    rs = test_stock(force_kn=force_n / 1000.0)
    t, v, x, _ = _run(
        rs,
        LineProfile.flat(length_m=1e6),
        dt_s=dt_s,
        duration_s=duration_s,
        position_m=0.0,
        speed_m_per_s=0.0,
        traction=1.0,
        brake=0.0,
    )
    a = force_n / M_INERTIAL
    return CheckResult(
        "constant force",
        dt_s,
        duration_s,
        float(np.max(np.abs(v - a * t))),
        float(np.max(np.abs(x - 0.5 * a * t**2))),
    )


def coasting(dt_s: float = 1.0, duration_s: float = 1000.0) -> CheckResult:
    a_n, c_n, v0 = 4000.0, 7.0, 80.0
    rs = test_stock(a_n=a_n, c_n=c_n)
    t, v, x, _ = _run(
        rs,
        LineProfile.flat(length_m=1e6),
        dt_s=dt_s,
        duration_s=duration_s,
        position_m=0.0,
        speed_m_per_s=v0,
        traction=0.0,
        brake=0.0,
    )
    theta0 = math.atan(v0 * math.sqrt(c_n / a_n))
    theta = theta0 - t * math.sqrt(a_n * c_n) / M_INERTIAL
    v_exact = math.sqrt(a_n / c_n) * np.tan(theta)
    x_exact = M_INERTIAL / c_n * np.log(np.cos(theta) / math.cos(theta0))
    return CheckResult(
        "coasting A + C·v²",
        dt_s,
        duration_s,
        float(np.max(np.abs(v - v_exact))),
        float(np.max(np.abs(x - x_exact))),
        f"v {v0:g} → {v[-1]:.2f} m/s",
    )


def braking_on_gradient(
    dt_s: float = 1.0, gradient_permille: float = -10.0, v0: float = 40.0
) -> CheckResult:
    decel = 0.8
    rs = test_stock(pneumatic_m_per_s2=decel)
    profile = LineProfile.from_ranges(
        start_m=0.0, end_m=20_000.0, gradients=[(0.0, 20_000.0, gradient_permille)]
    )
    total = decel + G_M_PER_S2 * gradient_permille / 1000.0 / FACTOR
    stop_time = v0 / total
    duration = math.ceil(stop_time / dt_s) * dt_s + 5 * dt_s
    t, v, x, _ = _run(
        rs,
        profile,
        dt_s=dt_s,
        duration_s=duration,
        position_m=1000.0,
        speed_m_per_s=v0,
        traction=0.0,
        brake=1.0,
    )
    tm = np.minimum(t, stop_time)
    v_exact = v0 - total * tm
    x_exact = 1000.0 + v0 * tm - 0.5 * total * tm**2
    s_exact = v0**2 / (2 * total)
    return CheckResult(
        f"braking to a stop on {gradient_permille:+g} ‰",
        dt_s,
        duration,
        float(np.max(np.abs(v - v_exact))),
        float(np.max(np.abs(x - x_exact))),
        f"stopping distance {x[-1] - 1000.0:.6f} m, closed form {s_exact:.6f} m",
        x[-1] - 1000.0,
    )


def effort_lag(dt_s: float = 1.0, tau_s: float = 5.0, duration_s: float = 60.0) -> CheckResult:
    force_n = 100e3
    rs = test_stock(force_kn=force_n / 1000.0, tau_s=tau_s)
    t, v, x, f = _run(
        rs,
        LineProfile.flat(length_m=1e6),
        dt_s=dt_s,
        duration_s=duration_s,
        position_m=0.0,
        speed_m_per_s=0.0,
        traction=1.0,
        brake=0.0,
    )
    a = force_n / M_INERTIAL
    decay = 1.0 - np.exp(-t / tau_s)
    v_exact = a * (t - tau_s * decay)
    x_exact = a * (0.5 * t**2 - tau_s * t + tau_s**2 * decay)
    at_tau = float(np.interp(tau_s, t, f)) / force_n
    return CheckResult(
        f"first-order lag τ = {tau_s:g} s",
        dt_s,
        duration_s,
        float(np.max(np.abs(v - v_exact))),
        float(np.max(np.abs(x - x_exact))),
        f"applied effort at t = τ: {100 * at_tau:.4f} % "
        f"(closed form {100 * (1 - math.e**-1):.4f} %)",
        at_tau,
    )


def all_checks(dt_s: float = 1.0) -> list[CheckResult]:
    return [
        constant_force(dt_s),
        coasting(dt_s),
        braking_on_gradient(dt_s, -10.0),
        braking_on_gradient(dt_s, +10.0),
        effort_lag(dt_s),
    ]


def main() -> None:
    print("| check | dt (s) | run (s) | max speed error (m/s) | max position error (m) | note |")
    print("|---|---|---|---|---|---|")
    for dt in (1.0, 0.5, 2.0):
        for r in all_checks(dt):
            print(
                f"| {r.name} | {r.dt_s:g} | {r.duration_s:g} | {r.speed_error_m_per_s:.2e} | "
                f"{r.position_error_m:.2e} | {r.detail} |"
            )


if __name__ == "__main__":
    main()
