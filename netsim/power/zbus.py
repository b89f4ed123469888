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

from typing import cast

import numpy as np

from netsim.power import kernel
from netsim.power.laws import (
    S_BASE,
    Laws,
    SourceParams,
    concat_laws,
    source_law_arrays,
    source_laws,
)
from netsim.power.newton import NewtonOutcome
from netsim.power.tables import FloatArray, IntArray, f64, i64
from netsim.power.terminal_newton import newton, terminal_laws, terminal_state
from netsim.power.topology import CompiledNetwork, Location
from netsim.power.zbus_data import Elim, FastSolution, FastStep, LazyStep

#: a mode set's impedance matrix and no-train voltages, and the sources' laws a, b in it
ModeNetwork = tuple[tuple[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]

__all__ = ["FastCore", "FastSolution", "PowerTerminals"]

#: ``FastCore.power_terminal_network``: zf, v0, linear law a and b, sources left out, their power
PowerTerminals = tuple[FloatArray, FloatArray, FloatArray, FloatArray, IntArray, FloatArray]


class FastCore:
    """Impedance matrix of the base network, reused for every step of a topology."""

    def __init__(
        self, net: CompiledNetwork, source_r_ohm: FloatArray, *, use_kernel: bool = True
    ) -> None:
        self.use_kernel = use_kernel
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
        for ra, rb, s in (
            (ends_a, ends_a, 1.0),
            (ends_b, ends_b, 1.0),
            (ends_a, ends_b, -1.0),
            (ends_b, ends_a, -1.0),
        ):
            ia, ib = pos[ra], pos[rb]
            m = (ia >= 0) & (ib >= 0)
            np.add.at(g, (ia[m], ib[m]), s * conductance[m])
        zf = np.zeros((net.n_nodes, net.n_nodes))
        if act.size:
            zf[np.ix_(act, act)] = np.linalg.inv(g)
        self._act, self._pos = act, pos
        nb = net.branch_a.size
        self._g_branch = np.zeros((act.size, act.size))
        for ra, rb, sgn in (
            (ends_a[:nb], ends_a[:nb], 1.0),
            (ends_b[:nb], ends_b[:nb], 1.0),
            (ends_a[:nb], ends_b[:nb], -1.0),
            (ends_b[:nb], ends_a[:nb], -1.0),
        ):
            ia, ib = pos[ra], pos[rb]
            m = (ia >= 0) & (ib >= 0)
            np.add.at(self._g_branch, (ia[m], ib[m]), sgn * conductance[:nb][m])
        self._mode_cache: dict[bytes, ModeNetwork | None] = {}
        self._mode_z: dict[bytes, FloatArray | None] = {}
        #: small networks: a fresh impedance matrix per mode set (exact conditioning) is cheap
        self.refactor_modes = act.size <= 800
        self.zf = zf
        #: mode-set matrices kept: about 64 MB of them, at least 64, at most 1024
        self._mode_cache_size = int(np.clip(64e6 / max(zf.nbytes, 1), 64, 1024))
        self.bsrc = zf[:, net.src_p] - zf[:, net.src_n]  # voltages per unit source injection
        self._inj_nodes = np.concatenate((net.src_p, net.src_n))  # (``_injection``)
        self.zss = self.bsrc[net.src_p] - self.bsrc[net.src_n]
        self.r_src = source_r_ohm
        self._v0_key = b""
        self._elim: dict[bytes, Elim | None] = {}
        self._v0 = np.zeros(net.n_nodes)
        self.seg_nodes = np.stack(
            (net.seg_cat_a, net.seg_cat_b, net.seg_rail_a, net.seg_rail_b), axis=1
        )
        self.seg_r_sum = net.seg_cat_r + net.seg_rail_r
        self.seg_rail_share = np.divide(
            net.seg_rail_r,
            self.seg_r_sum,
            out=np.zeros(self.seg_r_sum.size),
            where=self.seg_r_sum > 0.0,
        )

    def base_voltages(self, sp: SourceParams) -> FloatArray:
        """Node voltages of the base network without trains (sources at their Norton law)."""
        key = sp.e_v.tobytes()
        if key != self._v0_key:
            self._v0 = self.bsrc @ (sp.e_v / sp.r_ohm)
            self._v0_key = key
        return self._v0

    def mode_network(
        self, sp: SourceParams, mode: IntArray
    ) -> tuple[FloatArray, FloatArray] | None:
        """Impedance matrix and no-train voltages of the network with every source on its linear
        law in ``mode`` (None if a law is nonlinear or the network floats). Cached: the matrix
        per mode set (it depends on the conductances only), the voltages per mode set and
        source voltages (storage voltages move with SOC every step)."""
        got = self.mode_network_laws(sp, mode)
        return None if got is None else got[0]

    def mode_network_laws(self, sp: SourceParams, mode: IntArray) -> ModeNetwork | None:
        """:meth:`mode_network` and the sources' linear laws ``a + b·u`` in ``mode`` it was
        built from, from one evaluation of the laws."""
        key = mode.tobytes() + sp.e_v.tobytes()
        if key in self._mode_cache:
            return self._mode_cache[key]
        a, b, p = source_law_arrays(sp, mode)
        out: ModeNetwork | None = None
        if not np.count_nonzero(p):
            zf = self._mode_matrix(mode, b)
            if zf is not None:
                out = ((zf, zf @ self._injection(a)), (a, b))
        if len(self._mode_cache) > self._mode_cache_size:
            self._mode_cache.clear()
        self._mode_cache[key] = out
        return out

    def power_terminal_network(
        self, sp: SourceParams, mode: IntArray, law: Laws | None = None
    ) -> PowerTerminals | None:
        """The network of ``mode`` with the sources at a power limit left out (their law is
        not linear: they are solved as constant-power terminals at their busbars) and every
        other source on its linear law: ``(zf, v0, a, b, sources, power)`` with ``a``, ``b``
        the linear laws (0 for the left-out sources), ``sources`` the left-out ones and
        ``power`` their law's power (consumer frame); None if the rest floats. ``law``: the
        sources' laws in ``mode`` if the caller has them."""
        law = source_laws(sp, mode) if law is None else law
        pw = np.flatnonzero(law.p != 0.0)
        lin_a, lin_b = law.a.copy(), law.b.copy()
        lin_a[pw], lin_b[pw] = 0.0, 0.0
        zf = self._mode_matrix(mode, lin_b)
        if zf is None:
            return None
        return zf, zf @ self._injection(lin_a), lin_a, lin_b, pw, law.p[pw]

    def _injection(self, a: FloatArray) -> FloatArray:
        """Node injections of the sources' constant currents ``a`` (consumer frame); with a
        mode impedance matrix (zero outside the fed, non-reference nodes) ``zf @ inj`` are the
        no-train node voltages."""
        # ``np.add.at`` over the positive then the negative nodes, in one pass and the same
        # order (the same sums), at a fraction of its cost
        weights = np.concatenate((-a, a))
        inj = np.bincount(self._inj_nodes, weights=weights, minlength=self.net.n_nodes)
        return cast(FloatArray, inj)  # (float64 with weights)

    def _mode_matrix(self, mode: IntArray, b: FloatArray) -> FloatArray | None:
        """The impedance matrix with the sources' conductances ``b`` (None: it floats)."""
        key = mode.tobytes() + b.tobytes()
        if key in self._mode_z:
            return self._mode_z[key]
        net, pos = self.net, self._pos
        g = self._g_branch.copy()
        ip, in_ = pos[net.src_p], pos[net.src_n]
        for ra, rb, sgn in ((ip, ip, 1.0), (in_, in_, 1.0), (ip, in_, -1.0), (in_, ip, -1.0)):
            m = (ra >= 0) & (rb >= 0)
            np.add.at(g, (ra[m], rb[m]), sgn * b[m])
        zf: FloatArray | None = None
        inv = _inverse(g) if self._act.size else None
        if inv is not None:
            zf = np.zeros_like(self.zf)
            zf[np.ix_(self._act, self._act)] = inv
        if len(self._mode_z) > self._mode_cache_size:
            self._mode_z.clear()
        self._mode_z[key] = zf
        return zf

    def lazy_step(self, loc: Location, v0: FloatArray) -> LazyStep:
        """A per-step cache of prepared trains, one per impedance matrix used in the step."""
        return LazyStep(self, loc, v0)

    def prepare(self, loc: Location, v0: FloatArray, zf: FloatArray | None = None) -> FastStep:
        """Everything about the trains that does not depend on element modes (once per step):
        the trains inserted in ``zf``, ``v0`` (``kernel._prepare``)."""
        zf = self.zf if zf is None else zf
        g = kernel.geometry(self.seg_nodes, self.seg_r_sum, self.seg_rail_share, loc)
        y_t, z, local, u0 = kernel._prepare(zf, v0, g.idx, g.wt, g.seg, g.t, g.r_sum)
        return FastStep(g.idx, g.wt, y_t.T, z, local, g.rail_share, u0, v0, loc)

    def solve(
        self,
        lazy: LazyStep,
        sp: SourceParams,
        src_mode: IntArray,
        tr_laws: Laws,
        *,
        v_scale: float,
        warm_u: FloatArray | None,
        warm_src_u: FloatArray | None = None,
    ) -> FastSolution:
        """Solve one mode set; ``tr_laws`` cover the trains of ``step`` (fed trains)."""
        net = self.net
        comp = np.flatnonzero(src_mode != S_BASE)
        if comp.size and self.refactor_modes:
            mode_net = self.mode_network_laws(sp, src_mode)
            if mode_net is not None:
                return self._solve_mode_network(
                    mode_net,
                    lazy,
                    sp,
                    src_mode=src_mode,
                    tr_laws=tr_laws,
                    v_scale=v_scale,
                    warm_u=warm_u,
                )
            power = self._solve_power_terminals(
                lazy, sp, src_mode, tr_laws=tr_laws, v_scale=v_scale, warm_u=warm_u,
                warm_src_u=warm_src_u,
            )  # fmt: skip
            if power is not None:
                return power
        if not comp.size:
            fast = self._kernel_pass(
                lazy, self.zf, lazy.v0, tr_laws=tr_laws, v_scale=v_scale, warm_u=warm_u
            )
            if fast is not None:
                fast.src_i = (fast.src_u - sp.e_v) / sp.r_ohm
                return fast
        step = lazy.get(self.zf, lazy.v0)
        m_t = step.u0.size
        elim = self._eliminate(sp, src_mode, comp, step.v0) if comp.size else None
        if comp.size and elim is None:
            return self._solve_compensated(
                step,
                sp,
                src_mode=src_mode,
                comp=comp,
                tr_laws=tr_laws,
                v_scale=v_scale,
                warm_u=warm_u,
                warm_src_u=warm_src_u,
            )
        z, u0 = step.z, step.u0
        if elim is not None:
            pc, nc = net.src_p[comp], net.src_n[comp]
            z_ct = step.y[pc] - step.y[nc]
            h = elim.m @ z_ct
            u0 = u0 - z_ct.T @ (elim.alpha + elim.beta * elim.g)
            z = z - z_ct.T @ (elim.beta[:, None] * h)
        x0 = (
            u0.copy()
            if warm_u is None or warm_u.size != m_t
            else np.where(warm_u > 0.0, warm_u, u0)
        )
        x0[tr_laws.fixed] = 0.0
        # the fused pass above ran the lean Newton on this same system and it gave up
        out = newton(z, u0, tr_laws, x0, v_scale, lean=bool(comp.size) or not self.use_kernel)
        if out.i is not None:
            u_t, i_t = np.where(tr_laws.fixed, tr_laws.u_fixed, out.x), out.i
        else:
            u_t, i_t = terminal_state(tr_laws, out.x)
        vf = step.v0 - step.y @ i_t
        src_u = vf[net.src_p] - vf[net.src_n]
        if elim is not None:
            c = elim.alpha + elim.beta * (elim.g - h @ i_t)
            vf -= self.bsrc[:, comp] @ c
            src_u = vf[net.src_p] - vf[net.src_n]
        src_i = (src_u - sp.e_v) / sp.r_ohm
        if elim is not None:
            src_i[comp] += c
        cat_v, rail_v = _potentials(step, vf, i_t)
        return FastSolution(src_u, src_i, u_t, i_t, vf, out, cat_v, rail_v, exact=elim is None)

    def _solve_mode_network(
        self,
        mode_net: ModeNetwork,
        lazy: LazyStep,
        sp: SourceParams,
        *,
        src_mode: IntArray,
        tr_laws: Laws,
        v_scale: float,
        warm_u: FloatArray | None,
    ) -> FastSolution:
        """Sources on linear laws folded into the mode's own impedance matrix."""
        net = self.net
        (zf, v0), (a, b) = mode_net  # (``mode_network_laws``)
        fast = self._kernel_pass(lazy, zf, v0, tr_laws=tr_laws, v_scale=v_scale, warm_u=warm_u)
        if fast is not None:
            fast.src_i = a + b * fast.src_u
            return fast
        st = lazy.get(zf, v0)
        m_t = st.u0.size
        x0 = (
            st.u0.copy()
            if warm_u is None or warm_u.size != m_t
            else np.where(warm_u > 0.0, warm_u, st.u0)
        )
        x0[tr_laws.fixed] = 0.0
        # (the fused pass ran the lean Newton on this same system: it gave up)
        out = newton(st.z, st.u0, tr_laws, x0, v_scale, lean=not self.use_kernel)
        if out.i is not None:
            u_t, i_t = np.where(tr_laws.fixed, tr_laws.u_fixed, out.x), out.i
        else:
            u_t, i_t = terminal_state(tr_laws, out.x)
        vf = v0 - st.y @ i_t
        src_u = vf[net.src_p] - vf[net.src_n]
        src_i = a + b * src_u
        cat_v, rail_v = _potentials(st, vf, i_t)
        return FastSolution(src_u, src_i, u_t, i_t, vf, out, cat_v, rail_v)

    def _solve_power_terminals(
        self,
        lazy: LazyStep,
        sp: SourceParams,
        src_mode: IntArray,
        *,
        tr_laws: Laws,
        v_scale: float,
        warm_u: FloatArray | None,
        warm_src_u: FloatArray | None,
    ) -> FastSolution | None:
        """Sources at a power limit are constant-power elements like trains: leave them out
        of the mode network (linear laws folded in) and solve them as extra terminals at
        their busbars, in the compiled kernel (with the damped Newton where it hands over).
        Exact; None where the rest of the network floats (the compensated formulation then
        solves the pass)."""
        law = source_laws(sp, src_mode)
        terminals_net = self.power_terminal_network(sp, src_mode, law)
        if terminals_net is None:
            return None
        zf, v0, lin_a, lin_b, pw, _ = terminals_net
        net = self.net
        g = _with_terminals(lazy.geometry(), net.src_p[pw], net.src_n[pw])
        m_t = tr_laws.p.size
        terminals = Laws(
            np.zeros(pw.size), np.zeros(pw.size), law.p[pw], law.lam_u[pw], law.lam_f[pw],
            np.zeros(pw.size, bool), np.zeros(pw.size),
        )  # fmt: skip
        laws = concat_laws(tr_laws, terminals)
        warm: FloatArray | None = None
        if warm_u is not None and warm_u.size == m_t:
            start = v0[net.src_p[pw]] - v0[net.src_n[pw]]
            if warm_src_u is not None and warm_src_u.size == sp.e_v.size:
                start = np.where(warm_src_u[pw] > 0.0, warm_src_u[pw], start)
            warm = np.concatenate((warm_u, start))
        res = kernel.run_pass(
            zf, v0, g, laws, tol=1e-12 * v_scale, net=net, warm=warm, enabled=self.use_kernel
        )
        if res is None:  # the same formulation with the damped Newton
            out, (u_t, i_t, vf, src_u, cat_v, rail_v) = _terminal_pass(
                zf, v0, g, laws, net=net, v_scale=v_scale, warm=warm
            )
        else:
            iters, u_t, i_t, vf, src_u, cat_v, rail_v = res
            out = NewtonOutcome(u_t, True, iters, "ok", i_t)
        src_i = lin_a + lin_b * src_u
        src_i[pw] = i_t[m_t:]
        out.x, out.i = out.x[:m_t], (None if out.i is None else out.i[:m_t])
        return FastSolution(src_u, src_i, u_t[:m_t], i_t[:m_t], vf, out, cat_v[:m_t], rail_v[:m_t])

    def _kernel_pass(
        self,
        lazy: LazyStep,
        zf: FloatArray,
        v0: FloatArray,
        *,
        tr_laws: Laws,
        v_scale: float,
        warm_u: FloatArray | None,
    ) -> FastSolution | None:
        """One mode set in the fused kernel (:func:`kernel.run_pass`); None: the damped
        Newton must solve it, or the fused passes are off."""
        res = kernel.run_pass(
            zf, v0, lazy.geometry(), tr_laws, tol=1e-12 * v_scale, net=self.net, warm=warm_u,
            enabled=self.use_kernel,
        )  # fmt: skip
        if res is None:
            return None
        iters, u_t, i_t, vf, src_u, cat_v, rail_v = res
        out = NewtonOutcome(u_t, True, iters, "ok", i_t)
        return FastSolution(src_u, src_u, u_t, i_t, vf, out, cat_v, rail_v)

    def _eliminate(
        self, sp: SourceParams, mode: IntArray, comp: IntArray, v0: FloatArray
    ) -> Elim | None:
        """Linear compensators eliminated exactly (Woodbury); None if nonlinear or floating."""
        key = mode.tobytes() + sp.e_v.tobytes()
        if key in self._elim:
            return self._elim[key]
        sub = sp.take(comp)
        law = source_laws(sub, mode[comp])
        base = source_laws(sub, np.zeros(comp.size, np.int64))
        out: Elim | None = None
        if not np.any(law.p != 0.0):
            alpha, beta = law.a - base.a, law.b - base.b
            zcc = self.zss[np.ix_(comp, comp)]
            a = np.eye(comp.size) + zcc * beta[None, :]
            # singular when the sources' laws leave part of the network floating (a lone
            # source at its current limit: 1 - Zss/R = 0); cond() is blind to a 1 x 1 zero,
            # so compare the smallest singular value with the size of the terms
            sv = np.linalg.svd(a, compute_uv=False)
            if sv[-1] > 1e-10 * max(1.0, float(np.abs(zcc * beta[None, :]).max())):
                m: FloatArray = np.asarray(np.linalg.inv(a), np.float64)
                u0c = v0[self.net.src_p[comp]] - v0[self.net.src_n[comp]]
                out = Elim(alpha, beta, m, m @ (u0c - zcc @ alpha))
        if len(self._elim) > 256:
            self._elim.clear()
        self._elim[key] = out
        return out

    def _solve_compensated(
        self,
        step: FastStep,
        sp: SourceParams,
        *,
        src_mode: IntArray,
        comp: IntArray,
        tr_laws: Laws,
        v_scale: float,
        warm_u: FloatArray | None,
        warm_src_u: FloatArray | None,
    ) -> FastSolution:
        """General case: compensating sources are Newton terminals beside the trains."""
        net = self.net
        m_t = step.u0.size
        y = np.concatenate((step.y, self.bsrc[:, comp]), axis=1)
        pc, nc = net.src_p[comp], net.src_n[comp]
        z = np.concatenate(((y[step.idx] * step.wt[:, :, None]).sum(axis=1), y[pc] - y[nc]))
        z[:m_t, :m_t] += step.local
        u0 = np.concatenate((step.u0, step.v0[pc] - step.v0[nc]))
        laws = terminal_laws(tr_laws, sp, src_mode, comp)
        x0 = u0.copy()
        if warm_u is not None and warm_u.size == m_t:
            x0[:m_t] = np.where(warm_u > 0.0, warm_u, u0[:m_t])
        if warm_src_u is not None:
            x0[m_t:] = np.where(warm_src_u[comp] > 0.0, warm_src_u[comp], x0[m_t:])
        x0[laws.fixed] = 0.0
        out = newton(z, u0, laws, x0, v_scale)
        u, i = terminal_state(laws, out.x)
        vf = step.v0 - y @ i
        src_u = vf[net.src_p] - vf[net.src_n]
        src_i = (src_u - sp.e_v) / sp.r_ohm
        src_i[comp] += i[m_t:]
        u_t, i_t = u[:m_t], i[:m_t]
        cat_v, rail_v = _potentials(step, vf, i_t)
        return FastSolution(src_u, src_i, u_t, i_t, vf, out, cat_v, rail_v, exact=False)


def _terminal_pass(
    zf: FloatArray,
    v0: FloatArray,
    g: kernel.Geometry,
    laws: Laws,
    *,
    net: CompiledNetwork,
    v_scale: float,
    warm: FloatArray | None,
) -> tuple[NewtonOutcome, tuple[FloatArray, ...]]:
    """:func:`kernel.run_pass` where its lean Newton hands over: the same insertion and
    outputs, the terminal Newton with its damped iteration."""
    y_t, z, local, u0 = kernel._prepare(zf, v0, g.idx, g.wt, g.seg, g.t, g.r_sum)
    x0 = u0.copy() if warm is None else np.where(warm > 0.0, warm, u0)
    x0[laws.fixed] = 0.0
    out = newton(z, u0, laws, x0, v_scale)
    if out.i is not None:
        u, i = np.where(laws.fixed, laws.u_fixed, out.x), out.i
    else:
        u, i = terminal_state(laws, out.x)
    src_p, src_n = net.src_p, net.src_n
    vf, src_u, cat_v, rail_v = kernel._outputs(
        v0, y_t, f64(i), local, g.idx, g.wt, g.rail_share, i64(src_p), i64(src_n),
    )  # fmt: skip
    return out, (u, i, vf, src_u, cat_v, rail_v)


def _with_terminals(g: kernel.Geometry, pos: IntArray, neg: IntArray) -> kernel.Geometry:
    """Train geometry plus terminals between node pairs (``pos``, ``neg``): weight 1 at the
    first node of each side, a segment of their own (negative ids, no local terms)."""
    k = pos.size
    idx = np.stack((pos, pos, neg, neg), axis=1)
    wt = np.zeros((k, 4))
    wt[:, 0], wt[:, 2] = 1.0, -1.0
    return kernel.Geometry(
        np.ascontiguousarray(np.concatenate((g.idx, idx))),
        np.ascontiguousarray(np.concatenate((g.wt, wt))),
        np.concatenate((g.seg, -1 - np.arange(k))),
        np.concatenate((g.t, np.zeros(k))),
        np.concatenate((g.r_sum, np.zeros(k))),
        np.concatenate((g.rail_share, np.zeros(k))),
    )


def _potentials(step: FastStep, vf: FloatArray, i_t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Catenary and rail potentials at the trains (``kernel.potentials``)."""
    cat_v, rail_v = kernel.potentials(
        f64(vf), f64(i_t), step.local, step.idx, step.wt, step.rail_share,
    )  # fmt: skip
    return cat_v, rail_v


#: a mode network whose conductance matrix has a condition number (infinity norm) above
#: this floats: some island has no source fixing its voltage
FLOAT_COND = 1e12


def _inverse(g: FloatArray) -> FloatArray | None:
    """``g``'s inverse, or None where it is singular or its condition number (infinity norm,
    from the inverse itself: cheaper than an SVD) exceeds ``FLOAT_COND``."""
    try:
        inv = np.asarray(np.linalg.inv(g), np.float64)
    except np.linalg.LinAlgError:
        return None
    cond = float(np.abs(g).sum(axis=1).max()) * float(np.abs(inv).sum(axis=1).max())
    return inv if np.isfinite(cond) and cond < FLOAT_COND else None
