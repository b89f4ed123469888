"""Compiled (numba) kernels of the fast path: the trains inserted, the lean Newton, the outputs.

For a given impedance matrix ``zf`` and no-train voltages ``v0`` (base network or a
mode network, :mod:`netsim.power.zbus`) :func:`_prepare` inserts the trains (interpolated
transfer impedances plus the same-segment Green's function), :func:`_newton` runs the
lean full-step Newton on the terminal voltages (unknown: current for trains at their
maximum voltage) and :func:`_outputs` computes node voltages, source voltages and the
catenary/rail potentials at the trains. These are the one implementation: the fast path's
other formulations (``FastCore.prepare``, ``terminal_newton``, ``zbus._potentials``) call
them, and :func:`run_pass` fuses the three for one mode set so that a pass costs a few
microseconds instead of ~100 numpy calls.

``run_pass`` reports failure (None) where the lean Newton hands over to the damped
iteration; the caller then solves the same formulation with it (``zbus._terminal_pass``).
``STATS`` counts kernel passes (tests check the steady case uses it);
``PowerSolver(..., use_kernel=False)`` switches the fused passes and the steady kernel off
(the general path's orchestration of the same kernels).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.power import law_kernel as LK
from netsim.power import newton_rule as NR
from netsim.power.laws import Laws
from netsim.power.tables import BoolArray, FloatArray, IntArray
from netsim.power.topology import CompiledNetwork, Location

__all__ = [
    "STATS",
    "Geometry",
    "KernelOut",
    "geometry",
    "load_kernels",
    "mode_pass",
    "potentials",
    "run_pass",
]

#: fused kernel passes that converged / handed over; steady steps solved / handed over /
#: resumed after a source re-selection
STATS = {"kernel": 0, "fallback": 0, "steady": 0, "steady_fallback": 0, "steady_resumed": 0}

KernelOut = tuple[int, int, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


@njit(cache=True)
def _mode_pass(  # noqa: PLR0917 (numba: positional)
    zf: Any,
    v0: Any,
    idx: Any,
    wt: Any,
    seg: Any,
    t: Any,
    r_sum: Any,
    rail_share: Any,
    p: Any,
    tab_u: Any,
    tab_f: Any,
    fixed: Any,
    u_fixed: Any,
    warm: Any,
    has_warm: bool,
    tol: float,
    src_p: Any,
    src_n: Any,
) -> Any:
    y_t, z, local, u0 = _prepare(zf, v0, idx, wt, seg, t, r_sum)
    no = np.zeros(0)  # (the pass's laws are constant power: trains, power terminals)
    status, iters, u, i = _newton(
        z, u0, p, no, no, tab_u, tab_f, fixed, u_fixed, warm, has_warm, tol
    )
    return status, iters, u, i, y_t, z, local, u0


@njit(cache=True)
def _prepare(zf: Any, v0: Any, idx: Any, wt: Any, seg: Any, t: Any, r_sum: Any) -> Any:  # noqa: PLR0917
    """Trains inserted: node voltages per unit train current, transfer impedances (local
    same-segment terms included), local terms alone, open-circuit train voltages."""
    m, n = idx.shape[0], zf.shape[0]
    # transfer impedances: y_t[k] = sum_c wt[k,c] zf[idx[k,c]] (node voltage per unit current)
    y_t = np.zeros((m, n))
    for k in range(m):
        for c in range(4):
            w = wt[k, c]
            row = idx[k, c]
            for j in range(n):
                y_t[k, j] += w * zf[row, j]
    z = np.empty((m, m))
    local = np.zeros((m, m))
    u0 = np.empty(m)
    for k in range(m):
        for ll in range(m):
            s = 0.0
            for c in range(4):
                s += y_t[k, idx[ll, c]] * wt[ll, c]
            if seg[k] == seg[ll]:
                lo, hi = min(t[k], t[ll]), max(t[k], t[ll])
                local[k, ll] = r_sum[k] * lo * (1.0 - hi)
            z[k, ll] = s + local[k, ll]
        s = 0.0
        for c in range(4):
            s += v0[idx[k, c]] * wt[k, c]
        u0[k] = s
    return y_t, z, local, u0


@njit(cache=True)
def _newton(  # noqa: PLR0917 (numba: positional)
    z: Any,
    u0: Any,
    p: Any,
    a: Any,
    b: Any,
    tab_u: Any,
    tab_f: Any,
    fixed: Any,
    u_fixed: Any,
    warm: Any,
    has_warm: bool,
    tol: float,
) -> Any:
    """Lean full-step Newton on the terminals' unknowns (voltage; current where ``fixed`` at
    ``u_fixed``); status 0 = converged, else where a full step would not reduce the residual
    (the caller hands over to the damped iteration).

    The laws are ``p·λ(u)/u`` (constant power, limitation table), plus ``a + b·u`` where
    ``a``, ``b`` are given (size 0: none; compensating sources)."""
    m = z.shape[0]
    top = tops(p, tab_u, tab_f)
    x = np.empty(m)
    for k in range(m):
        if fixed[k]:
            x[k] = 0.0
        elif has_warm and warm[k] > 0.0:
            x[k] = warm[k]
        else:
            x[k] = u0[k]
        if not fixed[k] and not x[k] > 0.0:
            return 1, 0, x, x
    u = np.empty(m)
    i = np.empty(m)
    col = np.empty(m)
    f = np.empty(m)
    norm = _state(x, fixed, u_fixed, p, a, b, tab_u, tab_f, top, z, u0, u, i, col, f)
    jac = np.empty((m, m))
    dx = np.empty(m)
    for it in range(1, 16):
        if norm <= tol:
            return 0, it - 1, u, i
        for k in range(m):
            for ll in range(m):
                jac[k, ll] = z[k, ll] * col[ll]
            if not fixed[k]:
                jac[k, k] += 1.0
            dx[k] = -f[k]
        if not dense_solve(jac, dx):
            return 2, it, x, i
        x_new = x + dx
        ratio = 1.0
        for k in range(m):
            if not fixed[k]:
                ratio = min(ratio, x_new[k] / x[k])
        if not ratio >= 0.3:
            return 2, it, x, i
        norm_new = _state(x_new, fixed, u_fixed, p, a, b, tab_u, tab_f, top, z, u0, u, i, col, f)
        if not norm_new < norm and norm_new > tol:
            return 3, it, x, i
        x, norm = x_new, norm_new
    return 4, 15, x, i


@njit(cache=True)
def dense_solve(a: Any, b: Any) -> bool:
    """Solve ``a x = b`` in place (``a`` becomes its LU factors, ``b`` the answer) by
    Gaussian elimination with partial pivoting: the terminals' Newton systems, a few to a
    few dozen unknowns, where LAPACK's call through ``np.linalg.solve`` (its copies, its
    checks) cost more than the elimination. False where a pivot is zero or not finite
    (singular, or a NaN in the system): ``a`` and ``b`` are then left part-way."""
    n = b.size
    for c in range(n):
        p, best = c, abs(a[c, c])
        for r in range(c + 1, n):
            v = abs(a[r, c])
            if v > best:
                p, best = r, v
        if not (best > 0.0 and np.isfinite(best)):
            return False
        if p != c:
            for j in range(n):
                a[c, j], a[p, j] = a[p, j], a[c, j]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / a[c, c]
        for r in range(c + 1, n):
            f = a[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, n):
                    a[r, j] -= f * a[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for j in range(c + 1, n):
            s -= a[c, j] * b[j]
        b[c] = s / a[c, c]
    return bool(np.isfinite(b).all())


@njit(cache=True)
def tops(p: Any, tab_u: Any, tab_f: Any) -> Any:
    """``law_kernel.table_top`` of each terminal."""
    top = np.empty(p.size)
    for k in range(p.size):
        top[k] = LK.table_top(p[k], tab_u[k], tab_f[k])
    return top


@njit(cache=True)
def _state(  # noqa: PLR0917 (numba: positional)
    x: Any,
    fixed: Any,
    u_fixed: Any,
    p: Any,
    a: Any,
    b: Any,
    tab_u: Any,
    tab_f: Any,
    top: Any,
    z: Any,
    u0: Any,
    u: Any,
    i: Any,
    col: Any,
    f: Any,
) -> float:
    """Terminal voltages, currents, Jacobian column scales and residual max-norm at ``x``."""
    m = x.size
    affine = a.size > 0
    for k in range(m):
        if fixed[k]:
            u[k] = u_fixed[k]
            uk = 1.0
        else:
            u[k] = x[k]
            uk = x[k]
        ak, bk = (a[k], b[k]) if affine else (0.0, 0.0)
        ik, dik, _ = LK.element_current(uk, p[k], ak, bk, tab_u[k], tab_f[k], top[k])
        if fixed[k]:
            i[k], col[k] = x[k], 1.0
        else:
            i[k], col[k] = ik, dik
    norm = 0.0
    for k in range(m):
        s = u[k] - u0[k]
        for ll in range(m):
            s += z[k, ll] * i[ll]
        f[k] = s
        norm = max(norm, abs(s))
    return norm


@njit(cache=True)
def damped_newton(  # noqa: PLR0917 (numba: positional)
    z: Any,
    u0: Any,
    fixed: Any,
    u_fixed: Any,
    p: Any,
    a: Any,
    b: Any,
    tab_u: Any,
    tab_f: Any,
    x0: Any,
    v_scale: float,
    tol: float,
    max_iterations: int,
) -> Any:
    """The damped Newton (:mod:`netsim.power.newton_rule`'s rule) on the terminals'
    ``F(x) = u - u0 + Z i(u)``, driven here: ``(si, x)``, the machine's end state and the
    answer (``newton.outcome`` reads them). Unknown: voltage, current where ``fixed``."""
    m = x0.size
    top = tops(p, tab_u, tab_f)
    ncp = 0
    for k in range(m):
        if not fixed[k] and abs(p[k]) > 0.0:
            ncp += 1
    cp = np.empty(ncp, np.int64)
    j = 0
    for k in range(m):
        if not fixed[k] and abs(p[k]) > 0.0:
            cp[j] = k
            j += 1
    x = x0.copy()
    u_all, i_all, col, f = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    ue_all, col_e, f_e = np.empty(m), np.empty(m), np.empty(m)
    _state(x, fixed, u_fixed, p, a, b, tab_u, tab_f, top, z, u0, u_all, i_all, col, f)
    u, ue, dv = u_all[cp], np.empty(ncp), np.empty(ncp)
    dx, xe, last_x, last_dx = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    jac = np.empty((m, m))
    si, sf = NR.start(NR.nan_max_abs(f), tol, v_scale, max_iterations)
    while True:
        req = NR.advance(si, sf, x, dx, xe, last_x, last_dx, u, ue, dv)
        if si[NR.I_ACCEPTED]:
            col[:] = col_e
            f[:] = f_e
        if req == NR.REQ_EVAL:
            _state(xe, fixed, u_fixed, p, a, b, tab_u, tab_f, top, z, u0, ue_all, i_all,
                   col_e, f_e)  # fmt: skip
            sf[NR.F_NORM_E] = NR.nan_max_abs(f_e)
            for k in range(ncp):
                ue[k] = ue_all[cp[k]]
        elif req == NR.REQ_DIR:
            for k in range(m):  # J = Z diag(di/du) + I (the free terminals' rows)
                for ll in range(m):
                    one = 1.0 if ll == k and not fixed[k] else 0.0
                    jac[k, ll] = z[k, ll] * col[ll] + one
            for k in range(m):
                dx[k] = -f[k]
            if not dense_solve(jac, dx):  # a singular or non-finite matrix
                si[NR.I_SOLVED] = 0
                continue
            for k in range(ncp):
                dv[k] = dx[cp[k]]
        else:
            return si, x


@njit(cache=True)
def _outputs(  # noqa: PLR0917 (numba: positional)
    v0: Any,
    y_t: Any,
    i: Any,
    local: Any,
    idx: Any,
    wt: Any,
    rail_share: Any,
    src_p: Any,
    src_n: Any,
) -> Any:
    """Node voltages with the trains' currents ``i``, the sources' terminal voltages and
    the trains' catenary and rail potentials (:func:`potentials`)."""
    m, n = y_t.shape
    vf = v0.copy()
    for k in range(m):
        ik = i[k]
        for j in range(n):
            vf[j] -= y_t[k, j] * ik
    src_u = np.empty(src_p.size)
    for s in range(src_p.size):
        src_u[s] = vf[src_p[s]] - vf[src_n[s]]
    cat_v, rail_v = potentials(vf, i, local, idx, wt, rail_share)
    return vf, src_u, cat_v, rail_v


@njit(cache=True)
def potentials(vf: Any, i: Any, local: Any, idx: Any, wt: Any, rail_share: Any) -> Any:  # noqa: PLR0917
    """Catenary and rail potentials at the trains, linear-consistent with the node voltages
    ``vf`` and the currents ``i`` (so that KCL holds to rounding even next to tiny
    resistances): interpolated between the segment's nodes, less the same-segment terms."""
    m = i.size
    cat_v = np.empty(m)
    rail_v = np.empty(m)
    for k in range(m):
        li = 0.0
        for ll in range(m):
            li += local[k, ll] * i[ll]
        cat_v[k] = vf[idx[k, 0]] * wt[k, 0] + vf[idx[k, 1]] * wt[k, 1] - (1.0 - rail_share[k]) * li
        rail_v[k] = -(vf[idx[k, 2]] * wt[k, 2] + vf[idx[k, 3]] * wt[k, 3]) + rail_share[k] * li
    return cat_v, rail_v


@njit(cache=True)
def _fused(  # noqa: PLR0917 (numba: positional)
    zf: Any,
    v0: Any,
    idx: Any,
    wt: Any,
    seg: Any,
    t: Any,
    r_sum: Any,
    rail_share: Any,
    p: Any,
    tab_u: Any,
    tab_f: Any,
    fixed: Any,
    u_fixed: Any,
    warm: Any,
    has_warm: bool,
    tol: float,
    src_p: Any,
    src_n: Any,
) -> Any:
    status, iters, u, i, y_t, _z, local, _u0 = _mode_pass(
        zf, v0, idx, wt, seg, t, r_sum, rail_share, p, tab_u, tab_f, fixed, u_fixed, warm,
        has_warm, tol, src_p, src_n,
    )  # fmt: skip
    if status != 0:
        e = np.zeros(0)
        return status, iters, e, e, e, e, e, e
    vf, src_u, cat_v, rail_v = _outputs(v0, y_t, i, local, idx, wt, rail_share, src_p, src_n)
    return status, iters, u.copy(), i.copy(), vf, src_u, cat_v, rail_v


def mode_pass(
    zf: FloatArray,
    v0: FloatArray,
    *,
    idx: IntArray,
    wt: FloatArray,
    seg: IntArray,
    t: FloatArray,
    r_sum: FloatArray,
    rail_share: FloatArray,
    p: FloatArray,
    tab_u: FloatArray,
    tab_f: FloatArray,
    fixed: BoolArray,
    u_fixed: FloatArray,
    warm: FloatArray | None,
    tol: float,
    src_p: IntArray,
    src_n: IntArray,
) -> KernelOut:
    """One mode set of one step: ``(status, iterations, tr_u, tr_i, vf, src_u, cat_v, rail_v)``;
    status 0 = converged, otherwise the damped Newton must solve this pass."""
    has_warm = warm is not None and warm.size == p.size
    out: KernelOut = _fused(
        zf, v0, idx, wt, seg, t, r_sum, rail_share, p, tab_u, tab_f, fixed, u_fixed,
        warm if has_warm else p, has_warm, tol, src_p, src_n,
    )  # fmt: skip
    return out


@dataclass
class Geometry:
    """Mode- and matrix-independent train data of one step (kernel inputs)."""

    idx: IntArray  # (m, 4) catenary a, b and rail a, b nodes of each train's segment
    wt: FloatArray  # (m, 4) interpolation weights (rail ones negative)
    seg: IntArray
    t: FloatArray
    r_sum: FloatArray
    rail_share: FloatArray


def geometry(
    seg_nodes: IntArray, seg_r_sum: FloatArray, seg_rail_share: FloatArray, loc: Location
) -> Geometry:
    seg, t = loc.segment, loc.fraction
    wt = np.empty((seg.size, 4))
    omt = 1.0 - t
    wt[:, 0], wt[:, 1], wt[:, 2], wt[:, 3] = omt, t, -omt, -t
    return Geometry(
        np.ascontiguousarray(seg_nodes[seg]),
        wt,
        seg,
        np.ascontiguousarray(t, np.float64),
        seg_r_sum[seg],
        seg_rail_share[seg],
    )


def run_pass(
    zf: FloatArray,
    v0: FloatArray,
    g: Geometry,
    laws: Laws,
    *,
    tol: float,
    net: CompiledNetwork,
    warm: FloatArray | None,
    enabled: bool = True,
) -> tuple[int, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray] | None:
    """:func:`mode_pass` for one mode set of the trains ``g``: ``(iterations, tr_u, tr_i, vf,
    src_u, cat_v, rail_v)``, or None when the damped Newton must solve the pass (or the
    fused passes are switched off: ``enabled``)."""
    if not enabled:
        return None
    status, iters, u_t, i_t, vf, src_u, cat_v, rail_v = mode_pass(
        zf,
        v0,
        idx=g.idx,
        wt=g.wt,
        seg=g.seg,
        t=g.t,
        r_sum=g.r_sum,
        rail_share=g.rail_share,
        p=laws.p,
        tab_u=laws.lam_u,
        tab_f=laws.lam_f,
        fixed=laws.fixed,
        u_fixed=laws.u_fixed,
        warm=warm,
        tol=tol,
        src_p=net.src_p,
        src_n=net.src_n,
    )
    if status != 0:
        STATS["fallback"] += 1
        return None
    STATS["kernel"] += 1
    return iters, u_t, i_t, vf, src_u, cat_v, rail_v


def load_kernels() -> None:
    """Load the kernels the fast path's formulations call from Python, with the types they
    call them with (``netsim.engine.warm``): one train at the middle of a one-node line."""
    z, one, idx = np.zeros((1, 1)), np.ones(1), np.zeros((1, 4), np.int64)
    wt, seg, half = np.full((1, 4), 0.5), np.zeros(1, np.int64), np.full(1, 0.5)
    y_t, _, local, _ = _prepare(z, one, idx, wt, seg, half, one)
    _outputs(one, y_t, one, local, idx, wt, half, seg, seg)
    potentials(one, one, local, idx, wt, half)
