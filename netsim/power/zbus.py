"""Fast path: Newton on the terminal voltages of the nonlinear elements only.

Per topology, the *base* network (conductors, ties, every source as its Norton
equivalent ``E/R`` in parallel with ``1/R``) is inverted once into the impedance
matrix ``Zf`` between fixed nodes (one reference node per section). Per step the
terminals are the trains plus every source whose mode is not its base mode; a
source off its base law is represented exactly by a *compensating* element
carrying ``i_mode(u) - i_base(u)``.

A train at fraction ``t`` of a segment ``(a, b)`` of resistance ``R`` has
transfer impedances by bilinear interpolation of the end-node entries of ``Zf``
plus the clamped Green's function ``R*min(t,s)*(1-max(t,s))`` between points on
the same segment (catenary and rail each). With ``u = u0 - Z i`` the system is
``F(x) = u - u0 + Z i = 0`` with unknown ``u`` for current-law terminals and
``i`` for voltage-law terminals; ``J = I + Z diag(di/du)`` (dense, terminals x
terminals). Fixed-node voltages follow linearly: ``Vf = V0 - Y i``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from netsim.power.laws import S_BASE, Laws, SourceParams, law_current, source_laws
from netsim.power.newton import NewtonOutcome, damped_newton
from netsim.power.tables import BoolArray, FloatArray, IntArray
from netsim.power.topology import CompiledNetwork, Location

__all__ = ["FastCore", "FastSolution"]


@dataclass
class FastSolution:
    src_u: FloatArray
    src_i: FloatArray
    tr_u: FloatArray  # fed trains only, in the order given
    tr_i: FloatArray
    vf: FloatArray  # fixed-node voltages
    outcome: NewtonOutcome
    cat_v: FloatArray  # catenary / rail potential at each fed train
    rail_v: FloatArray


class FastCore:
    """Impedance matrix of the base network, reused for every step of a topology."""

    def __init__(self, net: CompiledNetwork, source_r_ohm: FloatArray) -> None:
        self.net = net
        fed = net.component_fed[net.node_component]
        ref = np.zeros(net.n_nodes, bool)
        ref[net.component_ref[net.component_fed]] = True
        act = np.flatnonzero(fed & ~ref)
        pos = np.full(net.n_nodes, -1, np.int64)
        pos[act] = np.arange(act.size)
        g = np.zeros((act.size, act.size))
        conductance = np.concatenate((1.0 / net.branch_r, 1.0 / source_r_ohm))
        ends_a = np.concatenate((net.branch_a, net.src_p))
        ends_b = np.concatenate((net.branch_b, net.src_n))
        for ra, rb, s in ((ends_a, ends_a, 1.0), (ends_b, ends_b, 1.0), (ends_a, ends_b, -1.0),
                          (ends_b, ends_a, -1.0)):  # fmt: skip
            ia, ib = pos[ra], pos[rb]
            m = (ia >= 0) & (ib >= 0)
            np.add.at(g, (ia[m], ib[m]), s * conductance[m])
        zf = np.zeros((net.n_nodes, net.n_nodes))
        if act.size:
            zf[np.ix_(act, act)] = np.linalg.inv(g)
        self.zf = zf
        self.bsrc = zf[:, net.src_p] - zf[:, net.src_n]  # voltages per unit source injection
        self.zss = self.bsrc[net.src_p] - self.bsrc[net.src_n]
        self.r_src = source_r_ohm

    def solve(
        self,
        sp: SourceParams,
        src_mode: IntArray,
        tr_laws: Laws,
        loc: Location,
        *,
        v_scale: float,
        warm_u: FloatArray | None,
    ) -> FastSolution:
        """Solve one mode set; ``tr_laws`` and ``loc`` cover fed trains only."""
        net = self.net
        v0 = self.bsrc @ (sp.e_v / sp.r_ohm)
        seg, t = loc.segment, loc.fraction
        idx = np.stack((net.seg_cat_a[seg], net.seg_cat_b[seg], net.seg_rail_a[seg],
                        net.seg_rail_b[seg]), axis=1)  # fmt: skip
        wt = np.stack((1.0 - t, t, t - 1.0, -t), axis=1)
        m_t = seg.size
        comp = np.flatnonzero(src_mode != S_BASE)
        y_t = (self.zf[:, idx.ravel()].reshape(net.n_nodes, m_t, 4) * wt).sum(axis=2)
        y = np.concatenate((y_t, self.bsrc[:, comp]), axis=1)
        rows = np.concatenate(((y[idx] * wt[:, :, None]).sum(axis=1),
                               y[net.src_p[comp]] - y[net.src_n[comp]]))  # fmt: skip
        z = rows
        z[:m_t, :m_t] += self._local(seg, t)
        u0 = np.concatenate(((v0[idx] * wt).sum(axis=1), v0[net.src_p[comp]] - v0[net.src_n[comp]]))
        laws = _terminal_laws(tr_laws, sp, src_mode, comp)
        x0 = u0.copy()
        if warm_u is not None and warm_u.size == m_t:
            x0[:m_t] = np.where(warm_u > 0.0, warm_u, u0[:m_t])
        x0[laws.fixed] = 0.0
        out = _newton(z, u0, laws, x0, v_scale)
        u, i = _terminal_state(laws, out.x)
        vf = v0 - y @ i
        src_u = vf[net.src_p] - vf[net.src_n]
        base = source_laws(sp, np.zeros(src_mode.size, np.int64))
        src_i = base.a + base.b * src_u
        src_i[comp] += i[m_t:]
        local_c = self._local_one(seg, t, net.seg_cat_r)
        local_r = self._local_one(seg, t, net.seg_rail_r)
        cat_v = (vf[idx[:, :2]] * wt[:, :2]).sum(axis=1) - local_c @ i[:m_t]
        rail_v = -(vf[idx[:, 2:]] * wt[:, 2:]).sum(axis=1) + local_r @ i[:m_t]
        return FastSolution(src_u, src_i, u[:m_t], i[:m_t], vf, out, cat_v, rail_v)

    def _local_one(self, seg: IntArray, t: FloatArray, r: FloatArray) -> FloatArray:
        same = seg[:, None] == seg[None, :]
        lo = np.minimum.outer(t, t)
        hi = np.maximum.outer(t, t)
        out: FloatArray = np.where(same, r[seg][:, None] * lo * (1.0 - hi), 0.0)
        return out

    def _local(self, seg: IntArray, t: FloatArray) -> FloatArray:
        return self._local_one(seg, t, self.net.seg_cat_r) + self._local_one(
            seg, t, self.net.seg_rail_r
        )


def _terminal_laws(tr: Laws, sp: SourceParams, mode: IntArray, comp: IntArray) -> Laws:
    """Trains' laws, then compensating laws (mode minus base) of sources off their base mode."""
    sub = SourceParams(*(getattr(sp, f)[comp] for f in sp.__dataclass_fields__))
    law = source_laws(sub, mode[comp])
    base = source_laws(sub, np.zeros(comp.size, np.int64))
    z = np.zeros(comp.size)
    return Laws(
        np.concatenate((tr.a, law.a - base.a)),
        np.concatenate((tr.b, law.b - base.b)),
        np.concatenate((tr.p, law.p)),
        np.concatenate((tr.u0, z)),
        np.concatenate((tr.u1, z)),
        np.concatenate((tr.fixed, np.zeros(comp.size, bool))),
        np.concatenate((tr.u_fixed, z)),
    )


def _terminal_state(laws: Laws, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    u = np.where(laws.fixed, laws.u_fixed, x)
    i_law, _, _ = law_current(laws, np.where(laws.fixed, 1.0, u))
    return u, np.where(laws.fixed, x, i_law)


def _newton(
    z: FloatArray, u0: FloatArray, laws: Laws, x0: FloatArray, v_scale: float
) -> NewtonOutcome:
    free = ~laws.fixed
    cp = free & (np.abs(laws.p) > 0.0)
    eye = np.diag(free.astype(np.float64))

    def evaluate(
        x: FloatArray,
    ) -> tuple[FloatArray, Callable[[FloatArray], FloatArray], FloatArray]:
        u = np.where(laws.fixed, laws.u_fixed, x)
        i_law, di, _ = law_current(laws, np.where(laws.fixed, 1.0, u))
        i = np.where(laws.fixed, x, i_law)
        f = u - u0 + z @ i
        jac = z * np.where(laws.fixed, 1.0, di) + eye

        def solve(rhs: FloatArray) -> FloatArray:
            out: FloatArray = np.linalg.solve(jac, rhs)
            return out

        return f, solve, u[cp]

    def voltages(dx: FloatArray) -> FloatArray:
        return dx[cp]

    return damped_newton(evaluate, voltages, x0, v_scale=v_scale, tol=1e-12 * v_scale)


def fed_mask(loc: Location) -> BoolArray:
    return loc.fed
