"""Regenerating trains at one electrical point share one voltage limit.

Two trains at exactly the same point, both regenerating and both held at the same
maximum voltage, are two ideal voltage sources in parallel: their total is
determined, their split is not (the nodal system is singular). The solver merges
them into one element (the *leader* carries the summed power, the others none)
and splits the leader's result pro rata to the trains' requested regeneration.
Consuming trains need no merging (constant-power loads in parallel are regular).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from netsim.power import rules as R
from netsim.power.result import PowerResult
from netsim.power.tables import FloatArray, IntArray, f64, i64
from netsim.power.topology import CompiledNetwork, Location

__all__ = ["merge_colocated", "split_colocated"]


def merge_colocated(
    net: CompiledNetwork, loc: Location, line_p: FloatArray, max_voltage_v: FloatArray
) -> tuple[FloatArray, IntArray] | None:
    """Merged powers and each train's leader, or None when no two regenerating trains coincide.

    Trains coincide when they sit at one electrical point: the same catenary and rail node
    (at a segment end, possibly on different tracks merged by a tie) or the same fraction of
    the same segment.
    """
    cat_a, cat_b = net.locate_arrays[6], i64(net.seg_cat_b)
    if R.distinct_regen(f64(line_p), i64(loc.segment), f64(loc.fraction), cat_b, cat_a):
        return None  # the common case: no two regenerating trains at one point
    regen = np.flatnonzero(line_p < 0.0)
    seg, frac = loc.segment[regen], loc.fraction[regen]
    end = frac == 1.0
    at_node = (frac == 0.0) | end
    cat = np.where(end, net.seg_cat_b[seg], net.seg_cat_a[seg])
    rail = np.where(end, net.seg_rail_b[seg], net.seg_rail_a[seg])
    key1 = np.where(at_node, cat, -1 - seg).astype(np.float64)
    key2 = np.where(at_node, rail.astype(np.float64), frac)
    vmax = max_voltage_v[regen]
    order = np.lexsort((vmax, key2, key1))
    same = (np.diff(key1[order]) == 0) & (np.diff(key2[order]) == 0) & (np.diff(vmax[order]) == 0)
    if not same.any():
        return None
    group_start = np.concatenate(([True], ~same))
    first_of = order[np.flatnonzero(group_start)[np.cumsum(group_start) - 1]]
    lead = np.empty(regen.size, np.int64)
    lead[order] = first_of
    leader = np.arange(line_p.size)
    leader[regen] = regen[lead]
    merged = np.where(line_p < 0.0, 0.0, line_p)
    np.add.at(merged, leader[regen], line_p[regen])
    return merged, leader


def split_colocated(res: PowerResult, line_p: FloatArray, leader: IntArray) -> PowerResult:
    """Give each train its pro-rata share of its leader's current, power and curtailment."""
    regen = line_p < 0.0
    total = np.zeros(line_p.size)
    np.add.at(total, leader[regen], line_p[regen])
    share = np.where(regen, line_p / np.where(total[leader] != 0.0, total[leader], 1.0), 1.0)
    idx = np.where(regen, leader, np.arange(line_p.size))

    def spread(values: FloatArray) -> FloatArray:
        return np.where(regen, values[idx] * share, values)

    return replace(
        res,
        train_voltage_v=res.train_voltage_v[idx],
        train_current_a=spread(res.train_current_a),
        train_power_w=spread(res.train_power_w),
        train_curtailed_w=spread(res.train_curtailed_w),
        train_mode=res.train_mode[idx],
        train_cat_v=res.train_cat_v[idx],
        train_rail_v=res.train_rail_v[idx],
    )
