"""Independent cross-check of the power solver: export a snapshot to ngspice and read it back.

``snapshot_to_netlist`` compiles a power snapshot (the ``netsim power solve`` input, as a
plain dict) into a :class:`SpiceNetlist`; ``run_ngspice`` solves it with ngspice in batch
mode and returns a result dict of the same shape as ``solve_snapshot_data``;
``random_snapshot`` and ``max_deviations`` serve the cross-check on random networks.

How the non-smooth laws are handled (docs/power-crosscheck.md): ngspice only ever solves
*smooth* circuits. A source (substation, storage) is on one piece of its characteristic: a
Thevenin branch, open (a blocking diode, an idle converter), or a current or power source
at a limit; a regenerating train is a constant-power source I = P/V, or, when curtailed,
an ideal voltage source at its max_voltage_v, or open when all of it is curtailed. An
active-set loop in Python picks these pieces until every condition holds, so the answer is
exact up to ngspice's Newton tolerance, with no knee or smoothing error.

Modules: ``netlist`` (elements, state, netlist text), ``sources`` (the source pieces),
``compile`` (snapshot -> netlist),
``ngspice`` (one batch run), ``results`` (reading it back), ``activeset`` (the loop),
``cases`` (random snapshots, comparison).
"""

from __future__ import annotations

from typing import Any

from netsim.power.spice.activeset import run_ngspice
from netsim.power.spice.cases import max_deviations, random_snapshot
from netsim.power.spice.compile import snapshot_to_netlist
from netsim.power.spice.netlist import NGSPICE_OPTIONS, SpiceNetlist, SpiceState
from netsim.power.spice.ngspice import parse_ascii_raw

__all__ = [
    "NGSPICE_OPTIONS",
    "SpiceNetlist",
    "SpiceState",
    "max_deviations",
    "parse_ascii_raw",
    "random_snapshot",
    "run_ngspice",
    "snapshot_to_netlist",
    "solve_with_ngspice",
]


def solve_with_ngspice(data: dict[str, Any], *, timeout_s: float = 60.0) -> dict[str, Any]:
    """``snapshot_to_netlist`` then ``run_ngspice``: the independent twin of the solver."""
    return run_ngspice(snapshot_to_netlist(data), timeout_s)
