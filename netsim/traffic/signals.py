"""What the driver sees of the signals: the first signal ahead that shows red.

The line has plain block signalling (:mod:`netsim.traffic.sumo.network` puts a
``rail_signal`` at every block boundary): a signal shows red while any train occupies
the block behind it, up to the next signal in the running direction. SUMO enforces
that (a train never passes a red signal), braking with its own deceleration where the
driver did not plan to; the driver, told the first red signal ahead, brakes for it
with its own gradient-aware braking curve instead, and starts again when it clears.

So for every running train: the nearest point of another train ahead on its track (its
rear, or any part of a train coming the other way on a two-way track), and the last
signal before that point. When the train has no signal between its head and that
point (the other train is in its own block) there is no signal target: SUMO's car
following keeps the distance. Arrays over trains, no loop: two ``searchsorted`` over
keys ``track × SPAN + chainage``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["AIM_SHORT_M", "SignalTable", "red_signal_ahead"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: keys of (track, chainage): chainages stay below this (10,000 km)
SPAN = 1.0e7
#: the driver aims to stop this far before a red signal
AIM_SHORT_M = 0.5
#: a train whose head is at most this far beyond a signal still stands at it
AT_SIGNAL_M = AIM_SHORT_M + 0.5


@dataclass(frozen=True, slots=True)
class SignalTable:
    """Every signal of the line as sorted keys ``track × SPAN + chainage``."""

    keys: FloatArray

    @classmethod
    def of(cls, signals_m: Sequence[Sequence[float]]) -> SignalTable:
        """``signals_m[k]``: the signal chainages of track ``k``."""
        keys = [k * SPAN + np.asarray(s, dtype=np.float64) for k, s in enumerate(signals_m)]
        flat = np.concatenate(keys) if keys else np.zeros(0)
        return cls(np.sort(flat))


def _nearest_ahead(
    key: FloatArray, obstacle_lo: FloatArray, obstacle_hi: FloatArray, direction: FloatArray
) -> FloatArray:
    """Per train key: the nearest obstacle key ahead in its direction (±inf: none)."""
    lo, hi = np.sort(obstacle_lo), np.sort(obstacle_hi)
    up = np.searchsorted(lo, key, side="right")  # first rear beyond the head
    down = np.searchsorted(hi, key, side="left") - 1  # last front short of the head
    ahead_up = np.append(lo, np.inf)[up]
    ahead_down = np.concatenate(([-np.inf], hi))[down + 1]
    out: FloatArray = np.where(direction > 0, ahead_up, ahead_down)
    return out


def red_signal_ahead(
    table: SignalTable,
    *,
    track: IntArray,
    head_m: FloatArray,
    direction: FloatArray,
    length_m: FloatArray,
    on_track: BoolArray,
) -> FloatArray:
    """Per train, the chainage where its driver stops for the first red signal ahead
    (``AIM_SHORT_M`` before it; NaN: none). ``on_track``: the trains that occupy blocks
    (a circulation's unit turning off SUMO's tracks does not)."""
    base = track.astype(np.float64) * SPAN
    key = base + head_m
    tail = head_m - direction * length_m
    occupied = on_track & (track >= 0)
    lo = (base + np.minimum(head_m, tail))[occupied]
    hi = (base + np.maximum(head_m, tail))[occupied]
    obstacle = _nearest_ahead(key, lo, hi, direction)
    same_track = np.abs(obstacle - base) < SPAN / 2  # also False where ±inf
    sig = table.keys
    # up: the last signal at or before the obstacle; down: the first at or after it
    i_up = np.searchsorted(sig, np.where(same_track, obstacle, 0.0), side="right") - 1
    i_down = np.searchsorted(sig, np.where(same_track, obstacle, 0.0), side="left")
    padded = np.concatenate(([-np.inf], sig, [np.inf]))
    signal = np.where(direction > 0, padded[i_up + 1], padded[i_down + 1])
    # it must lie ahead of the head (or the head stand at it), on the train's own track
    beyond = direction * (signal - key)
    valid = same_track & (beyond > -AT_SIGNAL_M) & (np.abs(signal - base) < SPAN / 2)
    out: FloatArray = np.where(valid, signal - base - direction * AIM_SHORT_M, np.nan)
    return out
