"""Compiled (numba) driver: this step's traction and braking requests, one loop over trains.

The implementation of the rules ``driver.drive`` documents (``driver`` is its wrapper),
and of the envelope's nearest-node lookup (``SpeedEnvelopes.node_index``). Every
``@njit`` function it calls is in this file (numba's cache only notices changes to the
file of the compiled function); the rows of the start-of-step context and the fleet
constants it needs are passed as arrays for the same reason.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.traffic import kernel

__all__ = [
    "DRIVER_ROWS",
    "ENVELOPE_ROWS",
    "MODE_COAST",
    "MODE_CRUISE",
    "STOP_TOLERANCE_M",
    "TARGET_SLOTS",
    "drive",
    "envelope_nodes",
]

#: a train this close to a stop target (speed 0) has arrived and holds its brakes
STOP_TOLERANCE_M = 0.3
#: ``DriverMode`` values the kernel reads (FULL is 0)
MODE_CRUISE, MODE_COAST = 1, 2
#: target slots per train (``driver.ENVELOPE_SLOT`` 0, STOP_SLOT 1, SIGNAL_SLOT 2)
TARGET_SLOTS = 3
#: rows of ``DriverState.values``: the four target quantities one row per slot, then settings
DRIVER_ROWS = (
    *(f"{q}_{s}" for q in ("target_position_m", "target_speed_m_per_s", "target_v2",
                           "target_elevation_m") for s in range(TARGET_SLOTS)),
    "cruise_speed_m_per_s",
    "cruise_fraction",
    "coast_speed_drop",
)  # fmt: skip
#: rows of ``SpeedEnvelopes.node_values``
ENVELOPE_ROWS = ("aim_m_per_s", "next_position_m", "next_aim_v2", "next_elevation_m")
_EPS = 1e-9
#: bound on wanted accelerations, m/s² (keeps forces finite; far above any brake)
_MAX_ACC = 100.0
# rows of the packed blocks of ``kernel`` as literals (numba caches them with this file),
# checked against kernel's layouts on import
_T_MAX, _S_MAX, _EM_MAX, _V, _PASSIVE, _MEAN_H = 0, 1, 2, 5, 9, 10
_MASS_I, _B2, _G2 = 1, 12, 13
_X, _DIR, _TRACTION, _BRAKE = 0, 1, 4, 5
# DRIVER_ROWS and ENVELOPE_ROWS (defined above)
_T_POS, _T_V2, _T_ELEV, _CRUISE_V, _CRUISE_F, _DROP = 0, 6, 9, 12, 13, 14
_AIM, _NEXT_POS, _NEXT_V2, _NEXT_ELEV = 0, 1, 2, 3
_PHI, _GAIN, _APPROACH = 1, 2, 3
_USED = {
    ("CTX_ROWS", "traction_max_n"): _T_MAX,
    ("CTX_ROWS", "brake_max_service_n"): _S_MAX,
    ("CTX_ROWS", "brake_max_emergency_n"): _EM_MAX,
    ("CTX_ROWS", "speed_m_per_s"): _V,
    ("CTX_ROWS", "passive_n"): _PASSIVE,
    ("CTX_ROWS", "mean_elevation_m"): _MEAN_H,
    ("FLEET_ROWS", "inertial_mass_kg"): _MASS_I,
    ("FLEET_ROWS", "planning_deceleration_2_m_per_s2"): _B2,
    ("FLEET_ROWS", "gravity_share_2g"): _G2,
    ("LAG_ROWS", "phi"): _PHI,
    ("LAG_ROWS", "gain"): _GAIN,
    ("LAG_ROWS", "approach_rate"): _APPROACH,
    ("STATE_ROWS", "position_m"): _X,
    ("STATE_ROWS", "direction"): _DIR,
    ("STATE_ROWS", "traction_n"): _TRACTION,
    ("STATE_ROWS", "brake_n"): _BRAKE,
}
for (_layout, _name), _row in _USED.items():
    if getattr(kernel, _layout)[_row] != _name:
        raise ImportError(f"driver_kernel: {_layout}[{_row}] is no longer {_name!r}")
if (
    DRIVER_ROWS[_T_POS] != "target_position_m_0"
    or DRIVER_ROWS[_T_V2] != "target_v2_0"
    or DRIVER_ROWS[_T_ELEV] != "target_elevation_m_0"
    or DRIVER_ROWS[_CRUISE_V:] != ("cruise_speed_m_per_s", "cruise_fraction", "coast_speed_drop")
    or ENVELOPE_ROWS.index("next_elevation_m") != _NEXT_ELEV
):
    raise ImportError("driver_kernel: the row literals do not match DRIVER_ROWS/ENVELOPE_ROWS")


@njit(cache=True, error_model="numpy")
def _envelope_node(x: float, inv_step: float, shift: float, n_nodes: int, row: int) -> int:
    """Nearest node of an envelope row (nodes hold the lowest limit within one step)."""
    pos = min(max(x * inv_step + shift, 0.0), float(n_nodes - 1))
    return int(pos) + row


@njit(cache=True, error_model="numpy")
def envelope_nodes(x: Any, inv_step: float, shift: float, n_nodes: int, row: Any) -> Any:
    out = np.empty(x.shape[0], dtype=np.intp)
    for i in range(x.shape[0]):
        out[i] = _envelope_node(x[i], inv_step, shift, n_nodes, row[i])
    return out


@njit(cache=True, error_model="numpy")
def _fmin(a: float, b: float) -> float:
    """``np.fmin``: the smaller, ignoring NaN."""
    if math.isnan(a):
        return b
    if math.isnan(b):
        return a
    return min(a, b)


@njit(cache=True, error_model="numpy")
def _targets(  # noqa: PLR0917 (numba: positional)
    i: int, v: float, position: float, direction: float, mean_h: float, natural: float,
    dv: Any, slots: int, b2: float, g2: float, look_s: float, coast: bool,
) -> tuple[float, float]:  # fmt: skip
    """(acceleration the targets impose, distance left before the coasting point).

    Once v² is above the braking curve to a target at the position reached within
    ``look_s``, the constant deceleration that meets it, (v_t² − v²)/(2d); a train within
    ``STOP_TOLERANCE_M`` of a stop holds. Coasting point: coast down to (1 − drop)·v at the
    natural deceleration, then brake at b. Inactive targets (NaN position) drop out.
    """
    v2 = v * v
    acc_min = np.inf
    margin_min = np.nan
    for s in range(slots):
        dist = direction * (dv[_T_POS + s, i] - position)
        vt2 = dv[_T_V2 + s, i]
        lift = g2 * (dv[_T_ELEV + s, i] - mean_h)
        ahead = dist - v * look_s
        acc = np.inf
        if vt2 + b2 * ahead + lift < v2:
            acc = (vt2 - v2) / (2.0 * max(dist, _EPS))
        if dist < STOP_TOLERANCE_M and vt2 <= 0.0:
            acc = -_MAX_ACC
        acc_min = min(acc_min, acc)
        if coast:
            x = (1.0 - dv[_DROP, i]) * v
            vb2 = max(x * x, vt2)
            coast_dist = (v2 - vb2) / (2.0 * max(natural, 1e-3))
            margin = ahead - coast_dist - (vb2 - vt2 - lift) / b2
            if v2 <= vt2:
                margin = np.inf
            margin_min = _fmin(margin_min, margin)
    return acc_min, margin_min


@njit(cache=True, error_model="numpy")
def _request(mean: float, start: float, phi: float, gain: float, limit: float) -> float:
    """The lag inverted: the request (a fraction of ``limit``) whose step mean is ``mean``."""
    req = min(max((mean - start * phi) * gain, 0.0), limit)
    return req / max(limit, _EPS)


@njit(cache=True, error_model="numpy")
def drive(  # noqa: PLR0917 (numba: positional)
    fractions: Any, emergency: Any, trains: Any, ctx: Any, st: Any, mode: Any,
    envelope_row: Any, dv: Any, slots: int, env: Any, inv_step: float, shift: float,
    n_nodes: int, fleet: Any, lag: Any, dt: float,
) -> None:  # fmt: skip
    """Fill ``fractions`` (traction, brake) and ``emergency`` of ``trains`` (slots); their
    previous content (braking or not) is the braking hysteresis; the envelope target slot
    is refreshed."""
    for k in range(trains.shape[0]):
        i = trains[k]
        v = ctx[_V, i]
        x, d = st[_X, i], st[_DIR, i]
        node = _envelope_node(x, inv_step, shift, n_nodes, envelope_row[i])
        # slot 0 (driver.ENVELOPE_SLOT): the envelope's next binding lower limit
        dv[_T_POS, i] = env[_NEXT_POS, node]
        dv[_T_V2, i] = env[_NEXT_V2, node]
        dv[_T_ELEV, i] = env[_NEXT_ELEV, node]
        v_set = env[_AIM, node]
        if mode[i] == MODE_CRUISE:
            v_set = min(v_set * dv[_CRUISE_F, i], dv[_CRUISE_V, i])
        coast = mode[i] == MODE_COAST
        m = fleet[_MASS_I, i]
        # look one step ahead, two while already braking (hysteresis: once braking for a
        # target the train keeps braking at the exact rate instead of alternating)
        look_s = 2.0 * dt if fractions[1, i] > 0.0 else dt
        acc_target, margin = _targets(
            i, v, x, d, ctx[_MEAN_H, i], ctx[_PASSIVE, i] / m, dv, slots, fleet[_B2, i],
            fleet[_G2, i], look_s, coast,
        )  # fmt: skip
        acc = min((v_set - v) * lag[_APPROACH, i], acc_target)
        need = m * acc + ctx[_PASSIVE, i]  # mean traction − brake the step needs, N
        if coast and margin <= 0.0:
            need = min(need, 0.0)  # coasting: no traction (exactly 0)
        em = need < -ctx[_S_MAX, i]
        emergency[i] = em
        phi, gain = lag[_PHI, i], lag[_GAIN, i]
        fractions[0, i] = _request(need, st[_TRACTION, i], phi, gain, ctx[_T_MAX, i])
        b_max = ctx[_EM_MAX, i] if em else ctx[_S_MAX, i]
        fractions[1, i] = _request(-need, st[_BRAKE, i], phi, gain, b_max)
