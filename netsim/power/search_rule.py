"""The load-factor search's rule, compiled: one state machine, two drivers.

The largest factor scaling every consuming train's demand that still solves
(``ActiveSet.max_feasible`` documents the search): a bracket [feasible, infeasible]
narrowed by bisection, with probes placed towards the fold where the answers show one
(:func:`fold_estimate`).

:func:`next_request` gives the next probe's factor (``sf[F_PROBE]``) or says the search is
done; :func:`answer` takes the probe's outcome (solved, on the same modes as the best point,
the sum of the train voltages: :func:`voltage_sum`) and says whether it is the new best.
Python drives it with any probe (``ActiveSet.max_feasible``); the steady kernel drives it
with its own probes as long as they need no Python (``steady_search.search``), and hands the
machine back with a probe requested where one does.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.power.tables import FloatArray, IntArray

__all__ = [
    "FACTOR_TOL",
    "FOLD_REACH",
    "MAX_PROBES",
    "SearchState",
    "answer",
    "fold_estimate",
    "next_request",
    "start",
    "voltage_sum",
]

#: the machine's state: integers, floats, the points' factors and voltage sums
SearchState = tuple[IntArray, FloatArray, FloatArray, FloatArray]

#: the largest feasible load factor is bracketed to this width
FACTOR_TOL = 1e-7
#: probes of the load-factor search (bisection alone needs 24 for FACTOR_TOL)
MAX_PROBES = 60
#: a probe goes this fraction of the way from the last feasible point to the fold estimate
FOLD_REACH = 0.9

REQ_PROBE, DONE = 1, 2
# the integer state: probes asked, the full demand shown infeasible, points kept (<= 3)
I_PROBES, I_BELOW_FULL, I_POINTS = 0, 1, 2
# the float state: the bracket, the last fold estimate (NaN: none), the probe asked
F_LO, F_HI, F_LAST_TOP, F_PROBE = 0, 1, 2, 3


@njit(cache=True)
def start(s0: float) -> Any:
    """The machine for a search from the zero-demand point, whose train voltages sum to
    ``s0``: ``(si, sf, factors, sums)``, the last two the converged points of the current
    mode set (factor against the sum of the train voltages)."""
    si = np.zeros(3, np.int64)
    sf = np.array([0.0, 1.0, np.nan, np.nan])
    pf, ps = np.zeros(3), np.zeros(3)
    pf[0], ps[0], si[I_POINTS] = 0.0, s0, 1
    return si, sf, pf, ps


@njit(cache=True)
def voltage_sum(u: Any) -> float:
    """The sum of the train voltages that places a point on the branch (in order)."""
    s = 0.0
    for k in range(u.size):
        s += u[k]
    return s


@njit(cache=True)
def fold_estimate(pf: Any, ps: Any, n: int) -> float:
    """Where the factor peaks along the solved branch: near a fold (the nose of the P-V
    curve, a saddle-node) the factor is quadratic in any voltage, so the parabola through the
    last three converged points (factor against the sum of the train voltages) peaks there.
    Exact for one constant-power load behind a Thevenin source. NaN if the points do not
    curve towards a maximum."""
    if n < 3:
        return np.nan
    l0, l1, l2, s0, s1, s2 = pf[0], pf[1], pf[2], ps[0], ps[1], ps[2]
    if s0 == s1 or s1 == s2 or s0 == s2:  # noqa: PLR1714, SIM109 (numba: no tuple `in`)
        return np.nan
    # divided differences of factor(s)
    d01, d12 = (l1 - l0) / (s1 - s0), (l2 - l1) / (s2 - s1)
    c = (d12 - d01) / (s2 - s0)
    if not c < 0.0:
        return np.nan
    b = d01 - c * (s0 + s1)
    s_top = -b / (2.0 * c)
    top = l0 + (s_top - s0) * (d01 + c * (s_top - s1))
    return top if np.isfinite(top) else np.nan


@njit(cache=True)
def _probe(lo: float, hi: float, top: float, last_top: float, pf: Any, n: int) -> float:  # noqa: PLR0917
    """The next factor to try: towards the fold estimate ``top`` if there is one in the
    bracket [lo, hi), else a third point for the estimate, else the bracket's middle."""
    if np.isnan(top):
        if n == 2 and abs(pf[1] - pf[0]) > FACTOR_TOL:
            return float(0.5 * (pf[0] + pf[1]))  # between two feasible points
        return 0.5 * (lo + hi)
    gap = top - lo
    if gap <= 0.5 * FACTOR_TOL:
        probe = lo + 0.75 * FACTOR_TOL  # just above the fold: close the bracket
    else:
        # far from the fold the parabola overshoots it: half way until two estimates agree
        # to a tenth of the gap, then most of the way
        close = not np.isnan(last_top) and abs(top - last_top) < 0.1 * gap
        probe = lo + (FOLD_REACH if close else 0.5) * gap
    return probe if lo < probe < hi else 0.5 * (lo + hi)


@njit(cache=True)
def next_request(si: Any, sf: Any, pf: Any, ps: Any) -> int:
    """``REQ_PROBE`` at ``sf[F_PROBE]``, or ``DONE``: the bracket is ``FACTOR_TOL`` narrow (the
    full demand shown infeasible if a probe below it failed), or the last feasible point lies
    within it of a fold estimate that two successive estimates agree on (the branch peaks
    below the full demand), or ``MAX_PROBES`` were asked."""
    if si[I_PROBES] >= MAX_PROBES:
        return DONE
    si[I_PROBES] += 1
    lo, hi, last_top = sf[F_LO], sf[F_HI], sf[F_LAST_TOP]
    if hi - lo < FACTOR_TOL:
        si[I_BELOW_FULL] = 1 if hi < 1.0 else 0  # a probe below the full demand failed
        return DONE
    n = si[I_POINTS]
    top = fold_estimate(pf, ps, n)
    if not np.isnan(top) and not lo < top + 0.5 * FACTOR_TOL <= hi:
        top = np.nan  # no fold in the bracket (or a kink: a mode change)
    agreed = not np.isnan(top) and not np.isnan(last_top) and abs(top - last_top) < FACTOR_TOL
    if agreed and top - lo <= 0.5 * FACTOR_TOL:
        si[I_BELOW_FULL] = 1  # the branch peaks below hi <= 1
        return DONE  # at the fold: the estimates agree and the last point is on it
    sf[F_PROBE] = _probe(lo, hi, top, last_top, pf, n)
    sf[F_LAST_TOP] = top
    return REQ_PROBE


@njit(cache=True)
def answer(si: Any, sf: Any, pf: Any, ps: Any, solved: bool, same: bool, s: float) -> bool:  # noqa: PLR0917
    """The outcome of the probe asked: ``solved``, on the ``same`` modes as the best point,
    its train voltages summing to ``s``; True if it is the new best (the bracket's low end)."""
    probe, lo = sf[F_PROBE], sf[F_LO]
    n = si[I_POINTS]
    if solved:
        if not same:
            n = 0
        elif n == 3:  # the last two, then this one
            pf[0], ps[0], pf[1], ps[1] = pf[1], ps[1], pf[2], ps[2]
            n = 2
        pf[n], ps[n] = probe, s
        si[I_POINTS] = n + 1
        if probe > lo:
            sf[F_LO] = probe
            return True
        return False
    if probe > lo:
        sf[F_HI] = probe
    elif n > 1:  # no third point below: bisection from here
        pf[0], ps[0] = pf[n - 1], ps[n - 1]
        si[I_POINTS] = 1
    return False
