"""The load-factor search's and the continuation's probes in the steady kernel.

A probe solves the instant at a scaled demand from given modes and voltages (:func:`probe`,
the continuation's steps and the search's probes that Python drives). From Python each one
costs the kernel's call and the Python around it, and inserts the trains into the network
again, though only the demand changed. :func:`search`, ``search_rule``'s second driver,
inserts the trains once and runs the search's probes in one compiled loop, asking
:mod:`netsim.power.search_rule` for each factor and answering it, until the search is done or
a probe needs the general path (a source changing piece, a Newton that gives up, a
formulation checked on the full netlist): the loop then hands the machine back with that
probe asked, and ``ActiveSet.max_feasible`` solves it as any other.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from netsim.jit import njit
from netsim.power import laws as L
from netsim.power import search_rule as SR
from netsim.power.cores import PassResult
from netsim.power.newton import NewtonOutcome
from netsim.power.steady import (
    MAX_PASSES,
    SRC_I,
    SRC_U,
    TR_CAT_V,
    TR_I,
    TR_MODE,
    TR_RAIL_V,
    TR_U,
    _insert,
    _passes,
    _settle,
    _static,
)
from netsim.power.steady_modes import NONE, mode_set
from netsim.power.tables import FloatArray, IntArray

if TYPE_CHECKING:
    from netsim.power.activeset import Solved
    from netsim.power.solver import PowerSolver

__all__ = ["probe", "search"]


def probe(  # noqa: PLR0917
    solver: PowerSolver,
    conductor: IntArray,
    position_m: FloatArray,
    line_p: FloatArray,
    lim: Any,
    src_mode: IntArray,
    tr_mode: IntArray,
    warm: FloatArray,
    scale: float,
    *,
    low_starts: bool,
) -> tuple[tuple[PassResult, IntArray, IntArray, int], list[IntArray]] | None:
    """``ActiveSet.active_set`` at load factor ``scale`` from these modes and warm start (a
    probe of the load-factor search or a step of the continuation), in the kernel: the answer,
    its source and train modes, the Newton iterations, and the source modes of each pass;
    None where the general path must solve it (every train fed). ``low_starts=False`` (the
    continuation) also takes sources at a delivery limit: the general path then restarts no
    Newton low, so its passes are the kernel's."""
    sp = solver.storage.source_params(solver.net.tables.substations)
    if solver._fast is None or (low_starts and not sp.simple and L.on_delivery_limit(src_mode)):
        return None
    scaled = np.where(line_p > 0.0, line_p * scale, line_p)  # ``ActiveSet.laws``
    static = _static(solver, sp, conductor, position_m, scaled, lim)
    passed: list[IntArray] = []
    out = _passes(solver, sp, static, lim, src_mode.copy(), tr_mode, warm, low_starts, passed)
    if out is None:
        return None
    ms, src_out, iters, pk = out
    pas = _pass_result(pk.tr_f, pk.src_f, pk.vf, iters, ms.floating)
    return (pas, src_out, pk.tr_i[TR_MODE], iters), passed


def _pass_result(
    tr_f: FloatArray, src_f: FloatArray, vf: FloatArray, iters: int, floating: bool
) -> PassResult:
    """A probe's answer from the kernel's packed rows (``TR_*``, ``SRC_*``) as the general
    path's pass gives it; the compensated formulation's (``floating``) is not exact and is
    checked on the full netlist (``solver._verified``)."""
    u, i = tr_f[TR_U], tr_f[TR_I]
    outcome = NewtonOutcome(u, True, iters, "ok", i)
    return PassResult(src_f[SRC_U], src_f[SRC_I], u, i, outcome, vf, tr_f[TR_CAT_V],
                      tr_f[TR_RAIL_V], not floating)  # fmt: skip


@njit(cache=True)
def _search(  # noqa: PLR0917 (numba: positional)
    net: Any,
    src: Any,
    cond: Any,
    pos: Any,
    line_p: Any,
    lim: Any,
    src_mode: Any,
    zf: Any,
    v0: Any,
    law_a: Any,
    law_b: Any,
    term: Any,
    floating: bool,
    tol: float,
    simple: bool,
    best_mode: Any,
    best_u: Any,
    si: Any,
    sf: Any,
    pf: Any,
    ps: Any,
) -> Any:
    """The search's probes from the best point (``best_mode``, ``best_u``) for the source
    modes ``src_mode``'s formulation: ``(done, probes solved, their Newton iterations, new
    best points, the iterations up to the last of them, its own, its packed rows: trains'
    integers and floats, sources', node voltages)``. Not done: the machine asks for a probe
    this loop could not solve."""
    tsrc = term[0]
    ins = _insert(net, cond, pos, line_p, src_mode, zf, v0, net[13][tsrc], net[14][tsrc], floating)
    m, ns = line_p.size, src[0].size
    seen = np.zeros((MAX_PASSES + 1, 1 + ns + m), np.int64)
    scaled = np.empty(m)
    n_ok, iters, n_best, at_best, it_best = 0, 0, 0, 0, 0
    out = (np.zeros((3, 0), np.int64), np.zeros((6, 0)), np.zeros((4, 0)), np.zeros(0))
    finite = np.isfinite(np.sum(line_p)) and np.isfinite(np.sum(pos))
    while True:
        if SR.next_request(si, sf, pf, ps) == SR.DONE:
            return True, n_ok, iters, n_best, at_best, it_best, out
        if ins[0] != 0 or not finite:
            return False, n_ok, iters, n_best, at_best, it_best, out  # (``_step``'s, first)
        factor = sf[SR.F_PROBE]
        for k in range(m):  # ``ActiveSet.laws``: consuming trains scaled
            scaled[k] = line_p[k] * factor if line_p[k] > 0.0 else line_p[k]
        seen[0, 0] = 0  # (a fresh record of mode sets: rows past its count are never read)
        status, it, tr_i, tr_f, _, src_f, vf, _, _ = _settle(
            net, src, scaled, lim, best_mode, src_mode, best_u, v0, law_a, law_b, term,
            floating, tol, seen, simple, ins,
        )  # fmt: skip
        if status != 0:
            return False, n_ok, iters, n_best, at_best, it_best, out
        n_ok, iters = n_ok + 1, iters + it
        mode = tr_i[TR_MODE]
        same = True
        for k in range(m):
            if mode[k] != best_mode[k]:
                same = False
        if SR.answer(si, sf, pf, ps, True, same, SR.voltage_sum(tr_f[TR_U])):
            best_mode, best_u = mode, tr_f[TR_U]
            n_best, at_best, it_best = n_best + 1, iters, it
            out = (tr_i, tr_f, src_f, vf)


def search(  # noqa: PLR0917
    solver: PowerSolver,
    conductor: IntArray,
    position_m: FloatArray,
    line_p: FloatArray,
    lim: Any,
    best: Solved,
    state: SR.SearchState,
) -> tuple[bool, int, int, tuple[Solved, int] | None] | None:
    """``ActiveSet.fast_search`` (see there) for one instant: every train fed, diodes alone
    (``ActiveSet.single_branch``); None where the best point's formulation is not the
    kernel's (:func:`probe`'s cases)."""
    core = solver._fast
    sp = solver.storage.source_params(solver.net.tables.substations)
    if core is None or not sp.simple:
        return None
    src_mode = best[1]
    ms = mode_set(solver, core, sp, src_mode)
    if ms is None or ms.verify:
        return None
    static = _static(solver, sp, conductor, position_m, line_p, lim)
    si, sf, pf, ps = state
    done, n_ok, iters, n_best, at_best, it_best, out = _search(
        *static, src_mode, ms.zf, ms.v0, ms.law_a, ms.law_b, (*ms.term, NONE), ms.floating,
        1e-12 * solver.v_scale, sp.simple, best[2], best[0].tr_u, si, sf, pf, ps,
    )  # fmt: skip
    if not n_best:
        return bool(done), int(n_ok), int(iters), None
    tr_i, tr_f, src_f, vf = out
    pas = _pass_result(tr_f, src_f, vf, int(it_best), ms.floating)
    return bool(done), int(n_ok), int(iters), ((pas, src_mode, tr_i[TR_MODE], 0), int(at_best))
