"""The damped Newton iteration's rule, compiled: one state machine, two drivers.

The rule (:mod:`netsim.power.newton` documents it): a step limit keeping every
constant-power voltage between 30 % and 3x its value, a line search halving the step until
the residual's max-norm falls, half steps back where the Jacobian turns singular, full-step
kicks past a failed line search (kinks of piecewise laws), and the ends: converged, singular,
collapse, stalled, diverged, out of iterations.

:func:`advance` is that rule, and its only implementation. It owns no evaluation: it asks
its driver for one at a time, and the driver answers by filling the arrays it gave.

- ``REQ_EVAL``: evaluate the residual at ``xe``; put its max-norm in ``sf[F_NORM_E]``
  (NaN if any residual is NaN: :func:`nan_max_abs`) and the constant-power voltages in
  ``ue``. The point becomes the current one where the machine sets ``si[I_ACCEPTED]``
  (the driver then keeps that point's Jacobian as the current one).
- ``REQ_DIR``: the Newton step ``-J^-1 F`` at the current point into ``dx`` and the
  constant-power voltages along it into ``dv``; ``si[I_SOLVED] = 0`` where the solve
  raised (a singular factorisation).
- ``DONE``: ``si[I_REASON]`` and ``si[I_ITERS]`` say how it ended, ``x`` is the answer.

The terminal path's driver is compiled (:func:`netsim.power.kernel.damped_newton`); the
sparse path's is Python around SuperLU (:func:`netsim.power.newton.damped_newton`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.jit import njit

__all__ = ["REASONS", "advance", "nan_max_abs", "start"]

#: damped steps shorter than CREEP_STEP lowering the residual by less than 1 − CREEP,
#: CREEP_ITERATIONS times in a row, count as a failed line search (the iteration is
#: sliding along a positive floor of the residual, the signature of a voltage collapse)
CREEP_STEP = 1e-2
CREEP = 1.0 - 1e-3
CREEP_ITERATIONS = 3

#: after a kick the line search failed again with the residual above this fraction of
#: where the kick left from: the iteration is back on the same floor (stalled)
STALL_FACTOR = 0.99

#: a Newton step beyond this many times the network's voltage scale comes from a
#: numerically singular Jacobian (a pivot of rounding size, not an exact zero)
SINGULAR_STEP = 1e6

#: full steps allowed past a failed line search
KICKS = 3

# requests to the driver
REQ_EVAL, REQ_DIR, DONE = 1, 2, 3
# how it ended (``si[I_REASON]``): NewtonOutcome.reason
OK, SINGULAR, COLLAPSE, DIVERGED, STALLED, MAX_ITERATIONS = range(6)
REASONS = ("ok", "singular", "collapse", "diverged", "stalled", "max_iterations")

# the integer state
I_PHASE, I_IT, I_KICKS, I_CREEP, I_HAS_LAST, I_REASON, I_ITERS, I_ACCEPTED, I_SOLVED = range(9)
I_MAX_IT = 9
N_INT = 10
# the float state
F_NORM, F_NORM_E, F_KICKED_AT, F_ALPHA, F_LIMIT, F_LAST_ALPHA, F_TOL, F_V_SCALE = range(8)
N_FLOAT = 8

# phases: what the last request was (the machine resumes there)
_TOP, _DIRECTION, _HALF_BACK, _SEARCH, _KICK = range(5)


@njit(cache=True)
def nan_max_abs(a: Any) -> float:
    """max |a| (0 for an empty array), NaN if any is NaN (numpy's ``abs(a).max()``)."""
    out = 0.0
    for k in range(a.size):
        v = abs(a[k])
        if np.isnan(v):
            return float(v)
        out = max(out, v)
    return float(out)


@njit(cache=True)
def _nan_range(a: Any) -> tuple[float, float]:
    """(min a, max a) as numpy's: both NaN if any is NaN; ``a`` not empty."""
    lo = hi = a[0]
    for k in range(a.size):
        v = a[k]
        if np.isnan(v):
            return np.nan, np.nan
        lo, hi = min(lo, v), max(hi, v)
    return float(lo), float(hi)


@njit(cache=True)
def start(norm: float, tol: float, v_scale: float, max_iterations: int) -> Any:
    """The machine's state for an iteration whose first point has residual ``norm``."""
    si = np.zeros(N_INT, np.int64)
    sf = np.zeros(N_FLOAT)
    si[I_PHASE], si[I_KICKS], si[I_MAX_IT] = _TOP, KICKS, max_iterations
    sf[F_NORM], sf[F_KICKED_AT], sf[F_TOL], sf[F_V_SCALE] = norm, np.inf, tol, v_scale
    return si, sf


@njit(cache=True)
def _step_limit(u: Any, du: Any) -> float:
    """The damping factor keeping every constant-power voltage between 30 % and 3x its value
    along ``du`` (a NaN ratio is ignored)."""
    alpha = 1.0
    for k in range(u.size):
        if du[k] < -0.7 * u[k]:
            r = -0.7 * u[k] / du[k]
            alpha = min(alpha, r)
        if du[k] > 2.0 * abs(u[k]):
            r = 2.0 * abs(u[k]) / du[k]
            alpha = min(alpha, r)
    return alpha


@njit(cache=True)
def _direction_ok(si: Any, dx: Any, v_scale: float) -> bool:
    """The driver's step is a Newton step: solved, finite and not from a numerically
    singular Jacobian (beyond ``SINGULAR_STEP`` x ``v_scale``)."""
    if si[I_SOLVED] == 0:
        return False
    big = 0.0
    for k in range(dx.size):
        v = abs(dx[k])
        if not np.isfinite(v):
            return False
        big = max(big, v)
    return big <= SINGULAR_STEP * v_scale


@njit(cache=True)
def _done(si: Any, reason: int, iters: int) -> int:
    si[I_REASON], si[I_ITERS] = reason, iters
    return DONE


@njit(cache=True)
def _eval_at(xe: Any, x: Any, alpha: float, d: Any) -> int:
    for k in range(x.size):
        xe[k] = x[k] + alpha * d[k]
    return REQ_EVAL


@njit(cache=True)
def _accept(x: Any, xe: Any, u: Any, ue: Any, si: Any, sf: Any) -> None:  # noqa: PLR0917
    x[:] = xe
    u[:] = ue
    sf[F_NORM] = sf[F_NORM_E]
    si[I_ACCEPTED] = 1


@njit(cache=True)
def _top(si: Any, sf: Any) -> int:
    """The loop's head: converged, out of iterations, or a Newton step wanted."""
    norm, tol = sf[F_NORM], sf[F_TOL]
    if si[I_IT] >= si[I_MAX_IT]:
        return _done(si, OK if norm <= tol * 10.0 else MAX_ITERATIONS, si[I_MAX_IT])
    si[I_IT] += 1
    if norm <= tol:
        return _done(si, OK, si[I_IT] - 1)
    si[I_PHASE] = _DIRECTION
    if not np.isfinite(norm):
        si[I_SOLVED] = 0  # a residual not finite: no step (the driver is not asked)
        return 0
    si[I_SOLVED] = 1
    return REQ_DIR


@njit(cache=True)
def advance(  # noqa: PLR0917 (numba: positional; one rule, one function)
    si: Any,
    sf: Any,
    x: Any,
    dx: Any,
    xe: Any,
    last_x: Any,
    last_dx: Any,
    u: Any,
    ue: Any,
    dv: Any,
) -> int:
    """The rule's next request, from the answer to the last one (see the module)."""
    si[I_ACCEPTED] = 0
    while True:
        phase = si[I_PHASE]
        it, norm, tol, v_scale = si[I_IT], sf[F_NORM], sf[F_TOL], sf[F_V_SCALE]
        if phase == _TOP:
            req = _top(si, sf)
            if req != 0:
                return req
            continue  # no step: decided at _DIRECTION without the driver
        if phase == _DIRECTION:
            if not _direction_ok(si, dx, v_scale):
                if si[I_HAS_LAST] == 1 and sf[F_LAST_ALPHA] > 1e-3:
                    # the step landed where the Jacobian is singular (e.g. a train on a flat
                    # piece of its table in a section held only by current sources): half
                    # of it, and on
                    sf[F_LAST_ALPHA] *= 0.5
                    si[I_PHASE] = _HALF_BACK
                    return _eval_at(xe, last_x, sf[F_LAST_ALPHA], last_dx)
                return _done(si, SINGULAR, it)
            alpha = _step_limit(u, dv)
            sf[F_ALPHA], sf[F_LIMIT] = alpha, alpha
            si[I_PHASE] = _SEARCH
            return _eval_at(xe, x, alpha, dx)
        if phase == _HALF_BACK:
            _accept(x, xe, u, ue, si, sf)
            si[I_PHASE] = _TOP
            continue
        norm_e, alpha = sf[F_NORM_E], sf[F_ALPHA]
        if phase == _SEARCH:
            if not (norm_e < norm or norm_e <= tol or alpha < 1e-6):
                if norm <= 10.0 * tol:  # at the rounding floor of this system: done
                    return _done(si, OK, it)
                sf[F_ALPHA] = alpha = 0.5 * alpha
                return _eval_at(xe, x, alpha, dx)
            if alpha < CREEP_STEP and norm_e > CREEP * norm:
                si[I_CREEP] += 1
            else:
                si[I_CREEP] = 0
            if (alpha < 1e-6 and norm_e >= norm) or si[I_CREEP] >= CREEP_ITERATIONS:
                # the line search failed, or has crept along a floor of the residual
                si[I_CREEP] = 0
                if norm <= tol * 10.0:
                    return _done(si, OK, it)
                sf[F_ALPHA] = alpha = sf[F_LIMIT]
                if si[I_KICKS] > 0 and norm < STALL_FACTOR * sf[F_KICKED_AT]:
                    # past a kink the iteration goes on below where it was; a kick that
                    # brought it back to the same floor found a positive minimum of the
                    # residual (no root: a collapse), and another would only come back to it
                    si[I_KICKS] -= 1
                    sf[F_KICKED_AT] = norm
                    si[I_PHASE] = _KICK
                    return _eval_at(xe, x, alpha, dx)
                low = u.size > 0 and _nan_range(u)[0] < 0.05 * v_scale
                return _done(si, COLLAPSE if low else STALLED, it)
        # _SEARCH accepted, or _KICK evaluated: the step is taken
        last_x[:] = x
        last_dx[:] = dx
        sf[F_LAST_ALPHA] = sf[F_ALPHA]
        si[I_HAS_LAST] = 1
        _accept(x, xe, u, ue, si, sf)
        si[I_PHASE] = _TOP
        if u.size:
            u_min, u_max = _nan_range(u)
            if u_max > 20.0 * v_scale:
                return _done(si, DIVERGED, it)
            if u_min < 1e-4 * v_scale:
                return _done(si, COLLAPSE, it)
