"""Result of one power solve, as arrays in the order of the input tables.

External sign conventions (docs/units.md): train power and current > 0 consuming
(< 0 regenerating into the line); substation power and current > 0 delivered to
the line; storage power and current > 0 discharging into the line.
"""

from __future__ import annotations

from dataclasses import dataclass

from netsim.power.tables import BoolArray, FloatArray, IntArray

__all__ = ["PowerResult"]

TRAIN_STATUS = ("free", "curtailed", "curtailed", "unfed")


@dataclass(slots=True)  # read-only by convention: frozen cost 4 us a step to build, this 1
class PowerResult:
    converged: bool
    iterations: int  # Newton iterations summed over the active-set passes
    status: str  # "ok", "voltage_collapse", "not_converged"
    message: str
    max_load_factor: float  # 1.0 when feasible; < 1 on voltage collapse (traction scaled)
    # trains
    train_voltage_v: FloatArray
    train_current_a: FloatArray
    train_power_w: FloatArray  # delivered (> 0) or accepted by the line (< 0)
    train_requested_w: FloatArray  # what the train asked for at the pantograph
    train_curtailed_w: FloatArray  # regeneration burned on board (>= 0) for the voltage limit
    train_onboard_w: FloatArray  # regeneration absorbed by on-board storage (>= 0)
    train_limited: BoolArray  # traction reduced by the low-voltage limitation
    train_mode: IntArray  # laws.T_* codes
    train_component: IntArray  # section of each train (-1 if unfed)
    train_cat_v: FloatArray  # catenary / rail potentials (section reference = 0)
    train_rail_v: FloatArray
    # sources: substations first, then storage (see PowerSolver.n_substations)
    source_voltage_v: FloatArray
    source_current_a: FloatArray  # > 0 delivered to the line
    source_power_w: FloatArray  # > 0 delivered to the line
    source_mode: IntArray  # laws.S_* codes
    node_voltage_v: FloatArray  # potentials of the compiled network's nodes
    losses_catenary_w: float
    losses_rail_w: float

    @property
    def losses_w(self) -> float:
        return self.losses_catenary_w + self.losses_rail_w
