"""The per-instant rules of the active set, compiled: their one implementation.

Each picks an element's operating piece from a solution (or checks a precondition of a
pass): the general path (:mod:`netsim.power.laws`, :mod:`netsim.power.activeset`,
:mod:`netsim.power.colocated`, :mod:`netsim.power.topology`) calls them through thin numpy
wrappers, the steady kernel (:mod:`netsim.power.steady`) calls them directly. ``src`` is
the sources' parameters as a tuple of arrays (``SourceParams.arrays``: e_v, r_ohm,
allow_in, allow_out, converter, v_dis, i_in, i_out, p_in, p_out).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.power import law_kernel as LK
from netsim.power import modes as M
from netsim.power.topology import POSITION_EPSILON_M

__all__ = [
    "distinct_regen",
    "islands_conduct",
    "locate",
    "source_modes",
    "train_modes",
    "wake_floating",
]


@njit(cache=True)
def locate(net: Any, cond: Any, pos: Any) -> Any:
    """Each train's segment, the fraction along it and its section, and whether it is fed
    (its section has a source and the train's rail is in it); first, whether all are. A
    train exactly at a gap is on its higher-chainage side; within ``POSITION_EPSILON_M``
    of a node, at it. ``net``: ``CompiledNetwork.locate_arrays``."""
    seg_first, cond_offset, seg_key0, seg_x0 = net[0], net[1], net[2], net[3]
    seg_x1, node_comp, seg_cat_a, seg_rail_a = net[4], net[5], net[6], net[7]
    comp_fed = net[8]
    m = cond.size
    seg = np.empty(m, np.int64)
    frac = np.empty(m)
    comp = np.empty(m, np.int64)
    fed = np.empty(m, np.bool_)
    ok = True
    for k in range(m):
        c = cond[k]
        first, last = seg_first[c], seg_first[c + 1] - 1
        s = np.searchsorted(seg_key0, pos[k] + cond_offset[c], side="right") - 1
        s = min(max(s, first), last)
        x0, x1 = seg_x0[s], seg_x1[s]
        f = min(max((pos[k] - x0) / (x1 - x0), 0.0), 1.0)
        if pos[k] - x0 < POSITION_EPSILON_M:
            f = 0.0
        if x1 - pos[k] < POSITION_EPSILON_M:
            f = 1.0
        seg[k], frac[k] = s, f
        comp[k] = node_comp[seg_cat_a[s]]
        fed[k] = comp_fed[comp[k]] and node_comp[seg_rail_a[s]] == comp[k]
        ok &= fed[k]
    return ok, seg, frac, comp, fed


@njit(cache=True)
def distinct_regen(line_p: Any, seg: Any, frac: Any, seg_cat_b: Any, seg_cat_a: Any) -> bool:
    """No two regenerating trains at one point (``colocated.merge_colocated``'s fast exit):
    trains at a segment end keyed by its catenary node, others by segment and fraction."""
    regen = np.flatnonzero(line_p < 0.0)
    if regen.size < 2:
        return True
    point = np.empty(regen.size)
    for j in range(regen.size):
        k = regen[j]
        s, f = seg[k], frac[k]
        at_node = f == 0.0 or f == 1.0  # noqa: PLR1714 (numba: no set literals)
        if at_node:
            key1 = float(seg_cat_b[s] if f == 1.0 else seg_cat_a[s])
            point[j] = key1 * 4.0
        else:
            point[j] = float(-1 - s) * 4.0 + f
    point.sort()
    for j in range(1, regen.size):  # noqa: SIM110 (numba: plain loops)
        if not point[j] - point[j - 1] > 0.0:
            return False
    return True


@njit(cache=True)
def train_modes(mode: Any, p: Any, u: Any, i: Any, vmax: Any) -> Any:
    """Complementarity of regeneration curtailment, 0 <= P_curt <= |P| perp (Umax - u) >= 0:
    the trains' modes at the solution (voltages ``u``, currents ``i``; ``p`` their powers,
    ``vmax`` their maximum voltages). ``mode`` itself when no train can change."""
    tol = M.MODE_TOL
    any_mode = False
    any_over = False
    for k in range(mode.size):
        any_mode |= mode[k] != 0
        any_over |= u[k] > vmax[k] * (1.0 + tol)
    if not any_mode and not any_over:
        return mode
    out = mode.copy()
    for k in range(mode.size):
        md, new = mode[k], mode[k]
        regen = p[k] < 0.0
        tol_v = tol * vmax[k]
        tol_i = tol * abs(p[k]) / vmax[k] + 1e-12
        if md == M.T_FREE and regen and u[k] > vmax[k] + tol_v:
            new = M.T_AT_LIMIT
        if md == M.T_AT_LIMIT and -u[k] * i[k] > -p[k] * (1.0 + tol) + 1e-9:
            new = M.T_FREE
        if md == M.T_AT_LIMIT and i[k] > tol_i:
            new = M.T_OFF
        if md == M.T_OFF and regen and u[k] < vmax[k] - tol_v:
            new = M.T_AT_LIMIT
        if not regen and md != M.T_UNFED:
            new = M.T_FREE
        out[k] = new
    return out


@njit(cache=True)
def islands_conduct(src_mode: Any, src_comp: Any, n_islands: int) -> bool:
    """Every section keeps a conducting source (:func:`wake_floating` would do nothing)."""
    has = np.zeros(n_islands, np.bool_)
    for s in range(src_mode.size):
        if src_mode[s] == M.S_BASE or src_mode[s] == M.S_REG_OUT:
            has[src_comp[s]] = True
    for s in range(src_mode.size):  # noqa: SIM110 (numba: plain loops)
        if not has[src_comp[s]]:
            return False
    return True


@njit(cache=True)
def wake_floating(  # noqa: PLR0917 (numba: positional)
    src_mode: Any,
    src_comp: Any,
    n_islands: int,
    src: Any,
    tr_island: Any,
    tr_mode: Any,
    p: Any,
    force: bool,
) -> Any:
    """A catenary section whose sources are all off or on a limit piece floats (nothing
    fixes its voltage) unless a train pins it at its maximum voltage. Idle, or with a net
    demand (its free trains' power plus what its sources on limit pieces take, those at
    their threshold voltage) and a source that may deliver, the source with the highest
    delivery threshold (no-load voltage; converter: discharge_below_v) is the first to start
    delivering as the voltage falls: it is switched on. ``force``: also without net demand.
    Returns whether a source was woken and the modes (a copy of ``src_mode`` if none was).
    ``tr_island``, ``tr_mode``, ``p``: the fed trains' sections, modes and powers."""
    out = src_mode.copy()
    if islands_conduct(src_mode, src_comp, n_islands):
        return False, out
    e, allow_out, conv, v_dis = src[0], src[3], src[4], src[5]
    i_in, i_out, p_in, p_out = src[6], src[7], src[8], src[9]
    conducting = np.zeros(n_islands, np.bool_)
    present = np.zeros(n_islands, np.bool_)
    for s in range(src_mode.size):
        present[src_comp[s]] = True
        if src_mode[s] == M.S_BASE or src_mode[s] == M.S_REG_OUT:
            conducting[src_comp[s]] = True
    woke = False
    for c in range(n_islands):
        if not present[c] or conducting[c]:
            continue
        pinned, idle, demand = False, True, 0.0
        for k in range(tr_mode.size):
            if tr_island[k] != c:
                continue
            if tr_mode[k] == M.T_AT_LIMIT:
                pinned = True
            elif tr_mode[k] == M.T_FREE and p[k] != 0.0:
                idle = False
                demand += p[k]
        can_wake = False
        best, best_threshold = -1, -np.inf  # the highest threshold (the first of equals)
        best_any, best_any_threshold = -1, -np.inf
        for s in range(src_mode.size):
            if src_comp[s] != c:
                continue
            md = src_mode[s]
            threshold = v_dis[s] if conv[s] else e[s]
            # what a source on a limit piece takes, at its threshold voltage
            if md == M.S_P_OUT:
                demand -= p_out[s]
            elif md == M.S_P_IN:
                demand += p_in[s]
            elif md == M.S_I_OUT:
                demand -= i_out[s] * threshold
            elif md == M.S_I_IN:
                demand += i_in[s] * threshold
            if md == M.S_OFF and allow_out[s]:  # may deliver (not storage at its SOC minimum)
                can_wake = True
                if threshold > best_threshold:
                    best, best_threshold = s, threshold
            if threshold > best_any_threshold:
                best_any, best_any_threshold = s, threshold
        if pinned or not (idle or force or (can_wake and demand > 0.0)):
            continue
        k = best if can_wake else best_any
        out[k] = M.S_REG_OUT if conv[k] else M.S_BASE
        woke = True
    return woke, out


@njit(cache=True)
def _piece(s: int, u: float, src: Any) -> int:
    """The piece of source ``s``'s characteristic at terminal voltage ``u``."""
    e, r, allow_in, allow_out = src[0][s], src[1][s], src[2][s], src[3][s]
    conv, v_dis, i_in, i_out, p_in, p_out = (
        src[4][s], src[5][s], src[6][s], src[7][s], src[8][s], src[9][s]
    )  # fmt: skip
    reg = (u - e) / r
    mode = M.S_BASE
    low = conv and u < v_dis
    if conv and not low and reg < 0.0:
        reg = 0.0
    if low:
        reg = (u - v_dis) / r
        mode = M.S_REG_OUT
    if conv and not low and reg == 0.0:
        mode = M.S_OFF
    uabs = max(abs(u), 1e-300)
    p_cap_in, p_cap_out = p_in / uabs, p_out / uabs
    absorbing, delivering = reg > 0.0, reg < 0.0
    if absorbing and reg > min(i_in, p_cap_in):
        mode = M.S_I_IN if i_in <= p_cap_in else M.S_P_IN
    if delivering and -reg > min(i_out, p_cap_out):
        mode = M.S_I_OUT if i_out <= p_cap_out else M.S_P_OUT
    if (absorbing and not allow_in) or (delivering and not allow_out):
        mode = M.S_OFF
    return mode


#: converter pieces in the order of increasing terminal voltage (consumer-frame current),
#: indexed by mode; and the piece of each rank (-1: a limit, not a converter's own piece)
_CONV_RANK = np.array([3, 2, 0, 4, 0, 4, 1])
_CONV_BY_RANK = np.array([-1, M.S_REG_OUT, M.S_OFF, M.S_BASE, -1])


@njit(cache=True)
def _stepped(mode: int, new: int, conv: bool) -> int:
    """A source's characteristic is monotone, with its conducting piece between the delivery
    limits (low voltage) and the absorbing limits or blocking (high voltage). A change from
    one side to the other (or to or from blocking) passes through the conducting piece: the
    solution may lie on it, and jumping over it makes the active set cycle. Converters move
    one piece at a time along their characteristic, for the same reason."""
    if new == mode:
        return new
    if not conv:
        # (numba: no tuple or set membership tests)
        out_side = (mode == M.S_I_OUT or mode == M.S_P_OUT) and (  # noqa: PLR1714
            new == M.S_I_OUT or new == M.S_P_OUT  # noqa: PLR1714
        )
        in_side = (mode == M.S_I_IN or mode == M.S_P_IN) and (  # noqa: PLR1714
            new == M.S_I_IN or new == M.S_P_IN  # noqa: PLR1714
        )
        if mode != M.S_BASE and new != M.S_BASE and not (out_side or in_side):  # noqa: PLR1714
            return M.S_BASE
        return new
    r0, r1 = _CONV_RANK[mode], _CONV_RANK[new]
    nxt = r0 + (1 if r1 > r0 else -1 if r1 < r0 else 0)
    if nxt == r1 or _CONV_BY_RANK[nxt] < 0:
        return new
    return int(_CONV_BY_RANK[nxt])


@njit(cache=True)
def source_modes(mode: Any, u: Any, i: Any, src: Any, simple: bool) -> Any:
    """Re-select the sources' modes at the solution (terminal voltages ``u``, currents
    ``i``): each on the piece of its characteristic at ``u``, but a mode whose law gives the
    current ``i`` to tolerance is kept; changes step as :func:`_stepped` says. ``mode``
    itself when nothing changes. ``simple`` (diodes without limits, every source may
    deliver): the mode set holds when no conducting diode carries reverse current it may
    not and no blocked one sees less than its no-load voltage. Returns whether a mode
    changed and the modes (a copy)."""
    e, r, allow_in, conv = src[0], src[1], src[2], src[4]
    n = mode.size
    if simple:
        holds = True
        for s in range(n):
            tol = M.SOURCE_TOL * e[s]
            off = mode[s] == M.S_OFF
            if not off and mode[s] != M.S_BASE:
                holds = False
            elif (not off and i[s] * r[s] > tol and not allow_in[s]) or (off and u[s] < e[s] - tol):
                holds = False
        if holds:
            return False, mode.copy()
    out = mode.copy()
    changed = False
    for s in range(n):
        new = _piece(s, u[s], src)
        if new != mode[s]:
            # currents are resolved to ~1e-13 of the short-circuit current E/R (Newton)
            i_new = LK.source_current(s, new, u[s], src)
            scale = max(abs(i[s]) * M.MODE_TOL, abs(e[s] / r[s]) * M.SOURCE_TOL)
            if not abs(i_new - i[s]) > scale:
                new = mode[s]
        new = _stepped(mode[s], new, conv[s])
        if new != mode[s]:
            out[s] = new
            changed = True
    return changed, out
