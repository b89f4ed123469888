"""What the driver sees of the signals: the first signal ahead that shows red.

The line has plain block signalling (:mod:`netsim.traffic.sumo.network` puts a
``rail_signal`` at every block boundary): a signal shows red while any train occupies
the block behind it, up to the next signal in the running direction. SUMO enforces
that (a train never passes a red signal), braking with its own deceleration where the
driver did not plan to; the driver, told the first red signal ahead, brakes for it
with its own gradient-aware braking curve instead, and starts again when it clears.

So for every running train: the nearest point of another train ahead on its track (its
rear, or any part of a train coming the other way on a two-way track), and the last
signal before that point. When the train has no signal between its head and that point
(the other train is in its own block) there is no signal target: SUMO's car following
keeps the distance.

One compiled kernel per step (``update_red_signals``; a numpy version cost ~200 µs a
step in the loop, this one a few): O(m²) over the m running trains, a binary search in
the line's signals, and it writes only the targets that changed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.jit import njit

__all__ = ["AIM_SHORT_M", "SignalTable", "red_signal_ahead", "update_red_signals"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: keys of (track, chainage): chainages stay below this (10,000 km)
SPAN = 1.0e7
#: the driver aims to stop this far before a red signal
AIM_SHORT_M = 0.5
#: a train whose head is at most this far beyond a signal still stands at it
AT_SIGNAL_M = AIM_SHORT_M + 0.5
#: a red signal is a target once it is within v²/(2·b) + 3·v·dt + 100 m with this b: well
#: below any service braking on a down-grade, so the driver has it before its braking
#: curve (and mostly before its coasting point) can reach it; farther ones change often
#: (every time the train ahead passes a signal) and cost a target update each time
HORIZON_DECELERATION_M_PER_S2 = 0.1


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


@njit(cache=True, error_model="numpy")
def _red_ahead(  # noqa: PLR0917 (numba: positional)
    sig: Any,
    i: int,
    act: Any,
    track: Any,
    head: Any,
    direction: Any,
    length: Any,
    off: Any,
    reach_m: float,
) -> float:
    """The stopping point before the first red signal ahead of running train ``i``,
    within ``reach_m`` of its head (NaN: none)."""
    k = track[i]
    if k < 0:
        return math.nan
    d = direction[act[i]]
    x = head[i]
    best = math.inf
    for j in range(act.size):
        if j == i or track[j] != k or off[act[j]]:
            continue
        tail = head[j] - direction[act[j]] * length[act[j]]
        lo, hi = min(head[j], tail), max(head[j], tail)
        gap = lo - x if d > 0 else x - hi
        if 0.0 < gap < best:
            best = gap
    if best == math.inf:
        return math.nan
    base = k * SPAN
    at = base + x + d * best
    if d > 0:
        n = np.searchsorted(sig, at, side="right") - 1  # the last signal at or before
        if n < 0:
            return math.nan
    else:
        n = np.searchsorted(sig, at, side="left")  # the first signal at or after
        if n >= sig.size:
            return math.nan
    s = float(sig[n] - base)
    ahead = d * (s - x)
    if abs(s) >= SPAN / 2 or ahead <= -AT_SIGNAL_M or ahead > reach_m:  # other track, behind
        return math.nan
    return float(s - d * AIM_SHORT_M)


@njit(cache=True, error_model="numpy")
def update_red_signals(  # noqa: PLR0917 (numba: positional)
    sig: Any,
    act: Any,
    track: Any,
    head: Any,
    direction: Any,
    length: Any,
    off: Any,
    speed: Any,
    dt_s: float,
    red: Any,
    changed: Any,
) -> int:
    """For the running trains (``act``: their slots; ``track``, ``head``: theirs, in that
    order; ``direction``, ``length``, ``off`` (occupies no block), ``speed``, ``red`` (the
    current targets, NaN: none): by slot), update ``red`` in place; the positions in
    ``act`` of the trains whose target changed go to ``changed``; returns how many."""
    count = 0
    b = HORIZON_DECELERATION_M_PER_S2
    for i in range(act.size):
        v = speed[act[i]]
        reach = v * v / (2.0 * b) + 3.0 * v * dt_s + 100.0
        new = _red_ahead(sig, i, act, track, head, direction, length, off, reach)
        old = red[act[i]]
        if new != old and not (math.isnan(new) and math.isnan(old)):
            red[act[i]] = new
            changed[count] = i
            count += 1
    return count


def red_signal_ahead(
    table: SignalTable,
    *,
    track: IntArray,
    head_m: FloatArray,
    direction: FloatArray,
    length_m: FloatArray,
    on_track: BoolArray,
    speed_m_per_s: FloatArray | None = None,
    dt_s: float = 1.0,
) -> FloatArray:
    """Per train, the chainage where its driver stops for the first red signal ahead
    (``AIM_SHORT_M`` before it; NaN: none): ``update_red_signals`` for trains that are
    their own slots. ``on_track``: the trains that occupy blocks (a circulation's unit
    turning off SUMO's tracks does not); ``speed_m_per_s`` None: any distance ahead."""
    m = head_m.size
    speed = np.full(m, np.inf) if speed_m_per_s is None else speed_m_per_s
    red = np.full(m, np.nan)
    act = np.arange(m, dtype=np.intp)
    update_red_signals(
        table.keys,
        act,
        np.asarray(track, dtype=np.intp),
        np.asarray(head_m, dtype=np.float64),
        np.asarray(direction, dtype=np.float64),
        np.asarray(length_m, dtype=np.float64),
        ~np.asarray(on_track, dtype=bool),
        np.asarray(speed, dtype=np.float64),
        dt_s,
        red,
        np.zeros(m, dtype=np.intp),
    )
    return red
