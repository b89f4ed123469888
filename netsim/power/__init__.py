"""Power: the DC traction power network, its nodal solver and the energy ledger.

Stepping API (used by the engine)::

    from netsim.power import EnergyLedger, PowerSolver, compile_network
    net = compile_network(tables)            # NetworkTables -> CompiledNetwork, once
    solver = PowerSolver(net)                # fast path up to 3000 nodes, else sparse
    ledger = EnergyLedger.for_network(net)
    for each step:
        res = solver.solve(conductor_idx, position_m, power_w, max_voltage_v=3900.0,
                           min_voltage_v=2000.0, zero_power_voltage_v=1000.0)
        ledger.add(res, dt_s, solver.advance(res, dt_s))

Snapshot API: :func:`netsim.power.snapshot.load_snapshot`,
:func:`netsim.power.snapshot.solve_snapshot_data`. See docs/power.md.
"""

from typing import TYPE_CHECKING

from netsim.lazy import lazy_attributes

if TYPE_CHECKING:
    from netsim.power.checks import CheckReport, check_result
    from netsim.power.ledger import EnergyLedger
    from netsim.power.result import PowerResult
    from netsim.power.solver import PowerSolver, compile_network
    from netsim.power.storage import StorageStep
    from netsim.power.tables import (
        ConductorTable,
        FeedTable,
        GapTable,
        NetworkTables,
        StorageTable,
        TieTable,
    )
    from netsim.power.topology import CompiledNetwork

#: where each public name lives: ``import netsim.power`` loads none of them (the compiled
#: kernels import numba, ~1 s); the first use of a name imports its module
_HOME = {
    "CheckReport": "checks",
    "check_result": "checks",
    "EnergyLedger": "ledger",
    "PowerResult": "result",
    "PowerSolver": "solver",
    "compile_network": "solver",
    "StorageStep": "storage",
    "ConductorTable": "tables",
    "FeedTable": "tables",
    "GapTable": "tables",
    "NetworkTables": "tables",
    "StorageTable": "tables",
    "TieTable": "tables",
    "CompiledNetwork": "topology",
}


__getattr__ = lazy_attributes(__name__, _HOME, globals())


__all__ = [
    "CheckReport",
    "CompiledNetwork",
    "ConductorTable",
    "EnergyLedger",
    "FeedTable",
    "GapTable",
    "NetworkTables",
    "PowerResult",
    "PowerSolver",
    "StorageStep",
    "StorageTable",
    "TieTable",
    "check_result",
    "compile_network",
]
