"""General sparse path: Newton on the full nodal (MNA) system of a netlist.

Unknowns are the voltages of every node of every fed section (one reference node
per section, since the DC circuit floats) plus the current of every element on a
voltage law (trains at their maximum voltage). Each iteration assembles
``J = G + A diag(di/du) A^T`` (bordered by the voltage-law rows) and factorises
it with SuperLU. Used for one-off solves, large networks and as the reference the
fast path is verified against.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from netsim.power.laws import Laws, law_current
from netsim.power.netlist import Netlist
from netsim.power.newton import NewtonOutcome, damped_newton
from netsim.power.tables import BoolArray, FloatArray, IntArray

__all__ = ["SparseSolution", "solve_netlist"]


@dataclass
class SparseSolution:
    v: FloatArray  # node voltages (reference node of each section at 0; unfed nodes 0)
    u: FloatArray  # element terminal voltages
    i: FloatArray  # element currents (consumer frame); 0 for inactive elements
    outcome: NewtonOutcome


@dataclass
class _System:
    unknown: IntArray  # node -> unknown index, -1 for reference / unfed nodes
    n_v: int
    g: sps.csr_matrix
    active: BoolArray  # element in a fed section


def _system(netlist: Netlist, component_ref: IntArray, component_fed: BoolArray) -> _System:
    fed_node = component_fed[netlist.node_component]
    refs = component_ref[component_fed]
    is_ref = np.zeros(netlist.n_nodes, bool)
    is_ref[refs] = True
    solve_node = fed_node & ~is_ref
    unknown = np.full(netlist.n_nodes, -1, np.int64)
    unknown[solve_node] = np.arange(int(solve_node.sum()))
    n_v = int(solve_node.sum())
    g = 1.0 / netlist.br_r
    a, b = unknown[netlist.br_a], unknown[netlist.br_b]
    rows, cols, vals = [], [], []
    for r, c, s in ((a, a, g), (b, b, g), (a, b, -g), (b, a, -g)):
        m = (r >= 0) & (c >= 0)
        rows.append(r[m])
        cols.append(c[m])
        vals.append(s[m])
    gm = sps.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_v, n_v)
    )
    active = fed_node[netlist.elem_p]
    return _System(unknown, n_v, gm, active)


def solve_netlist(
    netlist: Netlist,
    laws: Laws,
    *,
    component_ref: IntArray,
    component_fed: BoolArray,
    v_scale: float,
    tol_a: float,
    start: tuple[FloatArray, FloatArray],
    v_init: FloatArray | None = None,
    dense: bool = False,
) -> SparseSolution:
    """Solve the netlist with every element on the law given (one mode set).

    ``dense=True`` solves each Newton step with a dense LU of the full nodal matrix (the
    naive baseline reported beside the sparse and fast paths in benchmarks/bench_power.py).

    ``start = (a, b)`` are affine laws of all elements for the linear first guess
    (sources conducting, trains absent) used when ``v_init`` is not given.
    """
    sysm = _system(netlist, component_ref, component_fed)
    free = sysm.active & ~laws.fixed
    fixed = np.flatnonzero(sysm.active & laws.fixed)
    up, un = sysm.unknown[netlist.elem_p], sysm.unknown[netlist.elem_n]
    n_v, n_x = sysm.n_v, sysm.n_v + fixed.size
    fidx = np.flatnonzero(free)

    def full_v(x: FloatArray) -> FloatArray:
        v = np.zeros(netlist.n_nodes)
        mask = sysm.unknown >= 0
        v[mask] = x[sysm.unknown[mask]]
        return v

    def incidence(elems: IntArray) -> Callable[[FloatArray], FloatArray]:
        """The unknowns' sums of the elements' currents: +w at + nodes, -w at - nodes."""
        both = np.concatenate((up[elems], un[elems]))
        m = both >= 0
        sign = np.concatenate((np.ones(elems.size), -np.ones(elems.size)))[m]
        rows = both[m]

        def stamp(w: FloatArray) -> FloatArray:
            sums = np.bincount(rows, weights=np.concatenate((w, w))[m] * sign, minlength=n_x)
            out: FloatArray = sums.astype(np.float64, copy=False)
            return out

        return stamp

    sub = laws.take(fidx)
    stamp_free, stamp_fixed = incidence(fidx), incidence(fixed)

    ep, en = up[fidx], un[fidx]
    stamps = [
        (ra, ca, s, (ra >= 0) & (ca >= 0))
        for ra, ca, s in ((ep, ep, 1.0), (en, en, 1.0), (ep, en, -1.0), (en, ep, -1.0))
    ]
    border_r: list[IntArray] = []
    border_c: list[IntArray] = []
    border_v: list[FloatArray] = []
    col = n_v + np.arange(fixed.size)
    for nodes, s in ((up[fixed], 1.0), (un[fixed], -1.0)):
        m = nodes >= 0
        border_r += [nodes[m], col[m]]
        border_c += [col[m], nodes[m]]
        border_v += [np.full(int(m.sum()), s), np.full(int(m.sum()), s)]
    g_coo = sysm.g.tocoo()
    jac_r = np.concatenate([g_coo.row, *(ra[m] for ra, _, _, m in stamps), *border_r])
    jac_c = np.concatenate([g_coo.col, *(ca[m] for _, ca, _, m in stamps), *border_c])

    def jacobian(di: FloatArray) -> sps.csc_matrix:
        """G + sum_e di_e (e_p - e_n)(e_p - e_n)^T, bordered by the fixed elements' rows."""
        vals = np.concatenate([g_coo.data, *(s * di[m] for _, _, s, m in stamps), *border_v])
        return sps.csc_matrix((vals, (jac_r, jac_c)), shape=(n_x, n_x))

    def evaluate(
        x: FloatArray,
    ) -> tuple[FloatArray, Callable[[FloatArray], FloatArray], FloatArray]:
        v = full_v(x)
        u = v[netlist.elem_p] - v[netlist.elem_n]
        i_free, di, _ = law_current(sub, u[fidx])
        f = stamp_free(i_free) + stamp_fixed(x[n_v:])
        f[:n_v] += sysm.g @ x[:n_v]
        f[n_v:] = u[fixed] - laws.u_fixed[fixed]
        factor: list[Callable[[FloatArray], FloatArray]] = []

        def solve(rhs: FloatArray) -> FloatArray:
            # the Jacobian is assembled and factorised only where a step is taken from x
            # (the line search evaluates residuals alone)
            if n_x == 0:
                return np.zeros(0)
            if not factor:
                factor.append(_factorise(jacobian(di), dense=dense))
            return factor[0](rhs)

        return f, solve, u[fidx][np.abs(sub.p) > 0.0]

    def voltages(dx: FloatArray) -> FloatArray:
        dv = full_v(dx)
        du = dv[netlist.elem_p] - dv[netlist.elem_n]
        return du[fidx][np.abs(laws.p[fidx]) > 0.0]

    x0 = np.zeros(n_x)
    mask = sysm.unknown >= 0
    if v_init is None:
        v_init = _linear_start(netlist, sysm, start)
    x0[sysm.unknown[mask]] = v_init[mask]
    x0[n_v:] = laws.p[fixed] / np.maximum(laws.u_fixed[fixed], 1.0)
    out = damped_newton(evaluate, voltages, x0, v_scale=v_scale, tol=tol_a)
    v = full_v(out.x)
    u = v[netlist.elem_p] - v[netlist.elem_n]
    i = np.zeros(u.size)
    i_free, _, _ = law_current(laws.take(fidx), u[fidx])
    i[fidx] = i_free
    i[fixed] = out.x[n_v:]
    return SparseSolution(v, u, i, out)


def _linear_start(
    netlist: Netlist, sysm: _System, start: tuple[FloatArray, FloatArray]
) -> FloatArray:
    a, b = start
    up, un = sysm.unknown[netlist.elem_p], sysm.unknown[netlist.elem_n]
    rows, cols, vals = [], [], []
    rhs = np.zeros(sysm.n_v)
    for ra, ca, s in ((up, up, 1.0), (un, un, 1.0), (up, un, -1.0), (un, up, -1.0)):
        m = (ra >= 0) & (ca >= 0) & sysm.active
        rows.append(ra[m])
        cols.append(ca[m])
        vals.append(s * b[m])
    for nodes, s in ((up, -1.0), (un, 1.0)):
        m = (nodes >= 0) & sysm.active
        np.add.at(rhs, nodes[m], s * a[m])
    g = sysm.g + sps.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=sysm.g.shape
    )
    v = np.zeros(netlist.n_nodes)
    if sysm.n_v:
        mask = sysm.unknown >= 0
        v[mask] = spla.spsolve(g.tocsc(), rhs)[sysm.unknown[mask]]
    return v


def _factorise(jac: sps.csc_matrix, *, dense: bool) -> Callable[[FloatArray], FloatArray]:
    """A solver of ``jac x = rhs``: SuperLU, or a dense LU (the benchmarks' naive baseline)."""
    if dense:
        full = jac.toarray()

        def solve_dense(rhs: FloatArray) -> FloatArray:
            out: FloatArray = np.linalg.solve(full, rhs)
            return out

        return solve_dense
    lu = spla.splu(jac)

    def solve_sparse(rhs: FloatArray) -> FloatArray:
        out: FloatArray = lu.solve(rhs)
        return out

    return solve_sparse
