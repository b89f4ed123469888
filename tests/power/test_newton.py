"""The damped Newton on the closed form of one constant-power load behind a source.

A load of power P at the end of a resistance R fed at E has the voltage
u = E/2 + sqrt(E²/4 − R·P) (the operated branch) while P ≤ E²/(4R); beyond that there is
no root and the residual u − E + R·P/u has a positive minimum (at u = sqrt(R·P)): the
iteration must say so quickly, not slide along that floor.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from netsim.power.newton import MAX_ITERATIONS, damped_newton

E, R = 3600.0, 1.0  # V, ohm: P_max = E²/(4R) = 3.24 MW
P_MAX = E * E / (4.0 * R)


def _load(p: float) -> Callable[[np.ndarray], tuple[np.ndarray, Callable, np.ndarray]]:
    def evaluate(x: np.ndarray) -> tuple[np.ndarray, Callable, np.ndarray]:
        u = float(x[0])
        jac = 1.0 - R * p / (u * u)
        return np.array([u - E + R * p / u]), lambda rhs: rhs / jac, x.copy()

    return evaluate


@pytest.mark.parametrize("share", [0.5, 0.9, 0.99, 0.9999])
def test_a_feasible_load_converges_to_the_operated_branch(share: float) -> None:
    p = share * P_MAX
    out = damped_newton(_load(p), lambda dx: dx, np.array([E]), v_scale=E, tol=1e-12 * E)
    exact = E / 2 + math.sqrt(E * E / 4 - R * p)
    assert out.converged
    assert out.x[0] == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("excess", [1.0001, 1.01, 1.2, 3.0])
def test_no_root_ends_on_the_floor_of_the_residual(excess: float) -> None:
    out = damped_newton(
        _load(excess * P_MAX), lambda dx: dx, np.array([E]), v_scale=E, tol=1e-12 * E
    )
    assert not out.converged
    assert out.reason in ("stalled", "collapse")
    # where it ends: at the floor, the residual's minimum u = sqrt(R·P) (the nose)
    assert out.x[0] == pytest.approx(math.sqrt(R * excess * P_MAX), rel=0.01), out
    # and soon: before the floor rules it kicked back to that minimum until the limit
    # (40, 40, 40 and 31 iterations for these four loads), now 25, 15, 10 and 11
    assert out.iterations <= 26 < MAX_ITERATIONS, out
