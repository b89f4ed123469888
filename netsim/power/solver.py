"""The stepping API: compile a network once, solve it every step, warm-started.

    net = compile_network(tables)
    solver = PowerSolver(net)
    res = solver.solve(conductor_idx, position_m, power_w, max_voltage_v=3900.0)
    storage_step = solver.advance(res, dt_s)    # storage SOC integration
    ledger.add(res, dt_s, storage_step)

The active-set loop (:class:`netsim.power.activeset.ActiveSet`) alternates a smooth Newton
solve for fixed element modes with an exact re-selection of the modes
(:mod:`netsim.power.laws`), until no mode changes. Cycling is broken by changing
one element at a time, and reported if it persists. Voltage collapse is
reported with the largest feasible scaling of the traction demand.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from netsim.errors import SolverError
from netsim.power import laws as L
from netsim.power.activeset import ActiveSet, TrainLimits
from netsim.power.colocated import merge_colocated, split_colocated
from netsim.power.cores import FastPass, PassResult, SparsePass
from netsim.power.limitation import Limitation
from netsim.power.mode_search import search_modes
from netsim.power.result import PowerResult
from netsim.power.steady import steady_inputs, steady_solve
from netsim.power.steady_call import SteadyCalls
from netsim.power.steady_search import probe as steady_probe
from netsim.power.steady_search import search as steady_search
from netsim.power.storage import StorageState, StorageStep
from netsim.power.tables import FloatArray, IntArray, NetworkTables
from netsim.power.topology import CompiledNetwork, Location, compile_tables, locate
from netsim.power.verify import VERIFY_TOL, residual
from netsim.power.zbus import FastCore

__all__ = ["PowerSolver", "TrainLimits", "compile_network"]

#: the fast path keeps a dense impedance matrix: used up to this many nodes
FAST_MAX_NODES = 3000


def compile_network(tables: NetworkTables) -> CompiledNetwork:
    """Compile element tables (once per topology); see :mod:`netsim.power.topology`."""
    return compile_tables(tables)


class PowerSolver:
    """Solves one compiled network instant by instant; keeps the warm-start state."""

    def __init__(
        self, net: CompiledNetwork, *, method: str = "auto", use_kernel: bool = True
    ) -> None:
        """``method``: auto, fast, sparse or dense; ``use_kernel``: the compiled steady step
        and fused passes where their preconditions hold (False: the general path's
        active set over the same compiled pieces, pass by pass)."""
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
        self.use_kernel = use_kernel
        fast = self.method == "fast"
        self._fast = FastCore(net, self._r, use_kernel=use_kernel) if fast else None
        self._src_mode = self.storage.source_params(net.tables.substations).initial_modes()
        self._tr_mode: IntArray | None = None
        self._tr_u: FloatArray | None = None
        self._tr_keys: IntArray | None = None  # whose warm start _tr_mode/_tr_u hold
        e = np.concatenate((sub.no_load_voltage_v, net.tables.storage.open_circuit_voltage_v))
        self.v_scale = float(np.max(e, initial=1.0))
        self._lim_key: tuple[float, ...] = ()
        self._lim_arr: FloatArray | None = None  # the per-train limits array of self._lim
        self._lim = TrainLimits(np.zeros(0), Limitation.none(0))
        self._zero = np.zeros(0)
        self._src_comp = net.node_cat_island[net.src_p]
        self._v_fixed: FloatArray | None = None
        self._collapsed = False  # the last solve's status was voltage_collapse
        self._steady_net = steady_inputs(self) if self._fast is not None else ()
        # the source mode sets' formulations (steady_modes.mode_set), for these parameters
        self._steady_modes: tuple[Any, bytes, dict[bytes, Any]] | None = None
        #: the steady kernel's pass prepared for a compiled step outside the solver (the
        #: engine's fused steady step), and kept while it holds (steady_call.py)
        self.steady_calls = SteadyCalls(self)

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
        limitation: Limitation | None = None,
        onboard_max_w: float | FloatArray = 0.0,
        warm: bool = True,
        keys: IntArray | None = None,
    ) -> PowerResult:
        """Solve one instant; trains are given as arrays (conductor index, chainage, power).

        The low-voltage limitation of consuming trains is ``limitation`` (one table per
        train) if given, else the linear ramp from ``zero_power_voltage_v`` (no power) to
        ``min_voltage_v`` (full power); both 0: no limitation.

        ``keys`` (one stable integer per train, e.g. the engine's slot of a train id) tie
        the warm start to the trains, not to their index in today's arrays: when trains
        enter, leave or change order, each train keeps its own last voltage and mode and
        a new one starts cold. Without keys the warm start follows the array index.
        """
        conductor = np.asarray(conductor, np.int64)
        n = conductor.size
        if keys is not None:
            self._follow_keys(np.asarray(keys, np.int64))
        power_w = np.asarray(power_w, np.float64).reshape(n)
        lim = self._limits(n, max_voltage_v, min_voltage_v, zero_power_voltage_v, limitation)
        if (isinstance(onboard_max_w, float | int) or np.ndim(onboard_max_w) == 0) and float(
            onboard_max_w
        ) == 0.0:
            onboard, line_p = self._zeros(n), power_w
        else:
            onboard = np.minimum(np.maximum(-power_w, 0.0), np.broadcast_to(onboard_max_w, (n,)))
            line_p = power_w + onboard
        if warm and self._fast is not None and self.use_kernel:
            res = steady_solve(
                self, conductor, position_m, power_w, line_p=line_p, onboard=onboard, lim=lim
            )
            if res is not None:
                return res  # finite: the kernel checked demand and answer (steady.py)
        _check_demand(power_w, position_m)
        loc = locate(self.net, conductor, np.asarray(position_m, np.float64).reshape(n))
        merged = merge_colocated(self.net, loc, line_p, lim.max_voltage_v)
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
        src_mode = self._src_mode.copy() if warm else sp.initial_modes()
        warm_u = self._tr_u[fed] if warm_ok and self._tr_u is not None else None
        tr_island = self.net.node_cat_island[self.net.seg_cat_a[loc.segment[fed]]]

        def active_set(on: FastPass | SparsePass) -> ActiveSet:
            return ActiveSet(
                on, sp, line_p, lim, fed=fed, v_scale=self.v_scale, src_comp=self._src_comp,
                tr_comp=tr_island,
            )  # fmt: skip

        probe = search = None
        if self._fast is not None and self.use_kernel and merged is None and fed.size == n:
            pos = np.asarray(position_m, np.float64)
            probe = partial(steady_probe, self, conductor, pos, line_p, lim)
            search = partial(steady_search, self, conductor, pos, line_p, lim)
        state = active_set(run)
        state.fast_probe = probe
        if state.single_branch:
            state.fast_search = search
        out: Outcome | None = None
        searched: tuple[float, Outcome] | None = None
        if self._collapsed and probe is not None and state.single_branch:
            # the last solve collapsed, and a collapse lasts: search first, not after a Newton
            # at the full demand that would find no root (half a collapsing solve's cost)
            searched = _persisting_collapse(self.net, loc, state)
            if searched is None:  # not shown infeasible: solved as any step, from a clean slate
                state = active_set(run)
                state.fast_probe, state.fast_search = probe, search
        if searched is None:
            out = state.active_set(src_mode, tr_mode, warm_u)
            if self._fast is not None and not _verified(self.net, loc, state, out):
                if out is None and state.failure in _NO_ROOT:
                    # Newton found no root at the full demand: a collapse candidate. Its
                    # load-factor search runs on the fast path (the same equations, a fraction
                    # of the cost); an answer the full netlist does not confirm goes to the
                    # sparse path
                    searched = _fast_search(self.net, loc, state)
                if searched is None:
                    # the fast path's formulations can be singular where the full nodal system
                    # is not (e.g. a floating catenary island held by trains at their limit)
                    state = active_set(SparsePass(self.net, loc, fed))
                    out = state.active_set(sp.initial_modes(), tr_mode, None)
        if (
            out is not None
            and (_on_delivery_limit(out) or _on_table_floor(state, out))
            and _verified(self.net, loc, state, out)
        ):
            out = _operated_branch(self.net, loc, state, out)
        factor, status, message = 1.0, "ok", ""
        if out is None or not out[0].outcome.converged:
            reason = state.failure or "not converged"
            factor, out = searched if searched is not None else state.max_feasible()
            # the bisection's failures depend on its warm starts: continue from the best
            # feasible state towards the full demand (a cold Newton can stall or cycle where a
            # warm one converges, e.g. onto a current-limited source's low-voltage root)
            reached, full = (
                (factor, None) if state.single_branch else state.continued((factor, out))
            )
            if full is not None and reached > factor:
                factor, out = reached, full
                reason = "" if reached >= 1.0 and _verified(self.net, loc, state, out) else reason
            if reason and not state.single_branch:
                # before reporting a collapse: try the sources' pieces directly (diodes alone
                # have none the active set has not tried: conducting, or off)
                found = search_modes(
                    state,
                    out[1],
                    state.free_modes(),
                    lambda o: _verified(self.net, loc, state, o, always=True),
                )
                if found is not None:
                    factor, out, reason = 1.0, found, ""
            if reason:
                status = "voltage_collapse" if factor < 1.0 else "not_converged"
                message = _collapse_message(factor, line_p, reason) if factor < 1.0 else reason
        pas, src_mode, tr_mode, iters = out
        self._collapsed = status == "voltage_collapse"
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
        return _finite(res if merged is None else split_colocated(res, line_p_orig, merged[1]))

    def _follow_keys(self, keys: IntArray) -> None:
        """Re-order the trains' warm start to ``keys``; new trains get none of another's."""
        old = self._tr_keys
        if old is not None and old.size == keys.size and old.tobytes() == keys.tobytes():
            return
        self._tr_keys = keys.copy()
        if old is None or old.size == 0 or keys.size == 0:
            self._tr_mode = self._tr_u = None
            return
        if self._tr_mode is None or self._tr_u is None:
            return
        order = np.argsort(old, kind="stable")
        pos = np.minimum(np.searchsorted(old[order], keys), old.size - 1)
        src = order[pos]
        hit = old[src] == keys
        mode = np.full(keys.size, L.T_FREE, np.int64)
        u = np.full(keys.size, self.v_scale)
        mode[hit] = self._tr_mode[src[hit]]
        u[hit] = self._tr_u[src[hit]]
        # a train in a new position of the arrays is cold where it has no history
        self._tr_mode, self._tr_u = mode, u

    def _limits(
        self,
        n: int,
        max_v: float | FloatArray,
        min_v: float | FloatArray,
        zero_v: float | FloatArray,
        table: Limitation | None,
    ) -> TrainLimits:
        """The trains' limits, reused while the same scalars (or the same table) come in."""
        if type(max_v) is float and type(min_v) is float and type(zero_v) is float:
            # the stepping loop's common case, checked first: Python floats are immutable
            key: tuple[Any, ...] = (n, max_v, min_v, zero_v, id(table))
            if key == self._lim_key and (table is None or table is self._lim.limitation):
                return self._lim
        if type(max_v) is np.ndarray and table is not None:
            # the engine's case: per-train limits and tables, the same objects while the same
            # trains run (an array of limits is taken as unchanged while the same object is
            # passed: pass a new array to change them)
            if self._lim_arr is max_v and table is self._lim.limitation and n == table.size:
                return self._lim
            self._lim = _train_limits(n, max_v, min_v, zero_v, table)
            self._lim_arr, self._lim_key = max_v, ()
            return self._lim
        values = (max_v, min_v, zero_v)
        if all(isinstance(v, float | int) for v in values) or all(np.ndim(v) == 0 for v in values):
            key = (n, *(float(v) for v in values), id(table))
            if key != self._lim_key or (table is not None and table is not self._lim.limitation):
                self._lim = _train_limits(n, max_v, min_v, zero_v, table)
                self._lim_key = key
            return self._lim
        return _train_limits(n, max_v, min_v, zero_v, table)

    def _zeros(self, n: int) -> FloatArray:
        if self._zero.size != n:
            self._zero = np.zeros(n)
        return self._zero

    def advance(self, result: PowerResult, dt_s: float) -> StorageStep:
        """Integrate the storage state over ``dt_s`` with this result's currents (SOC, eq. 9)."""
        return self.advance_sources(result.source_voltage_v, result.source_current_a, dt_s)

    def advance_sources(
        self, voltage_v: FloatArray, current_a: FloatArray, dt_s: float
    ) -> StorageStep:
        """:meth:`advance` from a solve's source voltages and currents (``source_voltage_v``,
        ``source_current_a``), where no result was made of it."""
        n = self.net.n_substations
        return self.storage.advance(voltage_v, current_a, dt_s, n_substations=n)


def _check_demand(power_w: FloatArray, position_m: FloatArray) -> None:
    """NaN or infinite demands and positions have no load flow: say which train, before the
    linear algebra fails on them (two reductions per solve)."""
    for name, values in (("power_w", power_w), ("position_m", np.asarray(position_m))):
        if not np.isfinite(values).all():
            k = int(np.flatnonzero(~np.isfinite(values.reshape(-1)))[0])
            raise SolverError(
                f"train {k}: {name} is {float(values.reshape(-1)[k])}; "
                "the solver needs finite demands and positions"
            )


def _finite(res: PowerResult) -> PowerResult:
    """A result with a NaN or an infinity is a solver bug, never an answer: raise instead of
    returning it (one check per solve, on what callers read)."""
    if (
        np.isfinite(res.train_voltage_v).all()
        and np.isfinite(res.train_current_a).all()
        and np.isfinite(res.source_voltage_v).all()
        and np.isfinite(res.source_current_a).all()
        and np.isfinite(res.losses_catenary_w + res.losses_rail_w)
    ):
        return res
    raise SolverError(
        f"the solver produced a non-finite result (status {res.status!r}, "
        f"{res.iterations} iterations): a netsim bug, please report it with the input"
    )


def _train_limits(
    n: int,
    max_v: float | FloatArray,
    min_v: float | FloatArray,
    zero_v: float | FloatArray,
    table: Limitation | None,
) -> TrainLimits:
    if table is not None and table.size != n:
        raise ValueError(f"limitation has {table.size} tables for {n} trains")
    try:
        lim = table if table is not None else Limitation.ramp(n, zero_v, min_v)
    except ValueError as exc:
        raise ValueError(f"train limits: {exc}") from None
    vmax = np.array(np.broadcast_to(np.asarray(max_v, np.float64), (n,)))
    return TrainLimits(vmax, lim)


#: the fast path's failures that mean "no root from here" (not a singular formulation)
_NO_ROOT = ("Newton failed: max_iterations", "Newton failed: stalled", "Newton failed: collapse")


def _fast_search(
    net: CompiledNetwork, loc: Location, state: ActiveSet
) -> tuple[float, Outcome] | None:
    """The largest feasible load factor on the fast path, if the full netlist confirms its
    answer (else None: the caller searches on the sparse path)."""
    try:
        factor, out = state.max_feasible()
    except SolverError:
        return None
    return (factor, out) if _verified(net, loc, state, out) else None


#: the reason of a collapse found by the search alone (``_persisting_collapse``)
PERSISTING = "no solution at the full demand: the load factor peaks below it, as in the last step"


def _persisting_collapse(
    net: CompiledNetwork, loc: Location, state: ActiveSet
) -> tuple[float, Outcome] | None:
    """The collapse of a step after a collapsed one, from the load-factor search alone: its
    answer where the search showed the full demand infeasible (a failed probe below it, or
    the branch's fold below it: on a single branch, ``ActiveSet.single_branch``, the fold is
    the largest feasible factor), else None (the full demand may be feasible now: the caller
    solves it first, as for any step)."""
    got = _fast_search(net, loc, state)
    if got is None or not state.below_full:
        return None
    state.failure = PERSISTING
    return got


def _verified(
    net: CompiledNetwork,
    loc: Location,
    state: ActiveSet,
    out: tuple[PassResult, IntArray, IntArray, int] | None,
    *,
    always: bool = False,
) -> bool:
    """A converged answer that satisfies KCL and every element law on the full netlist. Checked
    where a source is on a limit piece (the fast path's compensated formulations) or
    ``always``; elsewhere the fast path's answer is exact by construction."""
    if out is None or not out[0].outcome.converged:
        return False
    pas, src_mode, tr_mode, _ = out
    if not always and (pas.exact or not L.on_limit(src_mode)):
        return True
    err = residual(
        net, loc, state.fed, state.sp, pas, src_mode=src_mode, tr_laws=state.laws(tr_mode, 1.0)
    )
    return err < VERIFY_TOL


Outcome = tuple[PassResult, IntArray, IntArray, int]


def _on_delivery_limit(out: Outcome | None) -> bool:
    return out is not None and L.on_delivery_limit(out[1])


def _on_table_floor(state: ActiveSet, out: Outcome) -> bool:
    """A consuming train below the first point of a limitation table that keeps power there
    (a constant-power floor): a second, low-voltage operating point can exist."""
    lim, fed = state.lim.limitation, state.fed
    floor = lim.fraction[fed, 0] > 0.0
    if not floor.any():
        return False
    below = out[0].tr_u < lim.voltage_v[fed, 0]
    return bool(np.any(floor & below & (state.p[fed] > 0.0)))


def _operated_branch(
    net: CompiledNetwork, loc: Location, state: ActiveSet, out: Outcome
) -> Outcome:
    """With a source at its delivery limit, or a train on the floor of its limitation table,
    constant-power trains can have two valid operating points; the operated one is the branch
    reached by continuation from zero demand. Keep the continuation's answer where it reaches
    the full demand with no lower train voltage."""
    reached, alt = state.continued()
    if reached < 1.0 or alt is None or not _verified(net, loc, state, alt):
        return out
    low = float(np.min(out[0].tr_u, initial=np.inf))
    return alt if float(np.min(alt[0].tr_u, initial=np.inf)) >= low - 1e-9 * state.v_scale else out


def _collapse_message(factor: float, line_p: FloatArray, reason: str) -> str:
    demand = float(line_p[line_p > 0].sum())
    return (
        f"voltage collapse ({reason}): the network cannot deliver the traction demand of "
        f"{demand / 1e6:.3f} MW; at most {factor:.6f} of it ({factor * demand / 1e6:.3f} MW) "
        "is feasible; results are for that scaled demand"
    )


def _result(
    solver: PowerSolver,
    state: ActiveSet,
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
