"""``method: simulation``: time-stepped integration of the train's equation of motion.

    m(1+γ)·dv/dt = −B(v) − W(v) − m·g·i,    dx/dt = v

with B = φ(v)·ϑ·m·g evaluated continuously at the current speed (no 10 km/h
discretisation) and W = w(v)·m·g/1000. Per unit mass this is dv/dt = −κ·(b + w + i)
with κ = g/(1000(1+γ)) (see ``motion``). The preparation phase is modelled as
coasting for t_h (brakes off, resistance and gravity acting, so the speed rises on a
descent), after which the brakes of the whole train act at once — the paper's own
simplification, but without its assumption of a constant speed during t_h — or, with
``simulation.brake_build_up_s`` > 0, build up linearly over that time.

Integration: classical RK4 with a fixed step (case ``simulation.time_step_s``); the
preparation phase is split into equal steps that end exactly at t_h; the last step
is cut where the speed reaches the final speed (linear in time within the step). The
integrator is vectorised over trains (arrays of initial speed, κ and t_h), which the
speed sweep of ``--plot`` uses.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from netsim.errors import SolverError
from netsim.traffic.braking.curves import FloatArray

__all__ = ["StopBatch", "rk4_step", "simulate_stops"]

#: dv/dt in m/s² from (speed in m/s, time since the brakes started to act in s), per train
Acceleration = Callable[[FloatArray, FloatArray], FloatArray]
#: give up if a train has not stopped after this simulated time
MAX_TIME_S = 3600.0


def rk4_step(
    speed_m_per_s: FloatArray,
    time_s: FloatArray,
    dt_s: FloatArray | float,
    acceleration: Acceleration,
) -> tuple[FloatArray, FloatArray]:
    """One RK4 step of dv/dt = a(v, t), dx/dt = v: returns ``(Δv, Δx)``."""
    v, t = speed_m_per_s, time_s
    k1 = acceleration(v, t)
    k2 = acceleration(v + 0.5 * dt_s * k1, t + 0.5 * dt_s)
    k3 = acceleration(v + 0.5 * dt_s * k2, t + 0.5 * dt_s)
    k4 = acceleration(v + dt_s * k3, t + dt_s)
    dv = dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    # dx/dt = v: the stage velocities are v, v + dt/2·k1, v + dt/2·k2, v + dt·k3
    dx = dt_s * v + dt_s**2 / 6.0 * (k1 + k2 + k3)
    return np.asarray(dv, dtype=np.float64), np.asarray(dx, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class StopBatch:
    """Per train: onset of braking, distances and times; optionally the braking trajectory."""

    onset_speed_kmh: FloatArray
    preparation_distance_m: FloatArray
    braking_distance_m: FloatArray
    braking_time_s: FloatArray
    #: braking phase samples (steps × trains), only when recorded; time from brake onset
    time_s: FloatArray | None = None
    distance_m: FloatArray | None = None
    speed_kmh: FloatArray | None = None


def _coast(
    v: FloatArray, t_prep_s: FloatArray, dt_s: float, accel_off: Acceleration
) -> tuple[FloatArray, FloatArray]:
    """Brakes-off phase of length t_prep_s (per train) in equal steps ending exactly at t_h."""
    x = np.zeros_like(v)
    steps = math.ceil(float(np.max(t_prep_s, initial=0.0)) / dt_s - 1e-9)
    h = t_prep_s / max(steps, 1)
    t = np.zeros_like(v)
    for _ in range(steps):
        dv, dx = rk4_step(v, t, h, accel_off)
        t = t + h
        v = np.maximum(v + dv, 0.0)
        x = x + dx
    return v, x


def simulate_stops(
    initial_speed_kmh: FloatArray,
    *,
    preparation_time_s: FloatArray,
    final_speed_kmh: float,
    accel_on: Acceleration,
    accel_off: Acceleration,
    time_step_s: float,
    record: bool = False,
) -> StopBatch:
    """Integrate every train from its initial speed until it reaches ``final_speed_kmh``.

    ``accel_on``/``accel_off`` map speeds in m/s and the time since brake onset (arrays
    over trains) to accelerations in m/s² with brakes acting / not yet acting. Raises
    :class:`SolverError` if a train has not slowed to the final speed within ``MAX_TIME_S``.
    """
    v0 = np.asarray(initial_speed_kmh, dtype=np.float64) / 3.6
    v, x_prep = _coast(
        v0.copy(), np.asarray(preparation_time_s, dtype=np.float64), time_step_s, accel_off
    )
    onset = v.copy()
    v_end = final_speed_kmh / 3.6
    x = np.zeros_like(v)
    t = np.zeros_like(v)
    active = v > v_end
    samples: list[tuple[FloatArray, FloatArray, FloatArray]] = [(t.copy(), x.copy(), v.copy())]
    while np.any(active):
        if float(np.max(t[active])) > MAX_TIME_S:
            raise SolverError(f"a train has not stopped after {MAX_TIME_S:g} s of braking")
        dv, dx = rk4_step(v, t, time_step_s, accel_on)
        v_new = v + dv
        ends = active & (v_new <= v_end)
        # last step: cut where v reaches v_end, v taken linear in time within the step
        frac = np.where(ends, (v - v_end) / np.where(ends, v - v_new, 1.0), 1.0)
        tau = frac * time_step_s
        decel = -dv / time_step_s
        step_x = np.where(ends, v * tau - 0.5 * decel * tau**2, dx)
        x = np.where(active, x + step_x, x)
        t = np.where(active, t + tau, t)
        v = np.where(ends, v_end, np.where(active, v_new, v))
        active = active & ~ends
        if record:
            samples.append((t.copy(), x.copy(), v.copy()))
    times, dists, speeds = (np.stack(col) for col in zip(*samples, strict=True))
    return StopBatch(
        onset_speed_kmh=onset * 3.6,
        preparation_distance_m=x_prep,
        braking_distance_m=x,
        braking_time_s=t,
        time_s=times if record else None,
        distance_m=dists if record else None,
        speed_kmh=speeds * 3.6 if record else None,
    )
