"""Last resort of one instant: search the source pieces when the active set cannot settle.

The active-set loop moves every element along its characteristic from the solution of the
previous pass. That local rule can fail where the valid state is not a neighbour of the
states it visits: a current-limited substation and a storage unit at its charging power
limit that swap limits in a cycle while the answer has the substation at its limit and the
storage on its Thevenin piece; a dead-band substation beside converter storage where the
high-voltage branch folds and the answer lies on the low branch, every source delivering.
Before a voltage collapse is reported, this module tries the pieces of the sources
directly: every combination of the pieces each source can be on (only the sources whose
mode changed during the failed search where the full product would be too large), each
solved from the normal start and then from the low starts, trains settled with the sources
held. A combination whose solution re-selects the same pieces is a valid state; of those,
the one with the highest lowest train voltage (the operated branch) is returned.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from netsim.power import laws as L
from netsim.power.activeset import LOW_STARTS, ActiveSet, Solved
from netsim.power.tables import IntArray

__all__ = ["MAX_COMBINATIONS", "search_modes", "source_pieces"]

#: at most this many source-mode combinations are tried
MAX_COMBINATIONS = 256
#: train-mode settling passes per combination and start (sources held)
TRAIN_PASSES = 6


def source_pieces(sp: L.SourceParams, k: int) -> tuple[int, ...]:
    """The pieces source ``k``'s characteristic has (its finite limits, its permissions)."""
    out: list[int] = []
    may_in, may_out = bool(sp.allow_in[k]), bool(sp.allow_out[k])
    if sp.converter[k]:
        out.append(L.S_OFF)  # the dead band
        if may_out:
            out.append(L.S_REG_OUT)
        if may_in:
            out.append(L.S_BASE)
    else:
        if may_in or may_out:
            out.append(L.S_BASE)
        if not (may_in and may_out):
            out.append(L.S_OFF)  # a blocking diode, storage at an SOC limit
    if may_out:
        out += [
            m for m, cap in ((L.S_I_OUT, sp.i_out), (L.S_P_OUT, sp.p_out)) if np.isfinite(cap[k])
        ]
    if may_in:
        out += [m for m, cap in ((L.S_I_IN, sp.i_in), (L.S_P_IN, sp.p_in)) if np.isfinite(cap[k])]
    return tuple(out)


def _combinations(state: ActiveSet, base: IntArray) -> list[IntArray] | None:
    """Every source-mode combination to try (None: too many even when restricted)."""
    n = base.size
    pieces = [source_pieces(state.sp, k) for k in range(n)]
    if int(np.prod([len(p) for p in pieces], dtype=np.float64)) > MAX_COMBINATIONS:
        varied = state.varied_sources
        pieces = [pieces[k] if varied[k] else (int(base[k]),) for k in range(n)]
        if int(np.prod([len(p) for p in pieces], dtype=np.float64)) > MAX_COMBINATIONS:
            return None
    return [np.array(c, np.int64) for c in itertools.product(*pieces)]


def _settle(
    state: ActiveSet, src_mode: IntArray, tr_mode: IntArray, level: float | None
) -> Solved | None:
    """Solve ``src_mode`` held at the full demand, trains re-selected until they settle; None
    unless every mode is re-selected unchanged (a valid state)."""
    fed, p = state.fed, state.p
    warm = None if level is None else np.full(fed.size, level * state.v_scale)
    for _ in range(TRAIN_PASSES):
        if level is not None:
            state.reset_start(level)
        pas = state.run(
            state.sp, src_mode, state.laws(tr_mode, 1.0), v_scale=state.v_scale, warm_u=warm
        )
        state.iterations += pas.outcome.iterations
        if not pas.outcome.converged:
            return None
        new_tr = tr_mode.copy()
        new_tr[fed] = L.train_modes(
            p[fed], tr_mode[fed], pas.tr_u, pas.tr_i, state.lim.max_voltage_v[fed]
        )
        if np.array_equal(new_tr, tr_mode):
            new_src = L.source_modes(state.sp, src_mode, pas.src_u, pas.src_i)
            return (
                (pas, src_mode, tr_mode, state.iterations)
                if np.array_equal(new_src, src_mode)
                else None
            )
        tr_mode, warm = new_tr, pas.tr_u
        level = None
    return None


def search_modes(
    state: ActiveSet,
    base: IntArray,
    tr_mode: IntArray,
    verify: Callable[[Solved], bool],
) -> Solved | None:
    """The valid state of the highest lowest train voltage among the source-mode
    combinations (see the module docstring), or None if none is found. ``base``: the source
    modes of the failed search (kept for sources left out of a restricted search)."""
    combos = _combinations(state, base)
    if combos is None:
        return None
    best: Solved | None = None
    best_low = -np.inf
    for src_mode in combos:
        # a current or power limit makes constant-power loads' low roots valid: look for them
        limit = L.on_limit(src_mode)
        for level in (None, *LOW_STARTS[::2]) if limit else (None,):
            out = _settle(state, src_mode, tr_mode.copy(), level)
            if out is None or not verify(out):
                continue
            low = float(np.min(out[0].tr_u, initial=np.inf))
            if low > best_low:
                best, best_low = out, low
            break  # the highest start's valid root of this combination
    return best
