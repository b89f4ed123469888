"""Newton on the terminal voltages of the fast path (trains and compensating sources).

``F(x) = u - u0 + Z i(u) = 0``: unknown ``u`` for current-law terminals and ``i`` for
voltage-law ones (trains at their maximum voltage), ``J = I + Z diag(di/du)``. The lean
full-step loop of the steady stepping case (``kernel._newton``) hands over to the damped
iteration of :mod:`netsim.power.newton` as soon as a full step would not reduce the
residual.
"""

from __future__ import annotations

import numpy as np

from netsim.power import kernel
from netsim.power.laws import (
    Laws,
    SourceParams,
    concat_laws,
    law_current,
    source_laws,
)
from netsim.power.newton import MAX_ITERATIONS, NewtonOutcome, outcome
from netsim.power.tables import FloatArray, IntArray, f64

__all__ = ["compensating_laws", "load_kernels", "newton", "terminal_laws", "terminal_state"]


def terminal_laws(tr: Laws, sp: SourceParams, mode: IntArray, comp: IntArray) -> Laws:
    """Trains' laws, then compensating laws (mode minus base) of sources off their base mode."""
    return concat_laws(tr, compensating_laws(sp, mode, comp))


def compensating_laws(sp: SourceParams, mode: IntArray, comp: IntArray) -> Laws:
    """The laws of the elements compensating the sources ``comp`` from their base (Norton)
    law to their law in ``mode``: ``i_mode(u) - i_base(u)``."""
    sub = sp.take(comp)
    law = source_laws(sub, mode[comp])
    base = source_laws(sub, np.zeros(comp.size, np.int64))
    return Laws(law.a - base.a, law.b - base.b, law.p, law.lam_u, law.lam_f, law.fixed, law.u_fixed)


def terminal_state(laws: Laws, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    u = np.where(laws.fixed, laws.u_fixed, x)
    i_law, _, _ = law_current(laws, np.where(laws.fixed, 1.0, u))
    return u, np.where(laws.fixed, x, i_law)


def newton(
    z: FloatArray, u0: FloatArray, laws: Laws, x0: FloatArray, v_scale: float, *, lean: bool = True
) -> NewtonOutcome:
    """The lean Newton, then the damped one where it gives up; ``lean=False``: the damped
    one alone (the caller's fused kernel pass already ran the lean one on this system)."""
    if lean:
        out = _newton_lean(z, u0, laws, x0, 1e-12 * v_scale)
        if out is not None:
            return out
    return _newton_general(z, u0, laws, x0, v_scale)


def _newton_lean(
    z: FloatArray, u0: FloatArray, laws: Laws, x: FloatArray, tol: float
) -> NewtonOutcome | None:
    """Lean full-step Newton (``kernel._newton``); terminals at a fixed voltage have their
    current as unknown. None (the caller falls back to the damped general iteration) as soon
    as a full step would not reduce the residual."""
    affine = bool(np.any(laws.a != 0.0) or np.any(laws.b != 0.0))
    a, b = (f64(laws.a), f64(laws.b)) if affine else (_NONE, _NONE)
    fixed = np.ascontiguousarray(laws.fixed, np.bool_)
    if not bool((x[~fixed] > 0.0).all()):
        return None
    status, it, u, i = kernel._newton(
        f64(z), f64(u0), f64(laws.p), a, b, f64(laws.lam_u), f64(laws.lam_f), fixed,
        f64(laws.u_fixed), f64(x), True, tol,
    )  # fmt: skip
    if status != 0:
        return None
    return NewtonOutcome(np.where(fixed, i, u), True, it, "ok", i)


_NONE = np.zeros(0)


def load_kernels() -> None:
    """Load the kernels the two Newton loops call, with the types they call them with
    (``netsim.engine.warm``): one terminal at 1 V, no law."""
    one = np.ones(1)
    no = Laws(np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 1)), np.ones((1, 1)),
              np.zeros(1, bool), np.zeros(1))  # fmt: skip
    _newton_lean(np.zeros((1, 1)), one, no, one, 1e-9)
    _newton_general(np.zeros((1, 1)), one, no, one, 1.0)


def _newton_general(
    z: FloatArray, u0: FloatArray, laws: Laws, x0: FloatArray, v_scale: float
) -> NewtonOutcome:
    """The damped iteration, compiled (``kernel.damped_newton``)."""
    affine = bool(np.any(laws.a != 0.0) or np.any(laws.b != 0.0))
    a, b = (f64(laws.a), f64(laws.b)) if affine else (_NONE, _NONE)
    si, x = kernel.damped_newton(
        f64(z), f64(u0), np.ascontiguousarray(laws.fixed, np.bool_), f64(laws.u_fixed),
        f64(laws.p), a, b, f64(laws.lam_u), f64(laws.lam_f), f64(x0), float(v_scale),
        1e-12 * v_scale, MAX_ITERATIONS,
    )  # fmt: skip
    return outcome(x, si)
