"""The line voltage along every track at fixed spacing, from one solve.

Between the nodes of the solved network (fixed nodes at substations, ties, gaps, track
ends; and the trains) the conductors carry no load, so the catenary-to-rail voltage is
linear in chainage: the profile interpolates the node and train voltages.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.engine.model import RunModel
from netsim.power.result import PowerResult
from netsim.power.topology import CompiledNetwork

__all__ = ["VoltageProfile"]

FloatArray = NDArray[np.float64]


class VoltageProfile:
    def __init__(self, net: CompiledNetwork, model: RunModel, *, spacing_m: float) -> None:
        assert model.power is not None
        length = model.scenario.line.length_m
        k = max(int(np.ceil(length / spacing_m)), 1)
        self.chainage_m = np.linspace(0.0, length, k + 1)
        self.net = net
        self.track_conductor = model.power.conductor_of_track
        self.segments = [
            np.arange(net.seg_first[c], net.seg_first[c + 1]) for c in range(net.seg_first.size - 1)
        ]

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
        """Per track: the chainages (sorted) and voltages of the solved nodes and trains on
        it, between which the voltage is linear (empty for a track without conductor)."""
        net, vf = self.net, res.node_voltage_v
        out: list[tuple[FloatArray, FloatArray]] = []
        for c in self.track_conductor:
            if c < 0:
                out.append((np.zeros(0), np.zeros(0)))
                continue
            seg = self.segments[c]
            xs = np.concatenate((net.seg_x0[seg], net.seg_x1[seg[-1:]]))
            cat = np.concatenate((net.seg_cat_a[seg], net.seg_cat_b[seg[-1:]]))
            rail = np.concatenate((net.seg_rail_a[seg], net.seg_rail_b[seg[-1:]]))
            vs = vf[cat] - vf[rail]
            on = conductor == c
            if on.any():
                xs = np.concatenate((xs, chainage_m[on]))
                vs = np.concatenate((vs, res.train_voltage_v[on]))
            order = np.argsort(xs, kind="stable")
            out.append((xs[order], vs[order]))
        return out
