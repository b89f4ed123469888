"""Compile element tables into a node/branch network, once per topology.

Node numbering: every conductor gets a catenary node and a rail node at each of
its points of interest (ends, feeds, ties, section gaps; a gap gives the
catenary two nodes, one each side). Zero-resistance connections - busbars, ties
with zero resistance, rails or catenaries with zero resistance per metre - are
merged exactly with a union-find, never modelled as tiny resistors. Connected
components of the resulting graph (resistive branches plus source elements) are
the electrically isolated sections; a section without any source is *unfed*.

Trains are not part of the compiled network: they are located on a catenary
segment and a rail segment per step (:func:`locate`).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from netsim.power.tables import BoolArray, FloatArray, IntArray, NetworkTables, f64, i64

__all__ = [
    "BRANCH_CATENARY",
    "BRANCH_RAIL",
    "CompiledNetwork",
    "Location",
    "compile_tables",
    "locate",
]

BRANCH_CATENARY = 0
BRANCH_RAIL = 1
SOURCE_SUBSTATION = 0
SOURCE_STORAGE = 1


class _UnionFind:
    def __init__(self) -> None:
        self.parent: list[int] = []

    def make(self) -> int:
        self.parent.append(len(self.parent))
        return len(self.parent) - 1

    def find(self, x: int) -> int:
        root = x
        while self.parent[root] != root:
            root = self.parent[root]
        while self.parent[x] != root:
            self.parent[x], x = root, self.parent[x]
        return root

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


@dataclass(frozen=True)
class CompiledNetwork:
    """The fixed network as arrays; see the module docstring."""

    tables: NetworkTables
    n_nodes: int
    branch_a: IntArray
    branch_b: IntArray
    branch_r: FloatArray
    branch_kind: IntArray  # BRANCH_CATENARY / BRANCH_RAIL
    # segments, all conductors concatenated; conductor c owns seg_first[c]:seg_first[c+1]
    seg_first: IntArray
    seg_x0: FloatArray
    seg_x1: FloatArray
    seg_cat_a: IntArray
    seg_cat_b: IntArray
    seg_cat_r: FloatArray
    seg_rail_a: IntArray
    seg_rail_b: IntArray
    seg_rail_r: FloatArray
    # sources: substations first, then storage
    src_p: IntArray
    src_n: IntArray
    n_substations: int
    seg_branch: IntArray  # (2, n_segments): branch of each catenary/rail segment, -1 if none
    seg_key0: FloatArray  # seg_x0 + cond_offset[conductor]: one sorted search key
    cond_offset: FloatArray
    node_component: IntArray
    node_cat_island: IntArray  # catenary islands: nodes joined by catenary branches only
    component_fed: BoolArray
    component_ref: IntArray  # reference (grounded) node per component, -1 if unfed

    @property
    def n_sources(self) -> int:
        return int(self.src_p.size)

    @property
    def n_components(self) -> int:
        return int(self.component_fed.size)

    @cached_property
    def locate_arrays(self) -> tuple[Any, ...]:
        """What ``rules.locate`` reads, contiguous int64/float64/bool (built once)."""
        return (
            i64(self.seg_first),
            *(f64(a) for a in (self.cond_offset, self.seg_key0, self.seg_x0, self.seg_x1)),
            *(i64(a) for a in (self.node_component, self.seg_cat_a, self.seg_rail_a)),
            np.ascontiguousarray(self.component_fed, np.bool_),
        )


#: chainages closer than this are the same point (one node)
POSITION_EPSILON_M = 1e-3


def _cluster(points: set[float]) -> list[float]:
    out: list[float] = []
    for x in sorted(points):
        if not out or x - out[-1] >= POSITION_EPSILON_M:
            out.append(x)
    return out


def _points(tables: NetworkTables) -> list[list[float]]:
    c = tables.conductors
    pts: list[set[float]] = [{0.0, float(length)} for length in c.length_m]
    for table in (tables.substations, tables.ties, tables.storage):
        for x, conds in zip(table.position_m, table.conductors, strict=True):
            for k in conds:
                pts[k].add(float(x))
    for k, x in zip(tables.gaps.conductor, tables.gaps.position_m, strict=True):
        pts[int(k)].add(float(x))
    return [_cluster(p) for p in pts]


def _snap(points: list[float], x: float) -> float:
    """The point of ``points`` (sorted) nearest to ``x`` (clustering keeps it within 1 mm)."""
    j = bisect.bisect_left(points, x)
    near = points[max(j - 1, 0) : j + 1]
    return min(near, key=lambda p: abs(p - x))


def compile_tables(tables: NetworkTables) -> CompiledNetwork:
    """Number nodes, merge zero-resistance connections, find sections."""
    uf = _UnionFind()
    pts = _points(tables)
    cond = tables.conductors
    gaps = {
        (int(k), _snap(pts[int(k)], float(x)))
        for k, x in zip(tables.gaps.conductor, tables.gaps.position_m, strict=True)
    }
    # raw nodes per conductor point: catenary left/right of the point and rail
    cat_l: list[list[int]] = []
    cat_r: list[list[int]] = []
    rail: list[list[int]] = []
    for k, p in enumerate(pts):
        cl, cr, rl = [], [], []
        for x in p:
            left = uf.make()
            cl.append(left)
            cr.append(uf.make() if (k, x) in gaps else left)
            rl.append(uf.make())
        cat_l.append(cl)
        cat_r.append(cr)
        rail.append(rl)
    raw_branches: list[tuple[int, int, float, int, int]] = []  # a, b, r, kind, segment or -1
    seg: dict[str, list[float]] = {n: [] for n in ("x0", "x1", "ca", "cb", "cr", "ra", "rb", "rr")}
    seg_first = [0]
    for k, p in enumerate(pts):
        for j in range(len(p) - 1):
            dx = p[j + 1] - p[j]
            rc, rr = float(cond.catenary_ohm_per_m[k]) * dx, float(cond.rail_ohm_per_m[k]) * dx
            for name, val in zip(
                seg,
                (p[j], p[j + 1], cat_r[k][j], cat_l[k][j + 1], rc, rail[k][j], rail[k][j + 1], rr),
                strict=True,
            ):
                seg[name].append(val)
            sid = len(seg["x0"]) - 1
            for a, b, r, kind in (
                (cat_r[k][j], cat_l[k][j + 1], rc, 0),
                (rail[k][j], rail[k][j + 1], rr, 1),
            ):
                if r == 0.0:
                    uf.union(a, b)
                else:
                    raw_branches.append((a, b, r, kind, sid))
        seg_first.append(len(seg["x0"]))

    def nodes_at(k: int, x: float, which: str) -> list[int]:
        j = bisect.bisect_left(pts[k], _snap(pts[k], x))
        if which == "rail":
            return [rail[k][j]]
        return sorted({cat_l[k][j], cat_r[k][j]})

    ties = tables.ties
    for t in range(len(ties.ids)):
        x, conds = float(ties.position_m[t]), ties.conductors[t]
        sides = [("cat", float(ties.catenary_resistance_ohm[t]), 0)]
        if ties.bond_rails[t]:
            sides.append(("rail", float(ties.rail_resistance_ohm[t]), 1))
        for which, r, kind in sides:
            attach = [n for k in conds for n in nodes_at(k, x, which)]
            if r == 0.0:
                for n in attach[1:]:
                    uf.union(attach[0], n)
            else:
                bus = uf.make()
                raw_branches.extend((n, bus, r, kind, -1) for n in attach)
    src_raw: list[tuple[int, int]] = []
    for table in (tables.substations, tables.storage):
        for x, conds in zip(table.position_m, table.conductors, strict=True):
            pos = [n for k in conds for n in nodes_at(k, float(x), "cat")]
            neg = [n for k in conds for n in nodes_at(k, float(x), "rail")]
            for n in pos[1:]:
                uf.union(pos[0], n)
            for n in neg[1:]:
                uf.union(neg[0], n)
            src_raw.append((pos[0], neg[0]))
    return _finish(
        tables, uf, raw_branches=raw_branches, seg=seg, seg_first=seg_first, src_raw=src_raw
    )


def _finish(
    tables: NetworkTables,
    uf: _UnionFind,
    *,
    raw_branches: list[tuple[int, int, float, int, int]],
    seg: dict[str, list[float]],
    seg_first: list[int],
    src_raw: list[tuple[int, int]],
) -> CompiledNetwork:
    roots = sorted({uf.find(i) for i in range(len(uf.parent))})
    number = {r: i for i, r in enumerate(roots)}

    def node(raw: float) -> int:
        return number[uf.find(int(raw))]

    kept = [
        (node(a), node(b), r, kind, s) for a, b, r, kind, s in raw_branches if node(a) != node(b)
    ]
    n_seg = len(seg["x0"])
    seg_branch = np.full((2, n_seg), -1, np.int64)  # [catenary|rail, segment] -> branch index
    for bi, (_, _, _, kind, s) in enumerate(kept):
        if s >= 0:
            seg_branch[kind, s] = bi
    ba = np.array([b[0] for b in kept], np.int64)
    bb = np.array([b[1] for b in kept], np.int64)
    sp = np.array([node(p) for p, _ in src_raw], np.int64)
    sn = np.array([node(n) for _, n in src_raw], np.int64)
    comp_uf = _UnionFind()
    for _ in roots:
        comp_uf.make()
    for a, b in [
        *zip(ba.tolist(), bb.tolist(), strict=True),
        *zip(sp.tolist(), sn.tolist(), strict=True),
    ]:
        comp_uf.union(a, b)
    comp_roots = sorted({comp_uf.find(i) for i in range(len(roots))})
    comp_number = {r: i for i, r in enumerate(comp_roots)}
    node_comp = np.array([comp_number[comp_uf.find(i)] for i in range(len(roots))], np.int64)
    isl_uf = _UnionFind()
    for _ in roots:
        isl_uf.make()
    for a, b, k in zip(ba.tolist(), bb.tolist(), [b_[3] for b_ in kept], strict=True):
        if k == 0:
            isl_uf.union(a, b)
    cat_island = np.array([isl_uf.find(i) for i in range(len(roots))], np.int64)
    fed = np.zeros(len(comp_roots), bool)
    ref = np.full(len(comp_roots), -1, np.int64)
    for n in sn.tolist():
        c = node_comp[n]
        if not fed[c]:
            fed[c] = True
            ref[c] = n
    i64 = np.int64
    first = np.array(seg_first, i64)
    offset = np.cumsum(np.concatenate(([0.0], tables.conductors.length_m + 1.0)))
    x0 = np.array(seg["x0"], np.float64)
    return CompiledNetwork(
        tables=tables,
        n_nodes=len(roots),
        branch_a=ba,
        branch_b=bb,
        branch_r=np.array([b[2] for b in kept], np.float64),
        branch_kind=np.array([b[3] for b in kept], i64),
        seg_first=first,
        seg_x0=x0,
        seg_x1=np.array(seg["x1"], np.float64),
        seg_cat_a=np.array([node(v) for v in seg["ca"]], i64),
        seg_cat_b=np.array([node(v) for v in seg["cb"]], i64),
        seg_cat_r=np.array(seg["cr"], np.float64),
        seg_rail_a=np.array([node(v) for v in seg["ra"]], i64),
        seg_rail_b=np.array([node(v) for v in seg["rb"]], i64),
        seg_rail_r=np.array(seg["rr"], np.float64),
        seg_branch=seg_branch,
        seg_key0=x0 + np.repeat(offset[:-1], np.diff(first)),
        cond_offset=offset,
        src_p=sp,
        src_n=sn,
        n_substations=len(tables.substations.ids),
        node_component=node_comp,
        node_cat_island=cat_island,
        component_fed=fed,
        component_ref=ref,
    )


@dataclass(frozen=True)
class Location:
    """Where trains sit: segment index and fraction along it (0 at x0, 1 at x1)."""

    segment: IntArray
    fraction: FloatArray
    fed: BoolArray
    component: IntArray


def locate(net: CompiledNetwork, conductor: IntArray, position_m: FloatArray) -> Location:
    """Find each train's segment (``rules.locate``); a train exactly at a gap is on its
    higher-chainage side."""
    from netsim.power.rules import locate as located  # (rules imports this module)

    _, seg, frac, comp, fed = located(net.locate_arrays, i64(conductor), f64(position_m))
    return Location(seg, frac, fed, comp)
