"""Compiled (numba) twins of the general path's per-instant rules, for the steady kernel
(:mod:`netsim.power.steady`): each reproduces one numpy function, named in its docstring,
element by element and in the same order of rules."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from netsim.power import laws as L
from netsim.power.topology import POSITION_EPSILON_M

__all__ = [
    "converters_stable",
    "distinct_regen",
    "islands_conduct",
    "locate",
    "sources_stable",
    "train_modes",
    "wakes_floating",
]


@njit(cache=True)
def locate(net: Any, cond: Any, pos: Any) -> Any:
    """``topology.locate``: segments, fractions, sections; ok=False if a train is unfed."""
    seg_first, cond_offset, seg_key0, seg_x0 = net[0], net[1], net[2], net[3]
    seg_x1, node_comp, seg_cat_a, seg_rail_a = net[4], net[5], net[6], net[7]
    comp_fed = net[8]
    m = cond.size
    seg = np.empty(m, np.int64)
    frac = np.empty(m)
    comp = np.empty(m, np.int64)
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
        if not (comp_fed[comp[k]] and node_comp[seg_rail_a[s]] == comp[k]):
            ok = False
    return ok, seg, frac, comp


@njit(cache=True)
def distinct_regen(line_p: Any, seg: Any, frac: Any, seg_cat_b: Any, seg_cat_a: Any) -> bool:
    """No two regenerating trains at one point (the fast exit of ``merge_colocated``)."""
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
    """:func:`netsim.power.laws.train_modes`, element by element in the same rule order."""
    tol = L.MODE_TOL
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
        if md == L.T_FREE and regen and u[k] > vmax[k] + tol_v:
            new = L.T_AT_LIMIT
        if md == L.T_AT_LIMIT and -u[k] * i[k] > -p[k] * (1.0 + tol) + 1e-9:
            new = L.T_FREE
        if md == L.T_AT_LIMIT and i[k] > tol_i:
            new = L.T_OFF
        if md == L.T_OFF and regen and u[k] < vmax[k] - tol_v:
            new = L.T_AT_LIMIT
        if not regen and md != L.T_UNFED:
            new = L.T_FREE
        out[k] = new
    return out


@njit(cache=True)
def sources_stable(  # noqa: PLR0917 (numba: positional)
    mode: Any, u: Any, i: Any, e: Any, r: Any, allow_in: Any
) -> bool:
    """``source_modes`` (simple case: diodes only) would return ``mode`` unchanged."""
    for s in range(mode.size):
        tol = L.SOURCE_TOL * e[s]
        off = mode[s] == L.S_OFF
        if not off and mode[s] != L.S_BASE:
            return False
        if (not off and i[s] * r[s] > tol and not allow_in[s]) or (off and u[s] < e[s] - tol):
            return False
    return True


@njit(cache=True)
def islands_conduct(src_mode: Any, src_comp: Any, n_islands: int) -> bool:
    """Every section keeps a conducting source (``_wake_floating`` would do nothing)."""
    has = np.zeros(n_islands, np.bool_)
    for s in range(src_mode.size):
        if src_mode[s] == L.S_BASE or src_mode[s] == L.S_REG_OUT:
            has[src_comp[s]] = True
    for s in range(src_mode.size):  # noqa: SIM110 (numba: plain loops)
        if not has[src_comp[s]]:
            return False
    return True


@njit(cache=True)
def wakes_floating(  # noqa: PLR0917 (numba: positional)
    src_mode: Any,
    src_comp: Any,
    allow_out: Any,
    tr_island: Any,
    tr_mode: Any,
    p: Any,
    limit_w: Any,
) -> bool:
    """``ActiveSet._wake_floating`` (not forced) would switch a source on: an island whose
    sources are all off or on a limit piece, not pinned by a train at its maximum voltage,
    idle or with a net demand (its free trains' power plus ``limit_w``, what its sources on
    limit pieces take, ``activeset.limit_power``) and a source that may deliver."""
    n_islands = limit_w.size
    present = np.zeros(n_islands, np.bool_)
    conducting = np.zeros(n_islands, np.bool_)
    can_wake = np.zeros(n_islands, np.bool_)
    for s in range(src_mode.size):
        c = src_comp[s]
        present[c] = True
        if src_mode[s] == L.S_BASE or src_mode[s] == L.S_REG_OUT:
            conducting[c] = True
        elif src_mode[s] == L.S_OFF and allow_out[s]:
            can_wake[c] = True
    for c in range(n_islands):
        if not present[c] or conducting[c]:
            continue
        pinned, idle, demand = False, True, 0.0
        for k in range(tr_mode.size):
            if tr_island[k] != c:
                continue
            if tr_mode[k] == L.T_AT_LIMIT:
                pinned = True
            elif tr_mode[k] == L.T_FREE and p[k] != 0.0:
                idle = False
                demand += p[k]
        if not pinned and (idle or (can_wake[c] and demand + limit_w[c] > 0.0)):
            return True
    return False


@njit(cache=True)
def _piece(s: int, u: float, src: Any) -> int:
    """``laws._piece`` of source ``s`` at terminal voltage ``u``."""
    e, r, allow_in, allow_out = src[0][s], src[1][s], src[2][s], src[3][s]
    conv, v_dis, i_in, i_out, p_in, p_out = (
        src[4][s], src[5][s], src[6][s], src[7][s], src[8][s], src[9][s]
    )  # fmt: skip
    reg = (u - e) / r
    mode = L.S_BASE
    low = conv and u < v_dis
    if conv and not low and reg < 0.0:
        reg = 0.0
    if low:
        reg = (u - v_dis) / r
        mode = L.S_REG_OUT
    if conv and not low and reg == 0.0:
        mode = L.S_OFF
    uabs = max(abs(u), 1e-300)
    p_cap_in, p_cap_out = p_in / uabs, p_out / uabs
    absorbing, delivering = reg > 0.0, reg < 0.0
    if absorbing and reg > min(i_in, p_cap_in):
        mode = L.S_I_IN if i_in <= p_cap_in else L.S_P_IN
    if delivering and -reg > min(i_out, p_cap_out):
        mode = L.S_I_OUT if i_out <= p_cap_out else L.S_P_OUT
    if (absorbing and not allow_in) or (delivering and not allow_out):
        mode = L.S_OFF
    return mode


@njit(cache=True)
def _source_current(s: int, mode: int, u: float, src: Any) -> float:
    """``law_current(source_laws(sp, mode), u)`` of source ``s``: its one-point table keeps
    the factor 1, so a + b·u + p·1/u."""
    e, r, v_dis, i_in, i_out, p_in, p_out = (
        src[0][s], src[1][s], src[5][s], src[6][s], src[7][s], src[8][s], src[9][s]
    )  # fmt: skip
    a = b = p = 0.0
    if mode == L.S_BASE:
        a, b = -e / r, 1.0 / r
    elif mode == L.S_REG_OUT:
        a, b = -v_dis / r, 1.0 / r
    elif mode == L.S_I_OUT:
        a = -i_out
    elif mode == L.S_I_IN:
        a = i_in
    elif mode == L.S_P_OUT:
        p = -p_out
    elif mode == L.S_P_IN:
        p = p_in
    return a + b * u + p * 1.0 / u


@njit(cache=True)
def converters_stable(mode: Any, u: Any, i: Any, src: Any) -> bool:
    """``source_modes`` (the general case: converters, limits) would return ``mode``
    unchanged: every source's piece at ``u`` is its mode, or the piece's law gives its
    current ``i`` to tolerance (then the mode is kept, and no converter steps)."""
    e, r = src[0], src[1]
    for s in range(mode.size):
        new = _piece(s, u[s], src)
        if new == mode[s]:
            continue
        i_new = _source_current(s, new, u[s], src)
        scale = max(abs(i[s]) * L.MODE_TOL, abs(e[s] / r[s]) * L.SOURCE_TOL)
        if abs(i_new - i[s]) > scale:
            return False
    return True
