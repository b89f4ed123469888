"""The damped Newton's rule (``newton_rule``) and its two drivers.

The compiled driver of the fast path's terminals (``kernel.damped_newton``) against the
closed form of one constant-power load P behind a resistance R fed at E: the operated
branch u = E/2 + sqrt(E²/4 − R·P) while P ≤ E²/(4R), else no root, the residual's floor
at u = sqrt(R·P). Then the Python driver (the sparse path's, ``newton.damped_newton``)
on the same terminal equations: one rule, so the same iterates, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from netsim.power import kernel
from netsim.power.newton import MAX_ITERATIONS, NewtonOutcome, damped_newton, outcome

E, R = 3600.0, 1.0  # V, ohm: P_max = E²/(4R) = 3.24 MW
P_MAX = E * E / (4.0 * R)
NONE = np.zeros(0)


def _compiled(z: np.ndarray, u0: np.ndarray, p: np.ndarray, x0: np.ndarray) -> NewtonOutcome:
    m = p.size
    tab_u, tab_f = np.zeros((m, 1)), np.ones((m, 1))  # no limitation
    fixed = np.zeros(m, np.bool_)
    si, x = kernel.damped_newton(
        z, u0, fixed, np.zeros(m), p, NONE, NONE, tab_u, tab_f, x0, E, 1e-12 * E, MAX_ITERATIONS
    )
    return outcome(x, si)


def _solve(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``jac⁻¹ rhs`` by the compiled driver's own elimination (``kernel.dense_solve``), on
    copies: the same linear solve in both drivers (LAPACK's rounds differently)."""
    a, x = jac.copy(), np.array(rhs, np.float64)
    if not kernel.dense_solve(a, x):
        raise np.linalg.LinAlgError("singular")
    return x


def _python(z: np.ndarray, u0: np.ndarray, p: np.ndarray, x0: np.ndarray) -> NewtonOutcome:
    """The same equations through the Python driver: residual and Jacobian from the
    kernel's ``_state``, the step by the same elimination (:func:`_solve`)."""
    m = p.size
    tab_u, tab_f = np.zeros((m, 1)), np.ones((m, 1))
    fixed, u_fixed = np.zeros(m, np.bool_), np.zeros(m)
    top = kernel.tops(p, tab_u, tab_f)

    def evaluate(x: np.ndarray) -> tuple[np.ndarray, Callable, np.ndarray]:
        u, i, col, f = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
        kernel._state(x, fixed, u_fixed, p, NONE, NONE, tab_u, tab_f, top, z, u0, u, i, col, f)
        jac = z * col + np.eye(m)
        return f, lambda rhs: _solve(jac, rhs), u[np.abs(p) > 0.0]

    def voltages(dx: np.ndarray) -> np.ndarray:
        return dx[np.abs(p) > 0.0]

    return damped_newton(evaluate, voltages, x0, v_scale=E, tol=1e-12 * E)


@pytest.mark.parametrize("share", [0.5, 0.9, 0.99, 0.9999])
def test_the_compiled_driver_converges_to_the_operated_branch(share: float) -> None:
    p = share * P_MAX
    out = _compiled(np.array([[R]]), np.array([E]), np.array([p]), np.array([E]))
    assert out.converged and out.reason == "ok"
    assert out.x[0] == pytest.approx(E / 2 + math.sqrt(E * E / 4 - R * p), rel=1e-9)


@pytest.mark.parametrize("excess", [1.0001, 1.01, 1.2, 3.0])
def test_the_compiled_driver_ends_on_the_floor_without_a_root(excess: float) -> None:
    out = _compiled(np.array([[R]]), np.array([E]), np.array([excess * P_MAX]), np.array([E]))
    assert not out.converged
    assert out.reason in ("stalled", "collapse")
    assert out.x[0] == pytest.approx(math.sqrt(R * excess * P_MAX), rel=0.01), out
    assert out.iterations < MAX_ITERATIONS


def _three(scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three trains on a line fed at both ends: transfer resistances of a 1 ohm line with
    sources of 0.05 ohm (positive, symmetric, diagonal largest), one regenerating."""
    x = np.array([0.2, 0.5, 0.7])
    r_line, r_src = 1.0, 0.05
    total = r_line + 2 * r_src
    a = r_src + r_line * x  # resistance to the left source
    z = np.array([[min(a[k], a[ll]) * (total - max(a[k], a[ll])) / total for ll in range(3)]
                  for k in range(3)])  # fmt: skip
    p = np.array([1.2e6, 2.0e6, -0.5e6]) * scale
    return z, np.full(3, E), p


@pytest.mark.parametrize("scale", [0.5, 1.0, 3.0, 6.0, 12.0])
def test_the_two_drivers_of_the_rule_agree_bit_for_bit(scale: float) -> None:
    z, u0, p = _three(scale)
    x0 = u0.copy()
    a, b = _compiled(z, u0, p, x0.copy()), _python(z, u0, p, x0.copy())
    assert (a.converged, a.reason, a.iterations) == (b.converged, b.reason, b.iterations)
    assert np.array_equal(a.x, b.x)


def test_the_drivers_see_both_ends_the_network_offers() -> None:
    """The cases above reach both a root and no root (else the agreement says little)."""
    reasons = {_compiled(*_three(s), _three(s)[1].copy()).reason for s in (1.0, 12.0)}
    assert "ok" in reasons and reasons - {"ok"}
