"""The two numeric paths behind one interface: solve one mode set of one instant.

``FastPass`` (impedance matrix, :mod:`netsim.power.zbus`) and ``SparsePass``
(full nodal system, :mod:`netsim.power.sparse`) take the same inputs and return
the same :class:`PassResult`; the active-set loop in :mod:`netsim.power.solver`
does not know which one it drives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.power.laws import Laws, SourceParams, concat_laws, law_current, source_laws
from netsim.power.netlist import Netlist, expand
from netsim.power.newton import NewtonOutcome
from netsim.power.sparse import solve_netlist
from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import CompiledNetwork, Location
from netsim.power.zbus import FastCore

__all__ = ["FastPass", "PassResult", "SparsePass"]


@dataclass
class PassResult:
    src_u: FloatArray
    src_i: FloatArray  # consumer frame
    tr_u: FloatArray  # fed trains
    tr_i: FloatArray
    outcome: NewtonOutcome
    node_v: FloatArray  # compiled-network nodes
    cat_v: FloatArray
    rail_v: FloatArray
    exact: bool = True  # False: a fast-path formulation whose answer must be verified


class FastPass:
    """Fast path; reuses the impedance matrix of the topology for every call."""

    def __init__(self, core: FastCore, loc: Location, fed: IntArray, v0: FloatArray) -> None:
        self.core, self.fed = core, fed
        self.all_fed = fed.size == loc.segment.size
        if not self.all_fed:
            loc = Location(loc.segment[fed], loc.fraction[fed], loc.fed[fed], loc.component[fed])
        self.step = core.lazy_step(loc, v0)

    def __call__(
        self,
        sp: SourceParams,
        src_mode: IntArray,
        tr_laws: Laws,
        *,
        v_scale: float,
        warm_u: FloatArray | None,
        warm_src_u: FloatArray | None = None,
    ) -> PassResult:
        laws = tr_laws if self.all_fed else tr_laws.take(self.fed)
        with np.errstate(all="ignore"):  # a failed Newton may leave non-finite values: flagged
            s = self.core.solve(
                self.step, sp, src_mode, laws, v_scale=v_scale, warm_u=warm_u, warm_src_u=warm_src_u
            )
        if s.outcome.converged and not np.all(np.isfinite(s.tr_u)):
            s.outcome.converged, s.outcome.reason = False, "singular"
        return PassResult(
            s.src_u, s.src_i, s.tr_u, s.tr_i, s.outcome, s.vf, s.cat_v, s.rail_v, s.exact
        )


class SparsePass:
    """Sparse path on the netlist with the trains inserted (built once per instant)."""

    def __init__(
        self,
        net: CompiledNetwork,
        loc: Location,
        fed: IntArray,
        *,
        dense: bool = False,
        v_fixed: FloatArray | None = None,
    ) -> None:
        self.net, self.fed, self.dense = net, fed, dense
        sub = Location(loc.segment[fed], loc.fraction[fed], loc.fed[fed], loc.component[fed])
        self.netlist: Netlist
        self.netlist, self.cat, self.rail = expand(net, sub)
        self.v_prev: FloatArray | None = None
        if v_fixed is not None and v_fixed.size == net.n_nodes:
            # warm start from the previous step: fixed nodes as they were, new train nodes
            # interpolated along their segments
            v = np.zeros(self.netlist.n_nodes)
            v[: net.n_nodes] = v_fixed
            t, seg = sub.fraction, sub.segment
            v[self.cat] = (1 - t) * v_fixed[net.seg_cat_a[seg]] + t * v_fixed[net.seg_cat_b[seg]]
            v[self.rail] = (1 - t) * v_fixed[net.seg_rail_a[seg]] + t * v_fixed[net.seg_rail_b[seg]]
            self.v_prev = v

    def __call__(
        self,
        sp: SourceParams,
        src_mode: IntArray,
        tr_laws: Laws,
        *,
        v_scale: float,
        warm_u: FloatArray | None,
        warm_src_u: FloatArray | None = None,
    ) -> PassResult:
        ns = self.net.n_sources
        tl = tr_laws.take(self.fed)
        sl = source_laws(sp, src_mode)
        laws = concat_laws(sl, tl)
        base = source_laws(sp, np.zeros(ns, np.int64))
        start = (
            np.concatenate((base.a, np.zeros(self.fed.size))),
            np.concatenate((base.b, np.zeros(self.fed.size))),
        )
        scale_a = float(np.max(np.abs(sp.e_v / sp.r_ohm), initial=1.0))
        sol = solve_netlist(
            self.netlist,
            laws,
            component_ref=self.net.component_ref,
            component_fed=self.net.component_fed,
            v_scale=v_scale,
            tol_a=1e-12 * scale_a,
            start=start,
            v_init=self.v_prev,
            dense=self.dense,
        )
        if sol.outcome.converged:
            self.v_prev = sol.v
        n = self.net.n_nodes
        return PassResult(
            sol.u[:ns],
            sol.i[:ns],
            sol.u[ns:],
            sol.i[ns:],
            sol.outcome,
            sol.v[:n],
            sol.v[self.cat],
            sol.v[self.rail],
        )


def source_current(sp: SourceParams, mode: IntArray, u: FloatArray) -> FloatArray:
    i, _, _ = law_current(source_laws(sp, mode), u)
    return i
