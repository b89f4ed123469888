"""The steady stepping case of the fast path as one compiled step (numba).

Most steps of a run change no element mode: the trains moved a little, their powers changed
a little, and the first active-set pass from the previous step's modes already satisfies
every mode rule. :func:`steady_solve` runs exactly that first pass in one kernel — locate the
trains, check that no two regenerating trains coincide and that every section keeps a
conducting source (or, where none does, that the general path would not wake one: the
compensated formulation), insert the trains (and sources as terminals at their busbars:
those at a power limit, or those compensated) and run the lean Newton
(:mod:`netsim.power.kernel`), re-check the train modes and the source modes, and fill the
result arrays (``solver._result``). The rules are the general path's own, compiled
(:mod:`netsim.power.rules`).

Whenever any of these finds something the general path would act on (a mode change, an unfed
or co-located train, a Newton hand-over, a non-finite value), it returns None and the caller
runs the general path from the same state, whose first pass is this same computation: so the
result never depends on whether the steady kernel ran. A non-finite demand or position, or a
non-finite value among the train and source voltages, currents and losses, sends the step to
the general path too, which reports it (``solver._check_demand``, ``solver._finite``): a
result of this kernel is finite and needs no second check.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from netsim.jit import njit
from netsim.power import kernel
from netsim.power import laws as L
from netsim.power import rules as R
from netsim.power.cores import PassResult
from netsim.power.newton import NewtonOutcome
from netsim.power.result import PowerResult
from netsim.power.steady_modes import NONE, ModeSet, mode_set
from netsim.power.tables import FloatArray, IntArray, f64, i64
from netsim.power.topology import locate
from netsim.power.verify import VERIFY_TOL, residual

if TYPE_CHECKING:
    from netsim.power.solver import PowerSolver

__all__ = ["LINE_P", "STEP_ARGS", "load_kernels", "steady_inputs", "steady_solve"]

#: active-set passes tried here before handing over to the general path
MAX_PASSES = 16


def steady_inputs(solver: PowerSolver) -> tuple[Any, ...]:
    """The network arrays the steady kernel reads (once per solver), contiguous int64/float64:
    ``rules.locate``'s (0-8), then the segments' far catenary nodes, their network nodes,
    resistances and rail shares (9-12), the sources' nodes and sections (13-15) and the
    nodes' catenary islands (16)."""
    net, core = solver.net, solver._fast
    assert core is not None
    return (
        *net.locate_arrays,
        i64(net.seg_cat_b),
        i64(core.seg_nodes),
        f64(core.seg_r_sum),
        f64(core.seg_rail_share),
        i64(net.src_p),
        i64(net.src_n),
        i64(solver._src_comp),
        i64(net.node_cat_island),
    )


@njit(cache=True)
def _step(  # noqa: PLR0917 (numba: positional)
    net: Any,
    src: Any,
    cond: Any,
    pos: Any,
    line_p: Any,
    lim: Any,
    prev_mode: Any,
    src_mode: Any,
    warm: Any,
    zf: Any,
    v0: Any,
    law_a: Any,
    law_b: Any,
    term: Any,
    floating: bool,
    tol: float,
    seen: Any,
    simple: bool,
) -> Any:
    """Locate, check, active-set passes over train modes for fixed source modes.

    Status 0: solved here; 6: the sources' modes need re-selection at (src_u, src_i) (the
    caller does it and resumes with them); otherwise: the general path must solve the step.
    ``seen`` (int64 ``[n_seen, src_mode..., tr_mode...]`` rows, row 0 holds n_seen) is the
    general path's record of mode sets tried (``ActiveSet.active_set``), kept across resumes.
    ``term`` = (sources, p, a, b, source voltages): sources solved as terminals at their
    busbars after the trains, their laws ``a + b·u + p/u`` (``a``, ``b`` size 0: constant
    power), and the last pass's source voltages to start them from (size 0: from ``v0``, as
    the general path's first pass). They are either the sources at a power limit, left out
    of ``zf``, ``v0`` and the law (``FastCore._solve_power_terminals``), or, where a section
    has no conducting source, every source off its base mode, compensated on the base
    network (``FastCore._solve_compensated``; ``floating``): a pass where the general path
    would wake a source (``rules.wake_floating``) is then the general path's.
    """
    if not (np.isfinite(np.sum(line_p)) and np.isfinite(np.sum(pos))):
        # a NaN or an infinity in the demand: the general path says which train
        return _fail(8)
    tsrc = term[0]
    ins = _insert(net, cond, pos, line_p, src_mode, zf, v0, net[13][tsrc], net[14][tsrc], floating)
    if ins[0] != 0:
        return _fail(ins[0])
    return _settle(
        net, src, line_p, lim, prev_mode, src_mode, warm, v0, law_a, law_b, term, floating, tol,
        seen, simple, ins,
    )  # fmt: skip


@njit(cache=True)
def _settle(  # noqa: PLR0917 (numba: positional)
    net: Any,
    src: Any,
    line_p: Any,
    lim: Any,
    prev_mode: Any,
    src_mode: Any,
    warm: Any,
    v0: Any,
    law_a: Any,
    law_b: Any,
    term: Any,
    floating: bool,
    tol: float,
    seen: Any,
    simple: bool,
    inserted: Any,
) -> Any:
    """:func:`_step` after the trains are inserted (``inserted``, :func:`_insert`'s answer):
    the passes over train modes from ``prev_mode`` and ``warm`` for the demand ``line_p``."""
    tsrc, term_p, term_a, term_b, src_warm = term
    src_p, src_n, src_comp = net[13], net[14], net[15]
    _, comp, tr_isl, idx, wt, rail_share, y_t, z, local, u0 = inserted
    e_v, r_ohm = src[0], src[1]
    n_islands = src_comp.max() + 1 if src_comp.size else 0
    m = line_p.size
    nt = m + tsrc.size
    a_all, b_all = np.zeros(nt if term_a.size else 0), np.zeros(nt if term_a.size else 0)
    for j in range(term_a.size):
        a_all[m + j], b_all[m + j] = term_a[j], term_b[j]
    # the trains' limits, then the terminals' (no voltage law, a trivial table)
    vmax, tab_u, tab_f = _with_terminal_limits(lim, tsrc.size)
    start = np.empty(nt)
    for j in range(tsrc.size):
        s = tsrc[j]
        start[m + j] = u0[m + j] if src_warm.size == 0 or not src_warm[s] > 0.0 else src_warm[s]
    mode = prev_mode.copy()
    for k in range(m):
        if mode[k] == L.T_UNFED:
            mode[k] = L.T_FREE
        start[k] = warm[k]
    p = np.empty(nt)
    fixed = np.zeros(nt, np.bool_)
    for j in range(tsrc.size):
        p[m + j] = term_p[j]
    iters = 0
    while True:
        if (
            floating
            and R.wake_floating(src_mode, src_comp, n_islands, src, tr_isl, mode, line_p, False)[0]
        ):
            return _fail(2)
        for k in range(m):
            p[k] = line_p[k] if mode[k] == L.T_FREE else 0.0
            fixed[k] = mode[k] == L.T_AT_LIMIT
        status, it, u_all, i_all = kernel._newton(
            z, u0, p, a_all, b_all, tab_u, tab_f, fixed, vmax, start, True, tol
        )
        iters += it
        if status != 0:
            return _fail(3)
        vf, src_u, cat_v, rail_v = kernel._outputs(
            v0, y_t, i_all, local, idx, wt, rail_share, src_p, src_n
        )
        # mode network: the sources' linear laws; base network: their Norton law
        src_i = law_a + law_b * src_u if law_a.size else (src_u - e_v) / r_ohm
        # the terminals' currents (a power terminal's linear law is 0 there; a compensator's
        # current adds to the source's Norton law)
        for j in range(tsrc.size):
            src_i[tsrc[j]] += i_all[m + j]
        for k in range(nt):
            if not np.isfinite(u_all[k]):
                return _fail(4)
        u, i, cat_v, rail_v = u_all[:m], i_all[:m], cat_v[:m], rail_v[:m]
        for k in range(m):
            if line_p[k] > 0.0 and tab_f[k, 0] > 0.0 and u[k] < tab_u[k, 0]:
                # on the constant-power floor of its table: the general path's branch check
                return _fail(5)
        new = R.train_modes(mode, line_p, u, i, vmax[:m])
        if R.source_modes(src_mode, src_u, src_i, src, simple)[0]:
            # a source changes piece: the caller takes the new modes' formulation
            tr_i, tr_f, limited, src_f = _pack(comp, mode, new, u, i, cat_v, rail_v, src_u, src_i)
            return 6, iters, tr_i, tr_f, limited, src_f, vf, 0.0, 0.0
        if np.array_equal(new, mode):
            tr_i, tr_f, limited, src_f = _pack(comp, mode, new, u, i, cat_v, rail_v, src_u, src_i)
            cat_loss, rail_loss = _result_arrays(line_p, vf, src_p, src_n, tr_f, limited, src_f)
            if not (
                np.isfinite(np.sum(i)) and np.isfinite(np.sum(src_u) + np.sum(src_i))
                and np.isfinite(cat_loss + rail_loss)
            ):  # fmt: skip
                return _fail(4)
            return 0, iters, tr_i, tr_f, limited, src_f, vf, cat_loss, rail_loss
        if not _record(seen, src_mode, new):
            return _fail(7)
        mode, start = new, u_all


@njit(cache=True)
def _insert(  # noqa: PLR0917 (numba: positional)
    net: Any,
    cond: Any,
    pos: Any,
    line_p: Any,
    src_mode: Any,
    zf: Any,
    v0: Any,
    term_pos: Any,
    term_neg: Any,
    floating: bool,
) -> Any:
    """Locate the trains, check they are fed, apart when regenerating and their sections
    conducting unless ``floating`` (status 1, 2 if not), insert them in the network ``zf``,
    ``v0``, then the terminals between the node pairs ``term_pos``, ``term_neg`` after them;
    also each train's catenary island."""
    ok, seg, frac, comp, _ = R.locate(net, cond, pos)
    m = cond.size
    idx = np.empty((m, 4), np.int64)
    wt = np.empty((m, 4))
    seg_nodes, seg_r_sum, seg_rail_share, src_comp = net[10], net[11], net[12], net[15]
    rail_share = seg_rail_share[seg]
    e2, e1 = np.zeros((0, 0)), np.zeros(0)
    tr_isl = np.zeros(m, np.int64)
    if not ok or not R.distinct_regen(line_p, seg, frac, net[9], net[6]):
        return 1, comp, tr_isl, idx, wt, rail_share, e2, e2, e2, e1
    n_islands = src_comp.max() + 1 if src_comp.size else 0
    if not floating and not R.islands_conduct(src_mode, src_comp, n_islands):
        return 2, comp, tr_isl, idx, wt, rail_share, e2, e2, e2, e1
    node_cat_island, seg_cat_a = net[16], net[6]
    for k in range(m):
        tr_isl[k] = node_cat_island[seg_cat_a[seg[k]]]
        idx[k, :] = seg_nodes[seg[k]]
        t = frac[k]
        wt[k, 0], wt[k, 1], wt[k, 2], wt[k, 3] = 1.0 - t, t, -(1.0 - t), -t
    r_sum = seg_r_sum[seg]
    nk = term_pos.size
    if nk:  # terminals between node pairs (``zbus._with_terminals``): no local terms
        idx, wt, rail_share = _grow_rows(idx, nk), _grow_rows(wt, nk), _grow(rail_share, nk)
        seg, frac, r_sum = _grow(seg, nk), _grow(frac, nk), _grow(r_sum, nk)
        for j in range(nk):
            k = m + j
            idx[k, 0], idx[k, 1] = term_pos[j], term_pos[j]
            idx[k, 2], idx[k, 3] = term_neg[j], term_neg[j]
            wt[k, 0], wt[k, 1], wt[k, 2], wt[k, 3] = 1.0, 0.0, -1.0, 0.0
            seg[k], frac[k], r_sum[k], rail_share[k] = -1 - j, 0.0, 0.0, 0.0
    y_t, z, local, u0 = kernel._prepare(zf, v0, idx, wt, seg, frac, r_sum)
    return 0, comp, tr_isl, idx, wt, rail_share, y_t, z, local, u0


@njit(cache=True)
def _grow(a: Any, extra: int) -> Any:
    """The 1-D ``a`` with ``extra`` zeros appended."""
    out = np.zeros(a.size + extra, a.dtype)
    out[: a.size] = a
    return out


@njit(cache=True)
def _grow_rows(a: Any, extra: int) -> Any:
    """The 2-D ``a`` with ``extra`` zero rows appended."""
    out = np.zeros((a.shape[0] + extra, a.shape[1]), a.dtype)
    out[: a.shape[0], :] = a
    return out


@njit(cache=True)
def _with_terminal_limits(lim: Any, nk: int) -> Any:
    """The trains' voltage limits and limitation tables, then ``nk`` power terminals': no
    voltage law (0) and a trivial table (factor 1 everywhere), as ``concat_laws`` widens
    ``source_laws``' one-point tables."""
    vmax, tab_u, tab_f = lim[0], lim[1], lim[2]
    if nk == 0:
        return vmax, tab_u, tab_f
    tu, tf = _grow_rows(tab_u, nk), _grow_rows(tab_f, nk)
    tf[vmax.size :, :] = 1.0
    return _grow(vmax, nk), tu, tf


@njit(cache=True)
def _record(seen: Any, src_mode: Any, tr_mode: Any) -> bool:
    """Add a mode set to ``seen``; False if it was there (a cycle) or ``seen`` is full."""
    n_seen, ns = seen[0, 0], src_mode.size
    for j in range(1, n_seen + 1):
        if np.array_equal(seen[j, 1 : 1 + ns], src_mode) and np.array_equal(
            seen[j, 1 + ns :], tr_mode
        ):
            return False
    if n_seen + 1 >= seen.shape[0]:
        return False
    seen[n_seen + 1, 1 : 1 + ns] = src_mode
    seen[n_seen + 1, 1 + ns :] = tr_mode
    seen[0, 0] = n_seen + 1
    return True


#: the rows of the steady kernel's packed results: ``tr_i`` (int64, a column per train),
#: ``tr_f`` (float64, a column per train), ``src_f`` (float64, a column per source); one
#: array each, not an array per quantity: numba boxes every array a kernel returns
#: (about 0.5 us each, docs/performance.md, session 16)
TR_COMP, TR_MODE, TR_NEW = 0, 1, 2
TR_U, TR_I, TR_CAT_V, TR_RAIL_V, TR_P, TR_CURTAILED = 0, 1, 2, 3, 4, 5
SRC_U, SRC_I, SRC_CURRENT, SRC_POWER = 0, 1, 2, 3


@njit(cache=True)
def _fail(status: int) -> Any:
    """The kernel's answer when the general path takes the step (status not 0 or 6)."""
    return (status, 0, np.zeros((3, 0), np.int64), np.zeros((6, 0)), np.zeros(0, np.bool_),
            np.zeros((4, 0)), np.zeros(0), 0.0, 0.0)  # fmt: skip


@njit(cache=True)
def _pack(  # noqa: PLR0917 (numba: positional)
    comp: Any,
    mode: Any,
    new: Any,
    u: Any,
    i: Any,
    cat_v: Any,
    rail_v: Any,
    src_u: Any,
    src_i: Any,
) -> Any:
    """The packed results (``TR_*``, ``SRC_*`` rows) with the pass's answer in them; the
    derived rows (power, curtailment, the sources' current and power) still zero."""
    m, ns = u.size, src_u.size
    tr_i = np.empty((3, m), np.int64)
    tr_f = np.zeros((6, m))
    src_f = np.zeros((4, ns))
    tr_i[TR_COMP], tr_i[TR_MODE], tr_i[TR_NEW] = comp, mode, new
    tr_f[TR_U], tr_f[TR_I], tr_f[TR_CAT_V], tr_f[TR_RAIL_V] = u, i, cat_v, rail_v
    src_f[SRC_U], src_f[SRC_I] = src_u, src_i
    return tr_i, tr_f, np.zeros(m, np.bool_), src_f


@njit(cache=True)
def _result_arrays(  # noqa: PLR0917 (numba: positional)
    line_p: Any, vf: Any, src_p: Any, src_n: Any, tr_f: Any, limited: Any, src_f: Any
) -> Any:
    """The derived result arrays of ``solver._result`` (every train fed, full demand), in
    the packed rows; the catenary's and the rail network's losses."""
    u, i, cat_v, rail_v = tr_f[TR_U], tr_f[TR_I], tr_f[TR_CAT_V], tr_f[TR_RAIL_V]
    src_u, src_i = src_f[SRC_U], src_f[SRC_I]
    for k in range(u.size):
        p_line = u[k] * i[k]
        tr_f[TR_P, k] = p_line
        lp = line_p[k]
        tr_f[TR_CURTAILED, k] = max(p_line - lp, 0.0) if lp < 0.0 else 0.0
        limited[k] = lp > 0.0 and p_line < lp * (1.0 - 1e-12)
    for j in range(src_u.size):
        src_f[SRC_CURRENT, j] = -src_i[j]
        src_f[SRC_POWER, j] = -src_u[j] * src_i[j]
    # losses by Tellegen's theorem on the catenary and on the rail network separately
    cat_loss = -np.dot(vf[src_p], src_i) - np.dot(cat_v, i)
    rail_loss = np.dot(vf[src_n], src_i) + np.dot(rail_v, i)
    return cat_loss, rail_loss


def load_kernels() -> None:
    """Load the kernel :func:`steady_solve` calls itself (between two passes of ``_step``,
    which a solve loads), with the types it calls it with (``netsim.engine.warm``)."""
    no = np.zeros(1, np.int64)
    _record(np.zeros((2, 2), np.int64), no, no)


def _fallback() -> None:
    kernel.STATS["steady_fallback"] += 1


def steady_solve(
    solver: PowerSolver,
    conductor: IntArray,
    position_m: FloatArray,
    power_w: FloatArray,
    *,
    line_p: FloatArray,
    onboard: FloatArray,
    lim: Any,
) -> PowerResult | None:
    """The steady step, or None when the general path must solve this step."""
    start = _start(solver, conductor)
    if start is None:
        return None
    sp, src_mode, prev_mode, warm = start
    static = _static(solver, sp, conductor, position_m, line_p, lim)
    out = _passes(solver, sp, static, lim, src_mode, prev_mode, warm)
    if out is None:
        _fallback()
        return None
    _, src_mode, iters, pk = out
    return _adopt(solver, pk, power_w=power_w, onboard=onboard, src_mode=src_mode, iters=iters)


def _start(
    solver: PowerSolver, conductor: IntArray
) -> tuple[L.SourceParams, IntArray, IntArray, FloatArray] | None:
    """The sources' parameters, their modes and the trains' warm start (modes, voltages) a
    steady step starts from; None where the general path takes the step."""
    prev_mode, warm = solver._tr_mode, solver._tr_u
    n = conductor.size
    if solver._fast is None or prev_mode is None or warm is None or prev_mode.size != n:
        return None
    sp = solver.storage.source_params(solver.net.tables.substations)
    src_mode = solver._src_mode.copy()
    if not sp.simple and L.on_delivery_limit(src_mode):
        return None  # the general path's low starts and branch continuation apply
    return sp, src_mode, prev_mode, warm


def _adopt(
    solver: PowerSolver,
    pk: Packed,
    *,
    power_w: FloatArray,
    onboard: FloatArray,
    src_mode: IntArray,
    iters: int,
    into: tuple[IntArray, FloatArray] | None = None,
) -> PowerResult:
    """The steady step's answer: the solver's state from it (:func:`_take`), and its
    result."""
    _take(solver, pk.tr_i, pk.tr_f, pk.vf, src_mode, into)
    return _power_result(pk, power_w=power_w, onboard=onboard, src_mode=src_mode, iters=iters)


def _take(  # noqa: PLR0917
    solver: PowerSolver,
    tr_i: IntArray,
    tr_f: FloatArray,
    vf: FloatArray,
    src_mode: IntArray,
    into: tuple[IntArray, FloatArray] | None = None,
) -> None:
    """The solver's state after a steady step's answer (its packed train rows, node
    voltages, source modes): its warm start from it (or ``into``'s arrays, which a compiled
    step wrote it into: ``netsim.engine.steady_step``), as ``steady_solve`` leaves it."""
    kernel.STATS["steady"] += 1
    if into is None:
        solver._tr_mode, solver._tr_u = tr_i[TR_MODE], tr_f[TR_U].copy()
    else:
        solver._tr_mode, solver._tr_u = into
    solver._v_fixed = vf
    solver._src_mode = src_mode
    solver._collapsed = False


#: the network, the sources, the trains' conductors, positions and demands, their limits
Static = tuple[Any, Any, Any, Any, Any, Any]


class Packed(NamedTuple):
    """The steady kernel's answer: its packed rows (``TR_*``, ``SRC_*``), the node voltages
    and the losses."""

    tr_i: IntArray
    tr_f: FloatArray
    limited: NDArray[np.bool_]
    src_f: FloatArray
    vf: FloatArray
    cat_loss: float
    rail_loss: float


def _static(  # noqa: PLR0917
    solver: PowerSolver,
    sp: L.SourceParams,
    conductor: IntArray,
    position_m: FloatArray,
    line_p: FloatArray,
    lim: Any,
) -> Static:
    """The kernel's inputs that stay the same over the passes of one instant."""
    n = conductor.size
    return (
        solver._steady_net,
        sp.arrays,
        np.ascontiguousarray(conductor),
        np.ascontiguousarray(position_m, np.float64).reshape(n),
        np.ascontiguousarray(line_p),
        (lim.max_voltage_v, lim.limitation.voltage_v, lim.limitation.fraction),
    )


def _passes(  # noqa: PLR0917
    solver: PowerSolver,
    sp: L.SourceParams,
    static: Static,
    lim: Any,
    src_mode: IntArray,
    tr_mode: IntArray,
    warm: FloatArray,
    low_starts: bool = True,
    passed: list[IntArray] | None = None,
    first: tuple[Any, IntArray] | None = None,
) -> tuple[ModeSet, IntArray, int, Packed] | None:
    """The active-set passes of one instant in the kernel, from these modes and warm start,
    the sources' re-selection between them in Python: the last mode set, the source and
    train modes, the iterations and the answer's arrays; None: the general path's case.
    ``low_starts``: as ``ActiveSet.active_set``'s (with it, a source reaching a delivery
    limit is the general path's, which may restart Newton low there); ``passed`` gets the
    source modes of each set of passes. ``first``: the first pass's answer, made already
    with the arguments this would give it (``steady_call.SteadyCalls.resume``), and the
    record of mode sets it wrote (its ``seen``)."""
    core = solver._fast
    assert core is not None
    seen = _seen(src_mode, tr_mode) if first is None else first[1]
    iters_done, src_warm = 0, NONE
    while True:
        ms = mode_set(solver, core, sp, src_mode)
        if ms is None:
            return None
        if passed is not None:
            passed.append(src_mode)
        if first is not None:
            answer, first = first[0], None
        else:
            answer = _step(
                *_step_args(solver, sp, static, ms, src_mode, tr_mode, warm, src_warm, seen)
            )
        status, iters, tr_i, tr_f, limited, src_f, vf, cat_loss, rail_loss = answer
        iters_done += iters
        if status == 0:
            break
        if status != 6:
            return None
        # the sources' new modes (``rules.source_modes``, as the kernel found them changed),
        # then on with both new mode sets
        new_src = L.source_modes(sp, src_mode, src_f[SRC_U], src_f[SRC_I])
        if low_starts and not sp.simple and L.on_delivery_limit(new_src):
            return None
        if not _record(seen, new_src, tr_i[TR_NEW]):
            return None
        src_mode, tr_mode, warm, src_warm = new_src, tr_i[TR_NEW], tr_f[TR_U], src_f[SRC_U]
        kernel.STATS["steady_resumed"] += 1
    if ms.verify:
        arrays = (src_f[SRC_U], src_f[SRC_I], tr_f[TR_U], tr_f[TR_I], vf, tr_f[TR_CAT_V],
                  tr_f[TR_RAIL_V])  # fmt: skip
        if not _verified(solver, static, lim, src_mode, tr_i[TR_MODE], arrays):
            return None
    return ms, src_mode, iters_done, Packed(tr_i, tr_f, limited, src_f, vf, cat_loss, rail_loss)


def _seen(src_mode: IntArray, tr_mode: IntArray) -> IntArray:
    """An empty record of the mode sets one instant's passes try (``_record``)."""
    return np.zeros((MAX_PASSES + 1, 1 + src_mode.size + tr_mode.size), np.int64)


def _step_args(  # noqa: PLR0917
    solver: PowerSolver,
    sp: L.SourceParams,
    static: Static,
    ms: ModeSet,
    src_mode: IntArray,
    tr_mode: IntArray,
    warm: FloatArray,
    src_warm: FloatArray,
    seen: IntArray,
) -> tuple[Any, ...]:
    """``_step``'s arguments for one pass from these modes and warm starts (``STEP_ARGS``)."""
    return (*static, tr_mode, src_mode, warm, ms.zf, ms.v0, ms.law_a, ms.law_b,
            (*ms.term, src_warm), ms.floating, 1e-12 * solver.v_scale, seen, sp.simple)  # fmt: skip


#: ``_step``'s arguments, in order (:func:`_step_args`)
STEP_ARGS = (
    "net", "src", "cond", "pos", "line_p", "lim", "tr_mode", "src_mode", "warm", "zf", "v0",
    "law_a", "law_b", "term", "floating", "tol", "seen", "simple",
)  # fmt: skip
#: the positions among them of what changes between two instants (``steady_call``; the
#: fused step's kernel reads the demand at ``LINE_P``)
ARG_COND, ARG_POS, LINE_P, ARG_TR_MODE, ARG_WARM, ARG_SEEN = (
    STEP_ARGS.index(a) for a in ("cond", "pos", "line_p", "tr_mode", "warm", "seen")
)


def _verified(  # noqa: PLR0917
    solver: PowerSolver,
    static: Static,
    lim: Any,
    src_mode: IntArray,
    tr_mode: IntArray,
    arrays: tuple[FloatArray, ...],
) -> bool:
    """``solver._verified``: the answer satisfies KCL and every element law on the full
    netlist (a compensated formulation with a source on a limit piece)."""
    src_u, src_i, u, i, vf, cat_v, rail_v = arrays
    cond, pos, line_p = static[2], static[3], static[4]
    net = solver.net
    pas = PassResult(src_u, src_i, u, i, NewtonOutcome(u, True, 0, "ok", i), vf, cat_v, rail_v)
    laws = L.train_laws(line_p, tr_mode, max_voltage_v=lim.max_voltage_v, limitation=lim.limitation)
    loc = locate(net, cond, pos)
    fed = np.arange(cond.size)
    sp = solver.storage.source_params(net.tables.substations)
    err = residual(net, loc, fed, sp, pas, src_mode=src_mode, tr_laws=laws)
    return err < VERIFY_TOL


def _power_result(
    pk: Packed,
    *,
    power_w: FloatArray,
    onboard: FloatArray,
    src_mode: IntArray,
    iters: int,
) -> PowerResult:
    """The result of a steady step (``solver._result`` with every train fed, full demand)."""
    tr_i, tr_f, src_f = pk.tr_i, pk.tr_f, pk.src_f
    return PowerResult(
        converged=True,
        iterations=iters,
        status="ok",
        message="",
        max_load_factor=1.0,
        train_voltage_v=tr_f[TR_U],
        train_current_a=tr_f[TR_I],
        train_power_w=tr_f[TR_P],
        train_requested_w=power_w,
        train_curtailed_w=tr_f[TR_CURTAILED],
        train_onboard_w=onboard,
        train_limited=pk.limited,
        train_mode=tr_i[TR_MODE],
        train_component=tr_i[TR_COMP],
        train_cat_v=tr_f[TR_CAT_V],
        train_rail_v=tr_f[TR_RAIL_V],
        source_voltage_v=src_f[SRC_U],
        source_current_a=src_f[SRC_CURRENT],
        source_power_w=src_f[SRC_POWER],
        source_mode=src_mode,
        node_voltage_v=pk.vf,
        losses_catenary_w=float(pk.cat_loss),
        losses_rail_w=float(pk.rail_loss),
    )
