"""The line voltage along every track at fixed spacing, from one solve.

Between the nodes of the solved network (fixed nodes at substations, ties, gaps, track
ends; and the trains) the conductors carry no load, so the catenary-to-rail voltage is
linear in chainage: the profile interpolates the node and train voltages.

``line_points`` is that rule on plain arrays (the network's fixed nodes along each track
as a ``LineGeometry``, the node voltages, the trains' conductors, chainages and
voltages): the engine's profile uses it, and so does the live service's line process,
which gets the geometry once and the arrays each step (``netsim.service.line_process``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from netsim.engine.model import RunModel
    from netsim.power.result import PowerResult
    from netsim.power.topology import CompiledNetwork

__all__ = ["LineGeometry", "VoltageProfile", "line_points"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True)
class LineGeometry:
    """The solved network's fixed nodes along each track: the track's conductor (−1:
    none), and per track the nodes' chainages and their catenary and rail node indices
    (empty for a track without conductor)."""

    track_conductor: IntArray
    chainage_m: tuple[FloatArray, ...]
    catenary_node: tuple[IntArray, ...]
    rail_node: tuple[IntArray, ...]

    @classmethod
    def of(cls, net: CompiledNetwork, track_conductor: IntArray) -> LineGeometry:
        xs: list[FloatArray] = []
        cat: list[IntArray] = []
        rail: list[IntArray] = []
        for c in track_conductor:
            if c < 0:
                xs.append(np.zeros(0))
                cat.append(np.zeros(0, np.intp))
                rail.append(np.zeros(0, np.intp))
                continue
            seg = np.arange(net.seg_first[c], net.seg_first[c + 1])
            xs.append(np.concatenate((net.seg_x0[seg], net.seg_x1[seg[-1:]])))
            cat.append(np.concatenate((net.seg_cat_a[seg], net.seg_cat_b[seg[-1:]])))
            rail.append(np.concatenate((net.seg_rail_a[seg], net.seg_rail_b[seg[-1:]])))
        return cls(np.asarray(track_conductor), tuple(xs), tuple(cat), tuple(rail))


def line_points(
    geometry: LineGeometry,
    node_voltage_v: FloatArray,
    conductor: IntArray,
    chainage_m: FloatArray,
    train_voltage_v: FloatArray,
) -> list[tuple[FloatArray, FloatArray]]:
    """Per track: the chainages (sorted) and voltages of the solved nodes and trains on it,
    between which the voltage is linear (empty for a track without conductor); the trains
    given by conductor, chainage and pantograph voltage."""
    out: list[tuple[FloatArray, FloatArray]] = []
    for t, c in enumerate(geometry.track_conductor):
        if c < 0:
            out.append((np.zeros(0), np.zeros(0)))
            continue
        xs = geometry.chainage_m[t]
        vs = node_voltage_v[geometry.catenary_node[t]] - node_voltage_v[geometry.rail_node[t]]
        on = conductor == c
        if on.any():
            xs = np.concatenate((xs, chainage_m[on]))
            vs = np.concatenate((vs, train_voltage_v[on]))
        order = np.argsort(xs, kind="stable")
        out.append((xs[order], vs[order]))
    return out


class VoltageProfile:
    def __init__(self, net: CompiledNetwork, model: RunModel, *, spacing_m: float) -> None:
        assert model.power is not None
        length = model.scenario.line.length_m
        k = max(int(np.ceil(length / spacing_m)), 1)
        self.chainage_m = np.linspace(0.0, length, k + 1)
        self.net = net
        self.track_conductor = model.power.conductor_of_track
        self.geometry = LineGeometry.of(net, self.track_conductor)

    def evaluate(
        self, res: PowerResult, conductor: NDArray[np.intp], chainage_m: FloatArray
    ) -> FloatArray:
        """Shape (n_tracks, n_points): line voltage, V (0 in an unfed section)."""
        out = np.zeros((self.track_conductor.size, self.chainage_m.size))
        for t, (xs, vs) in enumerate(self.points(res, conductor, chainage_m)):
            if xs.size:
                out[t] = np.interp(self.chainage_m, xs, vs)
        return out

    def points(
        self, res: PowerResult, conductor: NDArray[np.intp], chainage_m: FloatArray
    ) -> list[tuple[FloatArray, FloatArray]]:
        """``line_points`` of this solve: per track, the sorted chainages and voltages of
        the solved nodes and trains on it."""
        return line_points(
            self.geometry, res.node_voltage_v, conductor, chainage_m, res.train_voltage_v
        )
