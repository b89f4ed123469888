"""Verification of one solved mode set against the full nodal circuit, path-independently.

Before an answer is returned it must be a solution of the exact complementarity problem:
Kirchhoff's current law at every node of the expanded netlist (:func:`netlist.expand`),
every element's current on the law of its mode at its own terminal voltage (the terminal
voltage taken from the node potentials, not from the path's bookkeeping), and the modes
self-consistent (checked by the active set itself before it returns). The fast path's
formulations (compensators, per-mode impedance matrices) are checked with this; an answer
that fails is not returned, the sparse path solves the instant instead.
"""

from __future__ import annotations

import numpy as np

from netsim.power import laws as L
from netsim.power.cores import PassResult
from netsim.power.netlist import check_kcl, expand
from netsim.power.tables import BoolArray, FloatArray, IntArray
from netsim.power.topology import CompiledNetwork, Location

__all__ = ["VERIFY_TOL", "residual"]

#: relative KCL / element-law residual above which an answer is refused
VERIFY_TOL = 1e-7


def residual(
    net: CompiledNetwork,
    loc: Location,
    fed: IntArray,
    sp: L.SourceParams,
    pas: PassResult,
    *,
    src_mode: IntArray,
    tr_laws: L.Laws,
) -> float:
    """Worst relative residual of KCL and the element laws (0 for an exact solution)."""
    sub = Location(loc.segment[fed], loc.fraction[fed], loc.fed[fed], loc.component[fed])
    netlist, cat, rail = expand(net, sub)
    v = np.zeros(netlist.n_nodes)
    v[: net.n_nodes] = pas.node_v
    v[cat] = pas.cat_v
    v[rail] = pas.rail_v
    elem_i = np.concatenate((pas.src_i, pas.tr_i))
    scale = max(float(np.max(np.abs(sp.e_v / sp.r_ohm), initial=1.0)) * 1e-3, 1.0)
    kcl = check_kcl(netlist, v, elem_i, floor_a=scale)
    u = v[netlist.elem_p] - v[netlist.elem_n]
    ns = net.n_sources
    law_i = law_residual(L.source_laws(sp, src_mode), u[:ns], pas.src_i)
    fed_laws = tr_laws.take(fed)
    tr_u = u[ns:]
    free = ~fed_laws.fixed
    tr_i = np.where(free, pas.tr_i, 0.0)
    law_t = law_residual(fed_laws, np.where(free, tr_u, 1.0), tr_i, mask=free)
    fixed_u = np.abs(tr_u - fed_laws.u_fixed)[fed_laws.fixed]
    v_err = float(np.max(fixed_u, initial=0.0)) / max(float(np.max(np.abs(u), initial=1.0)), 1.0)
    return max(kcl, law_i / scale, law_t / scale, v_err)


def law_residual(
    laws: L.Laws, u: FloatArray, i: FloatArray, *, mask: BoolArray | None = None
) -> float:
    """Largest |i - i_law(u)| (A) over the elements in ``mask`` (all by default)."""
    if u.size == 0:
        return 0.0
    i_law, _, _ = L.law_current(laws, u)
    err = np.abs(i_law - i)
    if mask is not None:
        err = np.where(mask, err, 0.0)
    return float(np.max(np.where(np.isfinite(err), err, np.inf), initial=0.0))
