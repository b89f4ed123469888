"""Physics checks of a solution, independent of the path that produced it.

The compiled network is expanded again into the full nodal netlist (trains
inserted) and the reported potentials and element currents are checked against
Kirchhoff's current law at every node and against the power balance (element
powers + dissipation of every resistive branch = 0). Used after every solve in
the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.power import laws as L
from netsim.power.netlist import Netlist, check_kcl, expand, power_balance
from netsim.power.result import PowerResult
from netsim.power.solver import PowerSolver
from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import locate

__all__ = ["CheckReport", "check_result", "node_state"]


@dataclass(frozen=True)
class CheckReport:
    kcl_relative: float  # worst node current mismatch / largest element current
    balance_relative: float  # |sources - loads - losses| / throughput (at least 1 A x max voltage)
    losses_w: float  # from branch currents

    def ok(self, tol: float = 1e-9) -> bool:
        return self.kcl_relative <= tol and self.balance_relative <= tol


def node_state(
    solver: PowerSolver, res: PowerResult, conductor: IntArray, position_m: FloatArray
) -> tuple[FloatArray, FloatArray, Netlist]:
    """Potentials of every node of the full netlist and element currents (consumer frame)."""
    net = solver.net
    loc = locate(net, np.asarray(conductor, np.int64), np.asarray(position_m, np.float64))
    netlist, cat, rail = expand(net, loc)
    v = np.zeros(netlist.n_nodes)
    v[: net.n_nodes] = res.node_voltage_v
    fed = res.train_mode != L.T_UNFED
    v[cat[fed]] = res.train_cat_v[fed]
    v[rail[fed]] = res.train_rail_v[fed]
    elem_i = np.concatenate((-res.source_current_a, res.train_current_a))
    return v, elem_i, netlist


def check_result(
    solver: PowerSolver, res: PowerResult, conductor: IntArray, position_m: FloatArray
) -> CheckReport:
    """KCL and power balance of ``res`` on the independently expanded netlist."""
    v, elem_i, netlist = node_state(solver, res, conductor, position_m)
    sp = solver.storage.source_params(solver.net.tables.substations)
    # currents are resolved to about 1e-13 of the sources' short-circuit currents (Newton
    # tolerance): below 1e-3 of the largest of those there is nothing to measure
    floor = max(1e-3 * float(np.max(np.abs(sp.e_v / sp.r_ohm), initial=1.0)), 1.0)
    kcl = check_kcl(netlist, v, elem_i, floor_a=floor)
    cat, rail, err = power_balance(netlist, v, elem_i)
    u = v[netlist.elem_p] - v[netlist.elem_n]
    throughput = float(np.sum(np.abs(u * elem_i))) + cat + rail
    v_max = float(np.max(np.abs(u), initial=1.0))
    return CheckReport(kcl, abs(err) / max(throughput, floor * v_max), cat + rail)
