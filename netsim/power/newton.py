"""Damped Newton iteration shared by the two solver paths.

The caller supplies ``evaluate(x) -> (F, J_solve, u)`` where ``J_solve(F)`` returns
the Newton step and ``u`` are the terminal voltages of constant-power elements
(kept positive by the damping). Convergence is reported, never raised; a voltage
heading to zero, a singular Jacobian or a voltage running away (regeneration with
nowhere to go) end the iteration with a reason.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from netsim.power.tables import FloatArray

__all__ = ["NewtonOutcome", "damped_newton"]

Evaluate = Callable[[FloatArray], tuple[FloatArray, Callable[[FloatArray], FloatArray], FloatArray]]
VoltageOf = Callable[[FloatArray], FloatArray]

#: residual tolerance relative to the voltage scale of the network
RESIDUAL_TOL = 1e-12
MAX_ITERATIONS = 40


@dataclass
class NewtonOutcome:
    x: FloatArray
    converged: bool
    iterations: int
    reason: str  # "ok", "singular", "collapse", "diverged", "stalled", "max_iterations"
    i: FloatArray | None = None  # element currents at x, when the iteration knows them


def damped_newton(
    evaluate: Evaluate,
    voltages: VoltageOf,
    x0: FloatArray,
    *,
    v_scale: float,
    tol: float,
    max_iterations: int = MAX_ITERATIONS,
) -> NewtonOutcome:
    """Newton with a step limit keeping every constant-power voltage between 30 % and 3x its value.

    ``tol`` is the absolute residual tolerance, ``v_scale`` the network's voltage scale.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _iterate(
            evaluate, voltages, x0, v_scale=v_scale, tol=tol, max_iterations=max_iterations
        )


#: after a kick the line search failed again with the residual above this fraction of
#: where the kick left from: the iteration is back on the same floor (stalled)
STALL_FACTOR = 0.99

#: damped steps shorter than CREEP_STEP lowering the residual by less than 1 − CREEP,
#: CREEP_ITERATIONS times in a row, count as a failed line search (the iteration is
#: sliding along a positive floor of the residual, the signature of a voltage collapse)
CREEP_STEP = 1e-2
CREEP = 1.0 - 1e-3
CREEP_ITERATIONS = 3

#: a Newton step beyond this many times the network's voltage scale comes from a
#: numerically singular Jacobian (a pivot of rounding size, not an exact zero)
SINGULAR_STEP = 1e6


def _max_abs(a: FloatArray) -> float:
    """max |a| (0 for an empty array; NaN if any is NaN): the array method, not the numpy
    function with ``initial`` (whose Python wrapper costs several times the reduction on the
    few values a Newton step has)."""
    return float(np.abs(a).max()) if a.size else 0.0


def _step_limit(u: FloatArray, du: FloatArray) -> float:
    """The damping factor keeping every constant-power voltage between 30 % and 3x its value
    along ``du`` (a NaN ratio is ignored, as Python's ``min`` ignores it after 1.0)."""
    alpha = 1.0
    shrink = du < -0.7 * u
    if shrink.any():
        alpha = min(alpha, float((-0.7 * u[shrink] / du[shrink]).min()))
    grow = du > 2.0 * np.abs(u)
    if grow.any():
        alpha = min(alpha, float((2.0 * np.abs(u[grow]) / du[grow]).min()))
    return alpha


def _direction(
    solve: Callable[[FloatArray], FloatArray], f: FloatArray, v_scale: float
) -> FloatArray | None:
    """The Newton step ``-J^-1 f``, or None where J is singular (exactly, or numerically: a
    step beyond ``SINGULAR_STEP`` x ``v_scale``) or the result not finite."""
    if not np.isfinite(f).all():
        return None
    try:
        dx = -solve(f)
    except (np.linalg.LinAlgError, RuntimeError):
        return None
    if not np.isfinite(dx).all():
        return None
    return dx if _max_abs(dx) <= SINGULAR_STEP * v_scale else None


def _iterate(
    evaluate: Evaluate,
    voltages: VoltageOf,
    x0: FloatArray,
    *,
    v_scale: float,
    tol: float,
    max_iterations: int,
) -> NewtonOutcome:
    x = x0.copy()
    f, solve, u = evaluate(x)
    norm = _max_abs(f)
    kicks = 3  # full steps allowed past a failed line search (kinks of piecewise laws)
    kicked_at = np.inf  # the residual the last kick left from
    creeping = 0  # iterations in a row of tiny steps that barely lowered the residual
    last: tuple[FloatArray, FloatArray, float] | None = None  # point, step, length taken
    it = 0
    while it < max_iterations:
        it += 1
        if norm <= tol:
            return NewtonOutcome(x, True, it - 1, "ok")
        dx = _direction(solve, f, v_scale)
        if dx is None and last is not None and last[2] > 1e-3:
            # the step landed where the Jacobian is singular (e.g. a train on a flat piece of
            # its table in a section held only by current sources): half of it, and on
            x_old, dx_old, alpha_old = last
            last = (x_old, dx_old, 0.5 * alpha_old)
            x = x_old + 0.5 * alpha_old * dx_old
            f, solve, u = evaluate(x)
            norm = _max_abs(f)
            continue
        if dx is None:
            return NewtonOutcome(x, False, it, "singular")
        alpha = limit = _step_limit(u, voltages(dx))
        while True:
            x_new = x + alpha * dx
            f_new, solve_new, u_new = evaluate(x_new)
            norm_new = _max_abs(f_new)
            if norm_new < norm or norm_new <= tol or alpha < 1e-6:
                break
            if norm <= 10.0 * tol:  # at the rounding floor of this system: done
                return NewtonOutcome(x, True, it, "ok")
            alpha *= 0.5
        creeping = creeping + 1 if alpha < CREEP_STEP and norm_new > CREEP * norm else 0
        if (alpha < 1e-6 and norm_new >= norm) or creeping >= CREEP_ITERATIONS:
            # the line search failed, or has crept along a floor of the residual
            creeping = 0
            if norm <= tol * 10.0:
                return NewtonOutcome(x, True, it, "ok")
            alpha = limit
            if kicks > 0 and norm < STALL_FACTOR * kicked_at:
                # past a kink the iteration goes on below where it was; a kick that brought
                # it back to the same floor found a positive minimum of the residual (no
                # root: a collapse), and another would only come back to it again
                kicks -= 1
                kicked_at = norm
                x_new = x + alpha * dx
                f_new, solve_new, u_new = evaluate(x_new)
                norm_new = _max_abs(f_new)
            else:
                low = u.size > 0 and float(u.min()) < 0.05 * v_scale
                return NewtonOutcome(x, False, it, "collapse" if low else "stalled")
        last = (x, dx, alpha)
        x, f, solve, u, norm = x_new, f_new, solve_new, u_new, norm_new
        if u.size and float(u.max()) > 20.0 * v_scale:
            return NewtonOutcome(x, False, it, "diverged")
        if u.size and float(u.min()) < 1e-4 * v_scale:
            return NewtonOutcome(x, False, it, "collapse")
    if norm <= tol * 10.0:
        return NewtonOutcome(x, True, max_iterations, "ok")
    return NewtonOutcome(x, False, max_iterations, "max_iterations")
