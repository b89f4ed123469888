"""The driver: follow the most restrictive speed profile, vectorised over trains.

Per step each train aims at the lowest of
- the static limit where it is (line limits and the train's maximum, less a small aim
  margin), approached with the time constant dt + τ,
- in ``CRUISE`` mode a cruising speed and a fraction of that limit,
- every active target (position, speed) — the envelope's next binding lower limit, a
  stop point (speed 0), what SUMO reports (a red signal): once the braking curve to the
  target, computed with the planning deceleration and the gradient, would be crossed
  within the step, the train applies exactly the constant deceleration that meets the
  target, (v² − v_t²)/(2·d);
- in ``COAST`` mode, from the coasting point before a target (where coasting at the
  current natural deceleration down to (1 − coast_speed_drop)·v and then braking at
  the planning deceleration just meets the target), no traction.
The wanted acceleration becomes a mean force over the step; the first-order lag is
inverted to find the effort request that produces that mean (clipped to the limits).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.efforts import StepContext
from netsim.traffic.envelope import SpeedEnvelopes
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, TrainState

__all__ = [
    "SIGNAL_SLOT",
    "STOP_SLOT",
    "STOP_TOLERANCE_M",
    "DriverAction",
    "DriverMode",
    "DriverState",
    "drive",
    "driver_actions",
    "new_driver",
    "reverse_trains",
    "set_target",
]

FloatArray = NDArray[np.float64]

#: a train this close to a stop target (speed 0) has arrived and holds its brakes
STOP_TOLERANCE_M = 0.3
#: target slots per train: the envelope's next binding lower limit (refreshed by the
#: driver every step), the next stop, and what SUMO reports (e.g. a red signal)
ENVELOPE_SLOT = 0
STOP_SLOT = 1
SIGNAL_SLOT = 2
TARGET_SLOTS = 3

_EPS = 1e-9
_TRACTION_BRAKE_SIGN = np.array([1.0, -1.0])
#: bound on wanted accelerations, m/s² (keeps forces finite; far above any brake)
_MAX_ACC = 100.0


class DriverMode(IntEnum):
    FULL = 0  # maximum traction up to the limit
    CRUISE = 1  # hold a cruising speed / a fraction of the limit
    COAST = 2  # coast from a computed point before targets, then brake


_CRUISE = int(DriverMode.CRUISE)
_COAST = int(DriverMode.COAST)


class DriverAction(IntEnum):
    ACCELERATE = 0
    CRUISE = 1
    COAST = 2
    BRAKE = 3


_ACT_ACCELERATE = int(DriverAction.ACCELERATE)
_ACT_CRUISE = int(DriverAction.CRUISE)
_ACT_COAST = int(DriverAction.COAST)
_ACT_BRAKE = int(DriverAction.BRAKE)


@dataclass(slots=True)
class DriverState:
    mode: NDArray[np.int8]
    cruise_speed_m_per_s: FloatArray  # inf: none
    cruise_fraction: FloatArray  # of the envelope speed
    coast_speed_drop: FloatArray  # COAST: share of speed lost coasting before braking
    envelope_row: NDArray[np.intp]  # from SpeedEnvelopes.row_offset
    target_position_m: FloatArray  # shape (TARGET_SLOTS, n); NaN: none
    target_speed_m_per_s: FloatArray
    target_v2: FloatArray  # the same, squared (slot 2: from the envelope, with its margin)
    target_elevation_m: FloatArray  # train's mean elevation with its head at the target
    active_slots: int = 2  # 3 once a SIGNAL_SLOT target is set (fewer operations before)


def new_driver(
    fleet: Fleet,
    envelope_row: NDArray[np.intp],
    *,
    mode: DriverMode = DriverMode.FULL,
    cruise_speed_m_per_s: float = np.inf,
    cruise_fraction: float = 1.0,
    coast_speed_drop: float = 0.2,
) -> DriverState:
    n = fleet.n
    nan = np.full((TARGET_SLOTS, n), np.nan)
    return DriverState(
        mode=np.full(n, int(mode), dtype=np.int8),
        cruise_speed_m_per_s=np.full(n, cruise_speed_m_per_s),
        cruise_fraction=np.full(n, cruise_fraction),
        coast_speed_drop=np.full(n, coast_speed_drop),
        envelope_row=np.asarray(envelope_row, dtype=np.intp),
        target_position_m=nan,
        target_speed_m_per_s=np.zeros((TARGET_SLOTS, n)),
        target_v2=np.zeros((TARGET_SLOTS, n)),
        target_elevation_m=np.zeros((TARGET_SLOTS, n)),
    )


def set_target(
    driver: DriverState,
    fleet: Fleet,
    state: TrainState,
    profile: LineProfile,
    *,
    slot: int,
    trains: NDArray[np.intp],
    position_m: FloatArray,
    speed_m_per_s: FloatArray,
) -> None:
    """Set (or clear with NaN positions) a target for some trains (``slot``: STOP_SLOT or
    SIGNAL_SLOT); called on change only."""
    if slot not in (STOP_SLOT, SIGNAL_SLOT):
        raise ValueError(f"slot must be STOP_SLOT or SIGNAL_SLOT ({slot} given)")
    pos = np.asarray(position_m, dtype=np.float64)
    tail = pos - state.direction[trains] * fleet.length_m[trains]
    safe = np.nan_to_num(pos)
    elevation = 0.5 * (profile.elevation_at(safe) + profile.elevation_at(np.nan_to_num(tail)))
    driver.target_position_m[slot, trains] = pos
    driver.target_speed_m_per_s[slot, trains] = speed_m_per_s
    driver.target_v2[slot, trains] = np.asarray(speed_m_per_s, dtype=np.float64) ** 2
    driver.target_elevation_m[slot, trains] = elevation
    signals = not np.all(np.isnan(driver.target_position_m[SIGNAL_SLOT]))
    driver.active_slots = SIGNAL_SLOT + 1 if signals else SIGNAL_SLOT


def _target_acceleration(
    fleet: Fleet,
    state: TrainState,
    ctx: StepContext,
    driver: DriverState,
    dt_s: float,
    *,
    coast: bool,
    braking: NDArray[np.bool_],
) -> tuple[FloatArray, FloatArray]:
    """(acceleration the targets impose, distance left before the coasting point).

    Inactive targets (NaN position) give +inf / NaN and drop out of the minimum.
    """
    k = driver.active_slots
    v = ctx.speed_m_per_s
    v2 = v * v
    dist = state.direction * (driver.target_position_m[:k] - state.position_m)
    vt2 = driver.target_v2[:k]
    b2 = fleet.planning_deceleration_2_m_per_s2
    lift = fleet.gravity_share_2g * (driver.target_elevation_m[:k] - ctx.mean_elevation_m)
    # look one step ahead, two while already braking (hysteresis: once braking for a
    # target the train keeps braking at the exact rate instead of alternating)
    ahead = dist - v * np.where(braking, 2.0 * dt_s, dt_s)
    # v² above the braking curve at the position reached in one step: brake to the target
    binding = vt2 + b2 * ahead + lift < v2
    need = (vt2 - v2) / (2.0 * np.maximum(dist, _EPS))
    acc = np.where(binding, need, np.inf)
    acc[(dist < STOP_TOLERANCE_M) & (vt2 <= 0.0)] = -_MAX_ACC  # arrived: hold
    acc_min = np.minimum(acc[0], acc[1])
    if k > 2:
        acc_min = np.minimum(acc_min, acc[2])
    if not coast:
        return acc_min, np.full_like(v, np.inf)
    # coasting point: coast down to v_b = (1 − drop)·v, then brake at b
    natural = ctx.passive_n / fleet.inertial_mass_kg
    vb2 = np.maximum(((1.0 - driver.coast_speed_drop) * v) ** 2, vt2)
    coast_dist = (v2 - vb2) / (2.0 * np.maximum(natural, 1e-3))
    margin = ahead - coast_dist - (vb2 - vt2 - lift) / b2
    margin[v2 <= vt2] = np.inf
    margin_min = np.fmin(margin[0], margin[1])
    return acc_min, np.fmin(margin_min, margin[2]) if k > 2 else margin_min


def drive(
    fleet: Fleet,
    state: TrainState,
    ctx: StepContext,
    driver: DriverState,
    envelopes: SpeedEnvelopes,
    *,
    dt_s: float,
    out: Commands,
) -> Commands:
    """Fill ``out`` with this step's requests (reuse the same ``out`` every step: its
    previous content tells which trains were braking, for the braking hysteresis)."""
    v = ctx.speed_m_per_s
    # static limit here (a lower limit ahead is the envelope target below, so reading the
    # limit where the train is suffices and is conservative where limits rise)
    node = envelopes.node_index(driver.envelope_row, state.position_m)
    v_env = envelopes.aim_m_per_s[node]
    np.take(
        envelopes.next_position_m, node, out=driver.target_position_m[ENVELOPE_SLOT], mode="clip"
    )
    np.take(envelopes.next_aim_v2, node, out=driver.target_v2[ENVELOPE_SLOT], mode="clip")
    np.take(
        envelopes.next_elevation_m, node, out=driver.target_elevation_m[ENVELOPE_SLOT], mode="clip"
    )
    cruise = driver.mode == _CRUISE
    if cruise.any():
        v_cruise = np.minimum(v_env * driver.cruise_fraction, driver.cruise_speed_m_per_s)
        v_set = np.where(cruise, v_cruise, v_env)
    else:
        v_set = v_env
    coast_mode = driver.mode == _COAST
    any_coast = bool(coast_mode.any())
    acc_target, coast_margin = _target_acceleration(
        fleet, state, ctx, driver, dt_s, coast=any_coast, braking=out.brake_fraction > 0.0
    )
    acc = np.minimum((v_set - v) * fleet.approach_rate(dt_s), acc_target)
    m = fleet.inertial_mass_kg
    passive = ctx.passive_n
    need = m * acc + passive  # mean traction − brake the step needs, N
    if any_coast:
        # coasting: no traction (exactly 0, not −passive/m·m + passive ≈ ±ε)
        coasting = coast_mode & (coast_margin <= 0.0)
        need = np.where(coasting, np.minimum(need, 0.0), need)

    # invert the lag: the request whose step mean is the wanted effort, within limits
    # (a stopped train that needs ≤ 0 gets −_MAX_ACC from its target: it holds)
    _alpha, phi, gain = fleet.lag_coefficients(dt_s)
    np.less(need, -ctx.brake_max_service_n, out=out.emergency)
    maxima = ctx.effort_max_for(out.emergency)
    req = np.multiply.outer(_TRACTION_BRAKE_SIGN, need)  # (2, n): mean traction, mean brake
    req -= state.efforts_n * phi
    req *= gain
    np.minimum(np.maximum(req, 0.0, out=req), maxima, out=req)
    np.divide(req, np.maximum(maxima, _EPS), out=out.fractions)
    out.in_range = True
    return out


def driver_actions(commands: Commands) -> NDArray[np.int8]:
    """What each train is doing (``DriverAction`` values), read from its requests:
    BRAKE with any braking, COAST with neither traction nor braking, ACCELERATE at
    full traction, CRUISE in between. Computed on demand (≈ 4 µs for 100 trains)."""
    traction, brake = commands.fractions
    action = np.full(len(traction), _ACT_CRUISE, dtype=np.int8)
    action[traction >= 0.999] = _ACT_ACCELERATE
    action[traction <= 0.0] = _ACT_COAST
    action[brake > 0.0] = _ACT_BRAKE
    return action


def reverse_trains(
    fleet: Fleet,
    state: TrainState,
    driver: DriverState,
    trains: NDArray[np.intp],
    *,
    envelope_row: NDArray[np.intp],
) -> None:
    """Turn stopped trains round (a reversal at a terminus): the head moves to where the
    tail was, the direction flips, the trains take the envelope rows of the other
    direction (``SpeedEnvelopes.row_offset``) and their stop and signal targets are
    cleared (set the next ones with ``set_target``)."""
    if np.any(state.speed_m_per_s[trains] > 0.0):
        raise ValueError("only stopped trains can reverse")
    state.position_m[trains] -= state.direction[trains] * fleet.length_m[trains]
    state.direction[trains] *= -1.0
    driver.envelope_row[trains] = envelope_row
    driver.target_position_m[STOP_SLOT:, trains] = np.nan
    signals = not np.all(np.isnan(driver.target_position_m[SIGNAL_SLOT]))
    driver.active_slots = SIGNAL_SLOT + 1 if signals else SIGNAL_SLOT
