"""The element law, compiled: its one implementation (:mod:`netsim.power.laws` describes it).

``i(u) = a + b·u + p·λ(u)/u`` with ``λ`` the low-voltage limitation table of a consuming
element (``p > 0``), piecewise linear in ``u``. :func:`law_current` evaluates it over arrays
of elements (``laws.law_current``, the sparse path, the checks); the fast path's Newton
evaluates it element by element (:func:`element_current`, ``kernel._state``), with the
table skipped above its last breakpoint when the fraction there is 1 (:func:`table_top`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.power import modes as M

__all__ = [
    "element_current",
    "law_current",
    "source_current",
    "source_law",
    "source_laws",
    "table",
    "table_top",
    "tables",
]


@njit(cache=True, error_model="numpy")
def table(u: float, tu: Any, tf: Any) -> Any:
    """One limitation table (breakpoints ``tu``, fractions ``tf``) at ``u``: the fraction and
    its slope. At a breakpoint the slope of the segment above it; outside the table the end
    fractions, slope 0."""
    last = tu.size - 1
    if u >= tu[last]:
        return tf[last], 0.0
    if u <= tu[0]:
        return tf[0], 0.0
    for j in range(last):
        if u < tu[j + 1]:
            slope = (tf[j + 1] - tf[j]) / (tu[j + 1] - tu[j])
            return tf[j] + (u - tu[j]) * slope, slope
    return tf[last], 0.0


@njit(cache=True)
def tables(u_tab: Any, f_tab: Any, u: Any) -> Any:
    """:func:`table` row by row: ``λ(u)`` and ``dλ/du`` of each element's table."""
    n = u.size
    lam, dlam = np.empty(n), np.empty(n)
    for k in range(n):
        lam[k], dlam[k] = table(u[k], u_tab[k], f_tab[k])
    return lam, dlam


@njit(cache=True)
def table_top(p: float, tu: Any, tf: Any) -> float:
    """Where the element's law is plain constant power from: -inf for one that does not
    consume or has no limitation (all fractions 1), the last breakpoint where the table
    ends at 1, else +inf (the table applies everywhere)."""
    last = tu.size - 1
    trivial = True
    for j in range(last + 1):
        if tf[j] != 1.0:
            trivial = False
    if not p > 0.0 or trivial:
        return -np.inf
    return tu[last] if tf[last] == 1.0 else np.inf


@njit(cache=True, error_model="numpy")
def element_current(  # noqa: PLR0917 (numba: positional)
    u: float, p: float, a: float, b: float, tu: Any, tf: Any, top: float
) -> Any:
    """The current at ``u``, its derivative and the limitation factor λ (``top``:
    :func:`table_top`; λ = 1 where the table is not read)."""
    pu = p / u
    if u < top:
        lam, dlam = table(u, tu, tf)
        i, di = pu * lam, pu * (dlam - lam / u)
    else:
        lam, i, di = 1.0, pu, -pu / u
    return i + a + b * u, di + b, lam


@njit(cache=True, error_model="numpy")
def law_current(a: Any, b: Any, p: Any, lam_u: Any, lam_f: Any, u: Any) -> Any:  # noqa: PLR0917
    """Current, its derivative and the limitation factor λ at ``u``, element by element
    (λ = 1 where the element does not consume)."""
    n = u.size
    i, di, lam = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        top = table_top(p[k], lam_u[k], lam_f[k])
        i[k], di[k], lam[k] = element_current(u[k], p[k], a[k], b[k], lam_u[k], lam_f[k], top)
    return i, di, lam


@njit(cache=True, error_model="numpy")
def source_law(s: int, mode: int, src: Any) -> Any:
    """The law (a, b, p) of source ``s`` on piece ``mode`` (``src``: ``SourceParams.arrays``):
    conducting, its Norton law on its no-load voltage; discharging (a converter), on
    discharge_below_v; a current limit, a constant current; a power limit, a constant power;
    off, no current."""
    e, r, v_dis = src[0][s], src[1][s], src[5][s]
    if mode == M.S_BASE:
        return -e / r, 1.0 / r, 0.0
    if mode == M.S_REG_OUT:
        return -v_dis / r, 1.0 / r, 0.0
    if mode == M.S_I_OUT:
        return -src[7][s], 0.0, 0.0
    if mode == M.S_I_IN:
        return src[6][s], 0.0, 0.0
    if mode == M.S_P_OUT:
        return 0.0, 0.0, -src[9][s]
    if mode == M.S_P_IN:
        return 0.0, 0.0, src[8][s]
    return 0.0, 0.0, 0.0  # off


@njit(cache=True)
def source_laws(mode: Any, src: Any) -> Any:
    """:func:`source_law` of every source: the arrays a, b, p."""
    n = mode.size
    a, b, p = np.zeros(n), np.zeros(n), np.zeros(n)
    for s in range(n):
        a[s], b[s], p[s] = source_law(s, mode[s], src)
    return a, b, p


@njit(cache=True)
def source_current(s: int, mode: int, u: float, src: Any) -> float:
    """The current of source ``s`` on piece ``mode`` at ``u`` (no limitation table)."""
    a, b, p = source_law(s, mode, src)
    return element_current(u, p, a, b, _NO_TABLE_U, _NO_TABLE_F, -np.inf)[0]  # type: ignore[no-any-return]


#: the one-point table of no limitation
_NO_TABLE_U = np.zeros(1)
_NO_TABLE_F = np.ones(1)
