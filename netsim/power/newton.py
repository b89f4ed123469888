"""Damped Newton iteration shared by the two solver paths: the Python driver.

The caller supplies ``evaluate(x) -> (F, J_solve, u)`` where ``J_solve(F)`` returns
the Newton step and ``u`` are the terminal voltages of constant-power elements
(kept positive by the damping). Convergence is reported, never raised; a voltage
heading to zero, a singular Jacobian or a voltage running away (regeneration with
nowhere to go) end the iteration with a reason.

The iteration's rule is compiled, once (:mod:`netsim.power.newton_rule`); this module
answers its requests with the caller's functions (the sparse path's SuperLU). The fast
path's terminals drive the same rule from compiled code (``kernel.damped_newton``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from netsim.power import newton_rule as R
from netsim.power.tables import FloatArray, IntArray

__all__ = ["NewtonOutcome", "damped_newton", "load_kernels", "outcome"]

Evaluate = Callable[[FloatArray], tuple[FloatArray, Callable[[FloatArray], FloatArray], FloatArray]]
VoltageOf = Callable[[FloatArray], FloatArray]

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
    """Newton with a step limit keeping every constant-power voltage between 30 % and 3x its
    value (:func:`netsim.power.newton_rule.advance`, the rule), driven in Python.

    ``tol`` is the absolute residual tolerance, ``v_scale`` the network's voltage scale.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _drive(
            evaluate, voltages, x0, v_scale=v_scale, tol=tol, max_iterations=max_iterations
        )


def _max_abs(a: FloatArray) -> float:
    """max |a| (0 for an empty array; NaN if any is NaN): the array method, not the numpy
    function with ``initial`` (whose Python wrapper costs several times the reduction on the
    few values a Newton step has)."""
    return float(np.abs(a).max()) if a.size else 0.0


def _drive(
    evaluate: Evaluate,
    voltages: VoltageOf,
    x0: FloatArray,
    *,
    v_scale: float,
    tol: float,
    max_iterations: int,
) -> NewtonOutcome:
    """The rule's requests answered with ``evaluate`` (a residual, its Jacobian's solver and
    the constant-power voltages at a point) and ``voltages`` (those voltages along a step)."""
    x = np.array(x0, np.float64)
    f, solve, u_now = evaluate(x.copy())
    u = np.array(u_now, np.float64)
    ue, dv = np.empty(u.size), np.empty(u.size)
    dx, xe, last_x, last_dx = (np.zeros(x.size) for _ in range(4))
    si, sf = R.start(_max_abs(f), tol, v_scale, max_iterations)
    f_e, solve_e = f, solve
    while True:
        req = R.advance(si, sf, x, dx, xe, last_x, last_dx, u, ue, dv)
        if si[R.I_ACCEPTED]:
            f, solve = f_e, solve_e
        if req == R.REQ_EVAL:
            f_e, solve_e, u_e = evaluate(xe.copy())
            sf[R.F_NORM_E] = _max_abs(f_e)
            ue[:] = u_e
        elif req == R.REQ_DIR:
            try:
                dx[:] = -solve(f)
            except (np.linalg.LinAlgError, RuntimeError):
                si[R.I_SOLVED] = 0
                continue
            dv[:] = voltages(dx)
        else:
            return outcome(x, si)


def outcome(x: FloatArray, si: IntArray) -> NewtonOutcome:
    """The machine's end as a :class:`NewtonOutcome`."""
    reason = R.REASONS[int(si[R.I_REASON])]
    return NewtonOutcome(x, reason == "ok", int(si[R.I_ITERS]), reason)


def load_kernels() -> None:
    """Load the rule's kernels as this driver calls them (``netsim.engine.warm``): one
    linear unknown, solved in one step."""

    def evaluate(
        x: FloatArray,
    ) -> tuple[FloatArray, Callable[[FloatArray], FloatArray], FloatArray]:
        return x - 1.0, lambda rhs: rhs, x.copy()

    damped_newton(evaluate, lambda dx: dx, np.zeros(1), v_scale=1.0, tol=1e-12)
