"""The driver: follow the most restrictive speed profile, for every train at once.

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

from netsim.traffic import driver_kernel
from netsim.traffic.driver_kernel import STOP_TOLERANCE_M
from netsim.traffic.efforts import StepContext
from netsim.traffic.envelope import SpeedEnvelopes
from netsim.traffic.fleet import Fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, Rows, TrainState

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

#: target slots per train: the envelope's next binding lower limit (refreshed by the
#: driver every step), the next stop, and what SUMO reports (e.g. a red signal)
ENVELOPE_SLOT = 0
STOP_SLOT = 1
SIGNAL_SLOT = 2
TARGET_SLOTS = driver_kernel.TARGET_SLOTS


class DriverMode(IntEnum):
    FULL = 0  # maximum traction up to the limit
    CRUISE = driver_kernel.MODE_CRUISE  # hold a cruising speed / a fraction of the limit
    COAST = driver_kernel.MODE_COAST  # coast from a computed point before targets, then brake


class DriverAction(IntEnum):
    ACCELERATE = 0
    CRUISE = 1
    COAST = 2
    BRAKE = 3


_ACT_ACCELERATE = int(DriverAction.ACCELERATE)
_ACT_CRUISE = int(DriverAction.CRUISE)
_ACT_COAST = int(DriverAction.COAST)
_ACT_BRAKE = int(DriverAction.BRAKE)


def _driver(name: str, slots: int = 0) -> Rows:
    """A setting's row, or (``slots``) the rows of a target quantity, one per slot."""
    if slots:
        return Rows(driver_kernel.DRIVER_ROWS, f"{name}_0", slots)
    return Rows(driver_kernel.DRIVER_ROWS, name)


@dataclass(slots=True)
class DriverState:
    """Per-train driver settings and targets; the float quantities are rows of one block
    ``values`` (``driver_kernel.DRIVER_ROWS``; assigning copies into the rows)."""

    mode: NDArray[np.int8]
    envelope_row: NDArray[np.intp]  # from SpeedEnvelopes.row_offset
    values: FloatArray
    active_slots: int = 2  # 3 once a SIGNAL_SLOT target is set (fewer operations before)

    cruise_speed_m_per_s = _driver("cruise_speed_m_per_s")  # inf: none
    cruise_fraction = _driver("cruise_fraction")  # of the envelope speed
    coast_speed_drop = _driver("coast_speed_drop")  # COAST: share of speed lost coasting
    target_position_m = _driver("target_position_m", TARGET_SLOTS)  # (slots, n); NaN: none
    target_speed_m_per_s = _driver("target_speed_m_per_s", TARGET_SLOTS)
    target_v2 = _driver("target_v2", TARGET_SLOTS)  # squared (slot 0: envelope, with margin)
    target_elevation_m = _driver("target_elevation_m", TARGET_SLOTS)  # mean, head at target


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
    driver = DriverState(
        mode=np.full(n, int(mode), dtype=np.int8),
        envelope_row=np.asarray(envelope_row, dtype=np.intp),
        values=np.zeros((len(driver_kernel.DRIVER_ROWS), n)),
    )
    driver.cruise_speed_m_per_s = cruise_speed_m_per_s
    driver.cruise_fraction = cruise_fraction
    driver.coast_speed_drop = coast_speed_drop
    driver.target_position_m = np.nan
    return driver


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
    # NaN positions (a target cleared) at 0: np.nan_to_num is ~50 µs a call in the loop
    safe = np.where(np.isnan(pos), 0.0, pos)
    safe_tail = np.where(np.isnan(tail), 0.0, tail)
    elevation = 0.5 * (profile.elevation_at(safe) + profile.elevation_at(safe_tail))
    driver.target_position_m[slot, trains] = pos
    driver.target_speed_m_per_s[slot, trains] = speed_m_per_s
    driver.target_v2[slot, trains] = np.asarray(speed_m_per_s, dtype=np.float64) ** 2
    driver.target_elevation_m[slot, trains] = elevation
    signals = not np.all(np.isnan(driver.target_position_m[SIGNAL_SLOT]))
    driver.active_slots = SIGNAL_SLOT + 1 if signals else SIGNAL_SLOT


def drive(
    fleet: Fleet,
    state: TrainState,
    ctx: StepContext,
    driver: DriverState,
    envelopes: SpeedEnvelopes,
    *,
    dt_s: float,
    out: Commands,
    trains: NDArray[np.intp] | None = None,
) -> Commands:
    """Fill ``out`` with this step's requests (reuse the same ``out`` every step: its
    previous content tells which trains were braking, for the braking hysteresis).

    The static limit is read where the train is (a lower limit ahead is the envelope
    target, so this suffices and is conservative where limits rise). Targets: once v² is
    above the braking curve to a target (planning deceleration and gradient) at the
    position reached in one step — two while already braking — the train applies the
    constant deceleration that meets it. The wanted acceleration becomes the mean net
    force m(1+γ)·a + R + grade + curve; the lag is inverted for the request that gives
    that mean, clipped to the limits; a braking need above the service maximum is an
    emergency request. See ``driver_kernel.drive``. ``trains``: the slots to drive (all if
    None; the others' requests are left as they are).
    """
    driver_kernel.drive(
        out.fractions, out.emergency, fleet.trains_or_all(trains), ctx.values, state.values,
        driver.mode, driver.envelope_row, driver.values, driver.active_slots, envelopes.node_values,
        1.0 / envelopes.step_m, envelopes.index_shift, envelopes.n_nodes, fleet.per_train,
        fleet.lag_coefficients(dt_s), float(dt_s),
    )  # fmt: skip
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
