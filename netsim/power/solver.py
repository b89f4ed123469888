"""The stepping API: compile a network once, solve it every step, warm-started.

    net = compile_network(tables)
    solver = PowerSolver(net)
    res = solver.solve(conductor_idx, position_m, power_w, max_voltage_v=3900.0)
    storage_step = solver.advance(res, dt_s)    # storage SOC integration
    ledger.add(res, dt_s, storage_step)

The active-set loop (:func:`PowerSolver._active_set`) alternates a smooth Newton
solve for fixed element modes with an exact re-selection of the modes
(:mod:`netsim.power.laws`), until no mode changes. Cycling is broken by changing
one element at a time, and reported if it persists. Voltage collapse is
reported with the largest feasible scaling of the traction demand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.power import laws as L
from netsim.power.colocated import merge_colocated, split_colocated
from netsim.power.cores import FastPass, PassResult, SparsePass
from netsim.power.result import PowerResult
from netsim.power.storage import StorageState, StorageStep
from netsim.power.tables import FloatArray, IntArray, NetworkTables
from netsim.power.topology import CompiledNetwork, compile_tables, locate
from netsim.power.zbus import FastCore

__all__ = ["PowerSolver", "TrainLimits", "compile_network"]

MAX_PASSES = 60
#: the fast path keeps a dense impedance matrix: used up to this many nodes
FAST_MAX_NODES = 3000


def compile_network(tables: NetworkTables) -> CompiledNetwork:
    """Compile element tables (once per topology); see :mod:`netsim.power.topology`."""
    return compile_tables(tables)


@dataclass(frozen=True)
class TrainLimits:
    """Per-train voltage limits (scalars broadcast)."""

    max_voltage_v: FloatArray
    min_voltage_v: FloatArray  # full traction power at and above
    zero_power_voltage_v: FloatArray  # no traction power at and below (limitation ramp)


class PowerSolver:
    """Solves one compiled network instant by instant; keeps the warm-start state."""

    def __init__(self, net: CompiledNetwork, *, method: str = "auto") -> None:
        if method not in ("auto", "fast", "sparse", "dense"):
            raise ValueError(f"method must be auto, fast, sparse or dense, not {method!r}")
        self.net = net
        self.storage = StorageState(net.tables.storage)
        self.method = method
        if method == "auto":
            self.method = "fast" if net.n_nodes <= FAST_MAX_NODES else "sparse"
        sub = net.tables.substations
        self._r = np.concatenate(
            (sub.internal_resistance_ohm, net.tables.storage.series_resistance_ohm)
        )
        self._fast = FastCore(net, self._r) if self.method == "fast" else None
        self._src_mode = np.zeros(net.n_sources, np.int64)
        self._tr_mode: IntArray | None = None
        self._tr_u: FloatArray | None = None
        e = np.concatenate((sub.no_load_voltage_v, net.tables.storage.open_circuit_voltage_v))
        self.v_scale = float(np.max(e, initial=1.0))
        self._lim_key: tuple[float, ...] = ()
        self._lim = TrainLimits(np.zeros(0), np.zeros(0), np.zeros(0))
        self._zero = np.zeros(0)
        self._src_comp = net.node_cat_island[net.src_p]
        self._v_fixed: FloatArray | None = None

    @property
    def n_substations(self) -> int:
        return self.net.n_substations

    def solve(
        self,
        conductor: IntArray,
        position_m: FloatArray,
        power_w: FloatArray,
        *,
        max_voltage_v: float | FloatArray,
        min_voltage_v: float | FloatArray = 0.0,
        zero_power_voltage_v: float | FloatArray = 0.0,
        onboard_max_w: float | FloatArray = 0.0,
        warm: bool = True,
    ) -> PowerResult:
        """Solve one instant; trains are given as arrays (conductor index, chainage, power)."""
        conductor = np.asarray(conductor, np.int64)
        n = conductor.size
        power_w = np.asarray(power_w, np.float64).reshape(n)
        lim = self._limits(n, max_voltage_v, min_voltage_v, zero_power_voltage_v)
        if np.ndim(onboard_max_w) == 0 and float(onboard_max_w) == 0.0:
            onboard, line_p = self._zeros(n), power_w
        else:
            onboard = np.minimum(np.maximum(-power_w, 0.0), np.broadcast_to(onboard_max_w, (n,)))
            line_p = power_w + onboard
        loc = locate(self.net, conductor, np.asarray(position_m, np.float64).reshape(n))
        merged = merge_colocated(loc, line_p, lim.max_voltage_v)
        if merged is not None:
            line_p_orig, line_p = line_p, merged[0]
        fed = np.flatnonzero(loc.fed)
        sp = self.storage.source_params(self.net.tables.substations)
        run: FastPass | SparsePass
        if self._fast is not None:
            run = FastPass(self._fast, loc, fed, self._fast.base_voltages(sp))
        else:
            run = SparsePass(
                self.net,
                loc,
                fed,
                dense=self.method == "dense",
                v_fixed=self._v_fixed if warm else None,
            )
        warm_ok = warm and self._tr_mode is not None and self._tr_mode.size == n
        tr_mode = (
            self._tr_mode.copy() if warm_ok and self._tr_mode is not None else np.zeros(n, np.int64)
        )
        tr_mode[~loc.fed] = L.T_UNFED
        tr_mode[loc.fed & (tr_mode == L.T_UNFED)] = L.T_FREE
        if merged is not None:  # followers carry no power: never on a voltage law
            follower = merged[1] != np.arange(n)
            tr_mode[follower & loc.fed] = L.T_FREE
        src_mode = self._src_mode.copy() if warm else np.zeros(self.net.n_sources, np.int64)
        warm_u = self._tr_u[fed] if warm_ok and self._tr_u is not None else None
        tr_island = self.net.node_cat_island[self.net.seg_cat_a[loc.segment[fed]]]
        state = _Instant(
            run,
            sp,
            line_p,
            lim,
            fed=fed,
            v_scale=self.v_scale,
            src_comp=self._src_comp,
            tr_comp=tr_island,
        )
        out = state.active_set(src_mode, tr_mode, warm_u)
        if (out is None or not out[0].outcome.converged) and self._fast is not None:
            # the fast path's formulations can be singular where the full nodal system is not
            # (e.g. a floating catenary island held by trains at their limit): retry sparse
            state = _Instant(
                SparsePass(self.net, loc, fed),
                sp,
                line_p,
                lim,
                fed=fed,
                v_scale=self.v_scale,
                src_comp=self._src_comp,
                tr_comp=tr_island,
            )
            out = state.active_set(np.zeros_like(src_mode), tr_mode, None)
        factor, status, message = 1.0, "ok", ""
        if out is None or not out[0].outcome.converged:
            reason = state.failure
            factor, out = state.max_feasible()
            status = "voltage_collapse" if factor < 1.0 else "not_converged"
            message = _collapse_message(factor, line_p, reason) if factor < 1.0 else reason
        pas, src_mode, tr_mode, iters = out
        self._src_mode, self._tr_mode = src_mode, tr_mode
        self._v_fixed = pas.node_v
        self._tr_u = np.zeros(n)
        self._tr_u[fed] = pas.tr_u
        res = _result(
            self,
            state,
            pas,
            src_mode=src_mode,
            tr_mode=tr_mode,
            iters=iters,
            status=status,
            message=message,
            factor=factor,
            power_w=power_w,
            onboard=onboard,
            loc=loc,
        )
        return res if merged is None else split_colocated(res, line_p_orig, merged[1])

    def _limits(self, n: int, *values: float | FloatArray) -> TrainLimits:
        if all(np.ndim(v) == 0 for v in values):
            key = (n, *(float(v) for v in values))
            if key != self._lim_key:
                self._lim = TrainLimits(*(np.full(n, float(v)) for v in values))
                self._lim_key = key
            return self._lim
        return TrainLimits(
            *(np.broadcast_to(np.asarray(v, np.float64), (n,)).copy() for v in values)
        )

    def _zeros(self, n: int) -> FloatArray:
        if self._zero.size != n:
            self._zero = np.zeros(n)
        return self._zero

    def advance(self, result: PowerResult, dt_s: float) -> StorageStep:
        """Integrate the storage state over ``dt_s`` with this result's currents (SOC, eq. 9)."""
        return self.storage.advance(result, dt_s, n_substations=self.net.n_substations)


def _collapse_message(factor: float, line_p: FloatArray, reason: str) -> str:
    demand = float(line_p[line_p > 0].sum())
    return (
        f"voltage collapse ({reason}): the network cannot deliver the traction demand of "
        f"{demand / 1e6:.3f} MW; at most {factor:.6f} of it ({factor * demand / 1e6:.3f} MW) "
        "is feasible; results are for that scaled demand"
    )


class _Instant:
    """One instant's active-set iteration over a fixed pass function."""

    def __init__(
        self,
        run: FastPass | SparsePass,
        sp: L.SourceParams,
        line_p: FloatArray,
        lim: TrainLimits,
        *,
        fed: IntArray,
        v_scale: float,
        src_comp: IntArray,
        tr_comp: IntArray,
    ) -> None:
        self.run, self.sp, self.p, self.lim = run, sp, line_p, lim
        self.fed, self.v_scale, self.src_comp = fed, v_scale, src_comp
        self.tr_comp = tr_comp
        self.n_islands = int(src_comp.max(initial=-1)) + 1
        self.failure = ""
        self.iterations = 0

    def laws(self, tr_mode: IntArray, scale: float) -> L.Laws:
        p = np.where(self.p > 0.0, self.p * scale, self.p)
        return L.train_laws(
            p,
            tr_mode,
            max_voltage_v=self.lim.max_voltage_v,
            min_voltage_v=self.lim.min_voltage_v,
            zero_power_voltage_v=self.lim.zero_power_voltage_v,
        )

    def active_set(
        self, src_mode: IntArray, tr_mode: IntArray, warm_u: FloatArray | None, scale: float = 1.0
    ) -> tuple[PassResult, IntArray, IntArray, int] | None:
        seen: set[bytes] = set()
        seen_single: set[bytes] = set()
        single = False
        warm_src: FloatArray | None = None
        fed = self.fed
        p = np.where(self.p > 0.0, self.p * scale, self.p)
        for _ in range(MAX_PASSES):
            woken = self._wake_floating(src_mode, tr_mode, p)
            if woken is not None:
                src_mode = woken
            pas = self.run(
                self.sp,
                src_mode,
                self.laws(tr_mode, scale),
                v_scale=self.v_scale,
                warm_u=warm_u,
                warm_src_u=warm_src,
            )
            self.iterations += pas.outcome.iterations
            if not pas.outcome.converged:
                fix = self._recover(pas, src_mode, tr_mode, p)
                if fix is None:
                    self.failure = f"Newton failed: {pas.outcome.reason}"
                    return None
                src_mode, tr_mode = fix
                warm_u = warm_src = None
                continue
            new_src = L.source_modes(self.sp, src_mode, pas.src_u, pas.src_i)
            new_tr = tr_mode.copy()
            new_tr[fed] = L.train_modes(
                p[fed], tr_mode[fed], pas.tr_u, pas.tr_i, self.lim.max_voltage_v[fed]
            )
            if np.array_equal(new_src, src_mode) and np.array_equal(new_tr, tr_mode):
                return pas, src_mode, tr_mode, self.iterations
            key = new_src.tobytes() + new_tr.tobytes()
            if single or key in seen:
                single = True  # a cycle of simultaneous flips: from now on one change per pass
                new_src, new_tr = _one_change(src_mode, new_src, tr_mode, new_tr)
                key = new_src.tobytes() + new_tr.tobytes()
                if key in seen_single:
                    self.failure = "active set cycling between element modes"
                    return None
                seen_single.add(key)
            seen.add(key)
            src_mode, tr_mode = new_src, new_tr
            warm_u, warm_src = pas.tr_u, pas.src_u
        self.failure = f"active set did not settle in {MAX_PASSES} passes"
        return None

    def _recover(
        self, pas: PassResult, src_mode: IntArray, tr_mode: IntArray, p: FloatArray
    ) -> tuple[IntArray, IntArray] | None:
        """After a failed Newton: pick the mode change that removes the cause, if any."""
        fed = self.fed
        reason = pas.outcome.reason
        if reason == "diverged":
            runaway = (tr_mode[fed] == L.T_FREE) & (p[fed] < 0.0)
            if runaway.any():
                new = tr_mode.copy()
                new[fed[runaway]] = L.T_AT_LIMIT
                return src_mode, new
        if reason not in ("singular", "diverged", "stalled", "max_iterations"):
            return None
        floating = self._wake_floating(src_mode, tr_mode, p, force=True)
        if floating is not None:
            return floating, tr_mode
        off = src_mode != L.S_BASE
        if off.any():
            return np.where(off, L.S_BASE, src_mode), tr_mode
        return None

    def _wake_floating(
        self, src_mode: IntArray, tr_mode: IntArray, p: FloatArray, *, force: bool = False
    ) -> IntArray | None:
        """A catenary island whose sources are all off floats (nothing fixes its voltage) unless a
        train pins it at its maximum voltage. With a net demand, the source with the highest
        delivery threshold (no-load voltage; converter: discharge_below_v) is the first to start
        delivering as the voltage falls: switch it on. ``force``: also without net demand."""
        sp, comp = self.sp, self.src_comp
        off = src_mode == L.S_OFF
        conducting = (src_mode == L.S_BASE) | (src_mode == L.S_REG_OUT)
        if conducting.all():
            return None
        if np.bincount(comp[conducting], minlength=self.n_islands).astype(bool)[comp].all():
            return None  # every island keeps a conducting source
        threshold = np.where(sp.converter, sp.v_dis, sp.e_v)
        new = src_mode.copy()
        woke = False
        fed = self.fed
        tr_comp = self.tr_comp
        for c in np.unique(comp[~conducting]):
            members = np.flatnonzero(comp == c)
            if conducting[members].any():
                continue
            in_c = tr_comp == c
            pinned = bool((tr_mode[fed][in_c] == L.T_AT_LIMIT).any())
            free_p = np.where(tr_mode[fed][in_c] == L.T_FREE, p[fed][in_c], 0.0)
            idle = not bool(np.any(free_p != 0.0))  # nothing on the island sets its voltage
            all_off = bool(off[members].all())
            if pinned or not (idle or force or (all_off and float(free_p.sum()) > 0.0)):
                continue
            k = members[np.argmax(threshold[members])]
            new[k] = L.S_REG_OUT if sp.converter[k] else L.S_BASE
            woke = True
        return new if woke else None

    def max_feasible(self) -> tuple[float, tuple[PassResult, IntArray, IntArray, int]]:
        """Bisection on the factor scaling every consuming train's demand."""
        n_src = self.sp.e_v.size
        lo_out = self.active_set(np.zeros(n_src, np.int64), self._free(), None, 0.0)
        if lo_out is None:
            raise_solver(self.failure)
        lo, hi = 0.0, 1.0
        assert lo_out is not None
        best = lo_out
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            out = self.active_set(best[1].copy(), best[2].copy(), best[0].tr_u, mid)
            if out is not None and out[0].outcome.converged:
                lo, best = mid, out
            else:
                hi = mid
            if hi - lo < 1e-7:
                break
        return lo, best

    def _free(self) -> IntArray:
        mode = np.full(self.p.size, L.T_UNFED, np.int64)
        mode[self.fed] = L.T_FREE
        return mode


def raise_solver(message: str) -> None:
    from netsim.errors import SolverError

    raise SolverError(f"power solve failed even without traction demand: {message}")


def _one_change(
    src: IntArray, new_src: IntArray, tr: IntArray, new_tr: IntArray
) -> tuple[IntArray, IntArray]:
    """Apply only the first differing mode change (breaks a cycle of simultaneous flips)."""
    out_src, out_tr = src.copy(), tr.copy()
    d = np.flatnonzero(new_tr != tr)
    if d.size:
        out_tr[d[0]] = new_tr[d[0]]
        return out_src, out_tr
    d = np.flatnonzero(new_src != src)
    out_src[d[0]] = new_src[d[0]]
    return out_src, out_tr


def _result(
    solver: PowerSolver,
    state: _Instant,
    pas: PassResult,
    *,
    src_mode: IntArray,
    tr_mode: IntArray,
    iters: int,
    status: str,
    message: str,
    factor: float,
    power_w: FloatArray,
    onboard: FloatArray,
    loc: object,
) -> PowerResult:
    from netsim.power.topology import Location

    assert isinstance(loc, Location)
    n, fed, net = power_w.size, state.fed, solver.net
    if fed.size == n:
        u, i, cat_v, rail_v, comp = pas.tr_u, pas.tr_i, pas.cat_v, pas.rail_v, loc.component
    else:
        u, i = np.zeros(n), np.zeros(n)
        cat_v, rail_v = np.zeros(n), np.zeros(n)
        u[fed], i[fed], cat_v[fed], rail_v[fed] = pas.tr_u, pas.tr_i, pas.cat_v, pas.rail_v
        comp = np.where(loc.fed, loc.component, -1)
    p = state.p
    p_line = u * i
    requested_line = p if factor == 1.0 else np.where(p > 0.0, p * factor, p)
    curtailed = np.where(p < 0.0, np.maximum(p_line - requested_line, 0.0), 0.0)
    limited = (p > 0.0) & (p_line < requested_line * (1.0 - 1e-12))
    if fed.size != n:
        unfed = ~loc.fed
        curtailed[unfed & (p < 0.0)] = -p[unfed & (p < 0.0)]
        limited |= (p > 0.0) & unfed
    # losses by Tellegen's theorem on the catenary and on the rail network separately
    vf = pas.node_v
    cat_loss = -float(np.dot(vf[net.src_p], pas.src_i)) - float(np.dot(pas.cat_v, pas.tr_i))
    rail_loss = float(np.dot(vf[net.src_n], pas.src_i)) + float(np.dot(pas.rail_v, pas.tr_i))
    return PowerResult(
        converged=status == "ok",
        iterations=iters,
        status=status,
        message=message,
        max_load_factor=factor,
        train_voltage_v=u,
        train_current_a=i,
        train_power_w=p_line,
        train_requested_w=power_w,
        train_curtailed_w=curtailed,
        train_onboard_w=onboard,
        train_limited=limited,
        train_mode=tr_mode,
        train_component=comp,
        train_cat_v=cat_v,
        train_rail_v=rail_v,
        source_voltage_v=pas.src_u,
        source_current_a=-pas.src_i,
        source_power_w=-pas.src_u * pas.src_i,
        source_mode=src_mode,
        node_voltage_v=vf,
        losses_catenary_w=cat_loss,
        losses_rail_w=rail_loss,
    )
