"""The full nodal circuit of one instant: the compiled network with trains inserted.

Each train splits its catenary segment and its rail segment at its position (new
nodes; none where it sits on an existing node or the conductor has zero
resistance). The sparse solver works on this netlist, and the checks
(:func:`check_kcl`, :func:`power_balance`) use it as the independent arbiter of
both solver paths.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import CompiledNetwork, Location

__all__ = ["Netlist", "check_kcl", "expand", "power_balance"]


@dataclass(frozen=True)
class Netlist:
    n_nodes: int
    node_component: IntArray
    br_a: IntArray
    br_b: IntArray
    br_r: FloatArray
    br_kind: IntArray
    elem_p: IntArray  # sources, then trains
    elem_n: IntArray
    n_sources: int


def _split(
    seg: IntArray, frac: FloatArray, *, a: IntArray, b: IntArray, r: FloatArray, next_node: int
) -> tuple[IntArray, list[tuple[int, int, float]], int]:
    """Nodes of trains on one conductor kind and the branch pieces replacing split segments."""
    node = np.empty(seg.size, np.int64)
    pieces: list[tuple[int, int, float]] = []
    order = np.lexsort((frac, seg))
    k = 0
    while k < order.size:
        s = int(seg[order[k]])
        group = [int(order[k])]
        k += 1
        while k < order.size and int(seg[order[k]]) == s:
            group.append(int(order[k]))
            k += 1
        rs, prev_node, prev_t = float(r[s]), int(a[s]), 0.0
        if rs == 0.0:
            node[group] = a[s]
            continue
        for g in group:
            t = float(frac[g])
            if t == prev_t:
                node[g] = prev_node
                continue
            if t == 1.0:
                node[g] = b[s]
                continue
            pieces.append((prev_node, next_node, rs * (t - prev_t)))
            prev_node, prev_t = next_node, t
            node[g] = next_node
            next_node += 1
        pieces.append((prev_node, int(b[s]), rs * (1.0 - prev_t)))
    return node, pieces, next_node


def expand(net: CompiledNetwork, loc: Location) -> tuple[Netlist, IntArray, IntArray]:
    """Insert trains; returns the netlist and each train's catenary and rail node.

    Unfed trains carry no current: they are attached to their segments' first nodes
    without splitting anything.
    """
    fed = np.flatnonzero(loc.fed)
    cat_all = net.seg_cat_a[loc.segment].copy()
    rail_all = net.seg_rail_a[loc.segment].copy()
    loc = Location(loc.segment[fed], loc.fraction[fed], loc.fed[fed], loc.component[fed])
    seg_has = np.zeros((2, net.seg_x0.size), bool)
    seg_has[0, loc.segment] = True
    seg_has[1, loc.segment] = True
    drop = np.zeros(net.branch_a.size, bool)
    for kind in (0, 1):
        br = net.seg_branch[kind][seg_has[kind]]
        drop[br[br >= 0]] = True
    cat, pcat, nxt = _split(
        loc.segment,
        loc.fraction,
        a=net.seg_cat_a,
        b=net.seg_cat_b,
        r=net.seg_cat_r,
        next_node=net.n_nodes,
    )
    rail, prail, nxt = _split(
        loc.segment,
        loc.fraction,
        a=net.seg_rail_a,
        b=net.seg_rail_b,
        r=net.seg_rail_r,
        next_node=nxt,
    )
    keep = ~drop
    pa = [p[0] for p in pcat + prail]
    pb = [p[1] for p in pcat + prail]
    pr = [p[2] for p in pcat + prail]
    pk = [0] * len(pcat) + [1] * len(prail)
    comp = np.empty(nxt, np.int64)
    comp[: net.n_nodes] = net.node_component
    # a new node belongs to the component of its segment
    comp[cat[cat >= net.n_nodes]] = net.node_component[
        net.seg_cat_a[loc.segment[cat >= net.n_nodes]]
    ]
    comp[rail[rail >= net.n_nodes]] = net.node_component[
        net.seg_rail_a[loc.segment[rail >= net.n_nodes]]
    ]
    cat_all[fed], rail_all[fed] = cat, rail
    cat, rail = cat_all, rail_all
    netlist = Netlist(
        n_nodes=nxt,
        node_component=comp,
        br_a=np.concatenate((net.branch_a[keep], np.array(pa, np.int64))),
        br_b=np.concatenate((net.branch_b[keep], np.array(pb, np.int64))),
        br_r=np.concatenate((net.branch_r[keep], np.array(pr, np.float64))),
        br_kind=np.concatenate((net.branch_kind[keep], np.array(pk, np.int64))),
        elem_p=np.concatenate((net.src_p, cat)),
        elem_n=np.concatenate((net.src_n, rail)),
        n_sources=net.n_sources,
    )
    return netlist, cat, rail


def check_kcl(
    netlist: Netlist, v: FloatArray, elem_i: FloatArray, *, floor_a: float = 1.0
) -> float:
    """Largest node current mismatch, relative to the largest current (at least ``floor_a``)."""
    br_i = (v[netlist.br_a] - v[netlist.br_b]) / netlist.br_r
    out = np.zeros(netlist.n_nodes)
    np.add.at(out, netlist.br_a, br_i)
    np.add.at(out, netlist.br_b, -br_i)
    np.add.at(out, netlist.elem_p, elem_i)
    np.add.at(out, netlist.elem_n, -elem_i)
    scale = max(
        float(np.max(np.abs(elem_i), initial=0.0)),
        float(np.max(np.abs(br_i), initial=0.0)),
        floor_a,
    )
    return float(np.max(np.abs(out), initial=0.0)) / scale


def power_balance(
    netlist: Netlist, v: FloatArray, elem_i: FloatArray
) -> tuple[float, float, float]:
    """(catenary losses, rail losses, element power sum + losses) from node voltages.

    The third value is zero for a consistent solution: element powers (consumer
    frame, sources negative) plus the dissipation in every resistive branch.
    """
    dv = v[netlist.br_a] - v[netlist.br_b]
    loss = dv * dv / netlist.br_r
    cat = float(loss[netlist.br_kind == 0].sum())
    rail = float(loss[netlist.br_kind == 1].sum())
    u = v[netlist.elem_p] - v[netlist.elem_n]
    return cat, rail, float(np.sum(u * elem_i)) + cat + rail
