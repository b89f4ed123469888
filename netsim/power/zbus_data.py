"""Data records of the fast path (:mod:`netsim.power.zbus`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from netsim.power import kernel
from netsim.power.newton import NewtonOutcome
from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import Location

if TYPE_CHECKING:
    from netsim.power.zbus import FastCore

__all__ = ["Elim", "FastSolution", "FastStep", "LazyStep"]


@dataclass
class FastSolution:
    src_u: FloatArray
    src_i: FloatArray
    tr_u: FloatArray  # fed trains only, in the order given
    tr_i: FloatArray
    vf: FloatArray  # fixed-node voltages
    outcome: NewtonOutcome
    cat_v: FloatArray  # catenary / rail potential at each fed train
    rail_v: FloatArray
    #: False for the Woodbury and compensated formulations (their answers are verified)
    exact: bool = True


@dataclass
class Elim:
    """Linear compensators of one mode set: c = alpha + beta*u_c, u_c = g - m Z_ct i_t."""

    alpha: FloatArray
    beta: FloatArray
    m: FloatArray
    g: FloatArray


@dataclass
class FastStep:
    """Mode-independent per-step data of the fast path (trains inserted in the base network)."""

    idx: IntArray  # (m, 4) catenary a, b and rail a, b nodes of each train's segment
    wt: FloatArray  # (m, 4) interpolation weights (rail ones negative)
    y: FloatArray  # (n_nodes, m) = Zf W^T: node voltage per unit train current
    z: FloatArray  # (m, m) train transfer impedances, local same-segment terms included
    local: FloatArray  # (m, m) local terms only (catenary + rail)
    rail_share: FloatArray  # rail part of each train segment's local resistance
    u0: FloatArray  # open-circuit voltage at each train
    v0: FloatArray  # base node voltages without trains
    loc: Location


class LazyStep:
    """Prepared trains of one step, computed on first use for each impedance matrix."""

    def __init__(self, core: FastCore, loc: Location, v0: FloatArray) -> None:
        self.core, self.loc, self.v0 = core, loc, v0
        self._steps: dict[int, FastStep] = {}
        self._geometry: kernel.Geometry | None = None

    def geometry(self) -> kernel.Geometry:
        """Mode- and matrix-independent train data of the step (kernel inputs), computed once."""
        if self._geometry is None:
            core = self.core
            self._geometry = kernel.geometry(
                core.seg_nodes, core.seg_r_sum, core.seg_rail_share, self.loc
            )
        return self._geometry

    def get(self, zf: FloatArray, v0: FloatArray) -> FastStep:
        step = self._steps.get(id(zf))
        if step is None:
            step = self.core.prepare(self.loc, v0, zf)
            self._steps[id(zf)] = step
        return step
