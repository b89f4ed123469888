"""The active-set (complementarity) loop of one instant, over either numeric path.

Solve the smooth system for the current element modes, re-select every element's piece
from the solution (:mod:`netsim.power.laws`), repeat until nothing changes. Cycling is
broken by one change per pass, then reported; failed Newton solves are mapped to the mode
change that removes their cause (runaway regeneration -> curtail, floating island -> wake
its highest-threshold source); collapse is analysed by bisection on the traction demand.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from netsim.errors import SolverError
from netsim.power import laws as L
from netsim.power import rules as R
from netsim.power import search_rule as SR
from netsim.power.cores import FastPass, PassResult, SparsePass
from netsim.power.limitation import Limitation
from netsim.power.tables import FloatArray, IntArray, f64, i64

__all__ = ["LOW_STARTS", "MAX_PASSES", "ActiveSet", "FastProbe", "Solved", "TrainLimits"]

MAX_PASSES = 60
#: low starts of a state with a source at its limit, relative to the largest source voltage,
#: tried in turn (the highest first: of several valid low roots the highest is kept)
LOW_STARTS = (0.85, 0.75, 0.65, 0.55, 0.45, 0.35)

Solved = tuple[PassResult, IntArray, IntArray, int]  # answer, source and train modes, iterations


class FastProbe(Protocol):
    """``steady_search.probe`` bound to one instant: ``ActiveSet.active_set`` at ``factor``
    from these modes and warm start in the kernel, with the source modes of each of its
    passes; None where the general path must solve it."""

    def __call__(
        self,
        src_mode: IntArray,
        tr_mode: IntArray,
        warm: FloatArray,
        factor: float,
        *,
        low_starts: bool,
    ) -> tuple[Solved, list[IntArray]] | None: ...


class FastSearch(Protocol):
    """``steady_search.search`` bound to one instant: the load-factor search's probes from
    ``best`` in the kernel, driving ``search_rule``'s machine ``state`` until it is done or
    asks for a probe the kernel cannot solve. None where it cannot start; else whether the
    search is done, the probes it solved, their Newton iterations, and the new best point
    (None: unchanged) with the iterations taken up to it."""

    def __call__(
        self, best: Solved, state: SR.SearchState
    ) -> tuple[bool, int, int, tuple[Solved, int] | None] | None: ...


@dataclass(frozen=True)
class TrainLimits:
    """Per-train voltage limits: the regeneration cap and the low-voltage limitation."""

    max_voltage_v: FloatArray
    limitation: Limitation


class ActiveSet:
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
        self.fed, self.v_scale = fed, v_scale
        self.src_comp, self.tr_comp = i64(src_comp), i64(tr_comp)
        self.n_islands = int(src_comp.max(initial=-1)) + 1
        self.failure = ""
        self.iterations = 0
        self.below_full = False  # set by ``max_feasible``
        #: sources whose mode changed in any pass so far (narrows the last-resort search)
        self.varied_sources = np.zeros(sp.e_v.size, bool)
        self._first_src: IntArray | None = None
        #: the load-factor search's and the continuation's probes in the compiled kernel where
        #: it can solve them (``steady_search.probe``), else None
        self.fast_probe: FastProbe | None = None
        #: the search's probes driven from the kernel (``steady_search.search``), else None
        self.fast_search: FastSearch | None = None

    def laws(self, tr_mode: IntArray, scale: float) -> L.Laws:
        p = np.where(self.p > 0.0, self.p * scale, self.p)
        return L.train_laws(
            p,
            tr_mode,
            max_voltage_v=self.lim.max_voltage_v,
            limitation=self.lim.limitation,
        )

    def active_set(
        self,
        src_mode: IntArray,
        tr_mode: IntArray,
        warm_u: FloatArray | None,
        scale: float = 1.0,
        *,
        low_starts: bool = True,
    ) -> tuple[PassResult, IntArray, IntArray, int] | None:
        """Settle the element modes from ``src_mode``, ``tr_mode``. ``low_starts=False`` (the
        continuation, which follows its branch from the last point) never restarts Newton
        low to look for another root of a limit state."""
        seen: set[bytes] = set()
        seen_single: set[bytes] = set()
        tried_low: dict[bytes, int] = {}
        single = False
        warm_src: FloatArray | None = None
        fed = self.fed
        p = np.where(self.p > 0.0, self.p * scale, self.p)
        for _ in range(MAX_PASSES):
            woken = self._wake_floating(src_mode, tr_mode, p)
            if woken is not None:
                src_mode = woken
            self._note_sources(src_mode)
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
                # Newton failed from this start on a state with a source at its limit: its
                # valid root, if any, may be a low one (see below)
                low = (
                    self._next_low_start(tried_low, src_mode, tr_mode, pas, low_starts)
                    if L.on_limit(src_mode)
                    else None
                )
                if low is not None:
                    warm_u, warm_src = low, None
                    continue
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
            if _leaves_limit(src_mode, new_src):
                # a current-limited source feeding constant-power loads has two roots (more
                # with limitation tables); Newton from a normal start lands on the high one,
                # where the Thevenin current is below the limit (so the limit cannot hold
                # there): the valid root, if any, is lower
                low = self._next_low_start(tried_low, src_mode, tr_mode, pas, low_starts)
                if low is not None:
                    warm_u, warm_src = low, None
                    continue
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

    def _note_sources(self, src_mode: IntArray) -> None:
        """A pass with these source modes (``varied_sources``)."""
        if self._first_src is None:
            self._first_src = src_mode.copy()
        else:
            self.varied_sources |= src_mode != self._first_src

    def _next_low_start(
        self,
        tried: dict[bytes, int],
        src_mode: IntArray,
        tr_mode: IntArray,
        pas: PassResult,
        enabled: bool,
    ) -> FloatArray | None:
        """The next untried low start of this mode set (None: all tried, or not enabled)."""
        key = src_mode.tobytes() + tr_mode.tobytes()
        k = tried.get(key, 0)
        if not enabled or k >= len(LOW_STARTS):
            return None
        tried[key] = k + 1
        return self._low_start(pas, LOW_STARTS[k])

    def _low_start(self, pas: PassResult, level: float) -> FloatArray:
        """Start the next Newton solve of the same modes at ``level`` x the largest source
        voltage (node voltages scaled alike)."""
        self.reset_start(level)
        return np.full(pas.tr_u.size, level * self.v_scale)

    def reset_start(self, level: float) -> None:
        """Scale the sparse path's stored start to ``level`` x the largest source voltage
        (the fast path starts from the trains' voltages it is given)."""
        if isinstance(self.run, SparsePass) and self.run.v_prev is not None:
            top = float(np.max(np.abs(self.run.v_prev), initial=0.0))
            if top > 0.0:
                self.run.v_prev = self.run.v_prev * (level * self.v_scale / top)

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
        """The modes with a floating section's first source to deliver switched on, None if
        no section floats (``rules.wake_floating``). ``force``: also without net demand."""
        fed = self.fed
        woke, new = R.wake_floating(
            src_mode, self.src_comp, self.n_islands, self.sp.arrays, self.tr_comp,
            i64(tr_mode[fed]), f64(p[fed]), force,
        )  # fmt: skip
        return new if woke else None

    def max_feasible(self) -> tuple[float, tuple[PassResult, IntArray, IntArray, int]]:
        """The largest factor scaling every consuming train's demand that still solves, to
        ``search_rule.FACTOR_TOL``: a bracket [feasible, infeasible] narrowed by bisection,
        with probes placed towards the fold where the answers show one (``fold_estimate``);
        the search ends when the bracket is that narrow, or when the last feasible point lies
        within it of a fold estimate that two successive estimates agree on. The rule is
        :mod:`netsim.power.search_rule`'s machine, driven here; the probes, the zero-demand
        start among them, run in the kernel where it applies (:meth:`_search_pass`), and
        where ``fast_search`` is set the kernel drives the machine with its own probes until
        one needs this path. ``below_full`` then says whether the search alone showed the
        full demand infeasible: a probe below it failed, or the branch peaks below it."""
        lo_out = self._probe(None, 0.0, low_starts=True) if self.single_branch else None
        if lo_out is None:
            lo_out = self.active_set(self.sp.initial_modes(), self.free_modes(), None, 0.0)
        if lo_out is None:
            raise_solver(self.failure)
        assert lo_out is not None
        best = lo_out
        state = SR.start(SR.voltage_sum(best[0].tr_u))
        si, sf, pf, ps = state
        asked = False  # a probe asked by the machine, not yet answered
        while True:
            if not asked and self.fast_search is not None:
                got = self.fast_search(best, state)
                if got is not None:
                    done, solved_n, iters, new = got
                    if solved_n:
                        self._note_sources(best[1])  # (the kernel's probes keep its modes)
                    base, self.iterations = self.iterations, self.iterations + iters
                    if new is not None:
                        (pas, src, tr, _), at = new
                        best = (pas, src, tr, base + at)
                    if done:
                        break
                    asked = True  # the kernel handed back a probe it could not solve
            if not asked and SR.next_request(si, sf, pf, ps) == SR.DONE:
                break
            asked = False
            probe = float(sf[SR.F_PROBE])
            out = self._search_pass(best, probe)
            solved = out is not None and out[0].outcome.converged
            same = out is not None and solved and _same_modes(out, best)
            s = SR.voltage_sum(out[0].tr_u) if out is not None and solved else 0.0
            if SR.answer(si, sf, pf, ps, solved, same, s) and out is not None:
                best = out
        self.below_full = bool(si[SR.I_BELOW_FULL])
        return float(sf[SR.F_LO]), best

    def _search_pass(self, best: Solved, factor: float) -> Solved | None:
        """The active set at ``factor`` from ``best``'s modes and voltages: in the kernel where
        it applies (diodes only and no limitation tables), else :meth:`active_set`."""
        if self.single_branch:
            got = self._probe(best, factor, low_starts=True)
            if got is not None:
                return got
        return self.active_set(best[1].copy(), best[2].copy(), best[0].tr_u, factor)

    def _probe(
        self,
        start: Solved | None,
        factor: float,
        *,
        low_starts: bool,
    ) -> Solved | None:
        """:meth:`active_set` at ``factor`` from ``start``'s modes and voltages in the kernel
        (``fast_probe``; ``start`` None: from the initial modes, cold), None where it cannot
        say (then ``active_set`` decides, from the same start: a probe that gives up changes
        nothing)."""
        if self.fast_probe is None:
            return None
        if start is None:  # a warm start of 0: the no-train voltages (``FastCore.solve``)
            src, tr, warm = self.sp.initial_modes(), self.free_modes(), np.zeros(self.p.size)
        else:
            src, tr, warm = start[1], start[2], start[0].tr_u
        got = self.fast_probe(src, tr, warm, factor, low_starts=low_starts)
        if got is None:
            return None
        (pas, src_mode, tr_mode, iters), passed = got
        for modes in passed:
            self._note_sources(modes)
        self.iterations += iters
        return pas, src_mode, tr_mode, self.iterations

    def continued(
        self, start: tuple[float, Solved | None] | None = None
    ) -> tuple[float, Solved | None]:
        """Continuation in the load factor from ``start`` (default: zero traction demand) to the
        full demand, each solve warm-started by the last; the step is halved where a solve fails.
        The operated (high-voltage) branch where it reaches 1 without a fold. Returns the factor
        reached and its answer (None if even the start cannot be solved)."""
        if start is None:
            zero = self._probe(None, 0.0, low_starts=True) or self.active_set(
                self.sp.initial_modes(), self.free_modes(), None, 0.0
            )
            start = (0.0, zero)
        s, out = start
        step = 0.25
        failed = -1.0  # the last factor that failed from the current point
        while out is not None and s < 1.0:
            t = min(1.0, s + step)
            if t == failed:  # the same probe from the same point: the same answer
                nxt = None
            else:
                nxt = self._probe(out, t, low_starts=False) or self.active_set(
                    out[1].copy(), out[2].copy(), out[0].tr_u, t, low_starts=False
                )
            if nxt is not None and nxt[0].outcome.converged:
                s, out, step, failed = t, nxt, min(2.0 * step, 0.5), -1.0
            elif step > 1.0 / 64.0:
                step *= 0.5
                failed = t
            else:
                break
        return s, out

    @property
    def single_branch(self) -> bool:
        """Diode sources without limits and trains without limitation tables: the solved
        branch is the only one, so a collapse needs neither the continuation of the load
        factor nor the search over source pieces (:mod:`netsim.power.mode_search`)."""
        return self.sp.simple and bool(np.all(self.lim.limitation.fraction == 1.0))

    def free_modes(self) -> IntArray:
        mode = np.full(self.p.size, L.T_UNFED, np.int64)
        mode[self.fed] = L.T_FREE
        return mode


def raise_solver(message: str) -> None:
    raise SolverError(f"power solve failed even without traction demand: {message}")


def _leaves_limit(src: IntArray, new_src: IntArray) -> bool:
    """A source on a delivery-limit piece is found off it (its law, not the limit, would hold)."""
    on = L.IS_DELIVERY_LIMIT[src]
    off = ~L.IS_DELIVERY_LIMIT[new_src]
    return bool((on & off).any())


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


def _same_modes(out: Solved, best: Solved) -> bool:
    """The same source and train modes (their bytes: np.array_equal costs several times
    more on a few modes)."""
    return out[1].tobytes() == best[1].tobytes() and out[2].tobytes() == best[2].tobytes()
