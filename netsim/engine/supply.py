"""The power supply as it is now, and its changes during a run (live what-if control).

``LiveSupply`` keeps which elements are in service and each storage unit's converter set
points; ``set_in_service`` and ``set_storage_control`` check a change against the
scenario (unknown element, a value out of range, the last substation switched off: a
``ValueError`` that says what is wrong, and nothing changed) and queue it. The engine
applies the queue at the start of its next step (``Engine.step``): the supply is
compiled again (``netsim.power.from_scenario``, the one compile of power elements), a
new solver starts cold, and ``PowerState.carried`` hands over what lives across steps
**by element id**: each substation's and storage unit's energy accounts (also of an
element now out of service, kept until it returns), and each storage unit's state of
charge (held while it is out).

Only elements compiled into the run can be switched: one ``in_service: false`` in the
scenario is absent from the run's record (its columns) and stays out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import ValidationError

from netsim.engine.model import RunModel
from netsim.engine.profile import VoltageProfile
from netsim.power.from_scenario import network_tables
from netsim.power.ledger import EnergyLedger
from netsim.power.solver import PowerSolver, compile_network
from netsim.power.tables import NetworkTables
from netsim.scenario.power_supply import SET_POINTS, ConverterControl, PowerSupply

__all__ = ["LiveSupply", "PowerState"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass
class PowerState:
    """What the engine solves with now: the compiled network's solver, its ledger and
    profile, and where each of its sources sits among the run's (``model.power``) ids."""

    tables: NetworkTables
    solver: PowerSolver
    ledger: EnergyLedger
    profile: VoltageProfile
    substation_pos: IntArray  # per source of this network: index in model.power.substation_ids
    storage_pos: IntArray
    complete: bool  # every element of the run is in this network, in the run's order

    @classmethod
    def first(cls, model: RunModel, *, method: str, spacing_m: float, n_trains: int) -> PowerState:
        assert model.power is not None
        tables = model.power.tables
        net = compile_network(tables)
        ledger = EnergyLedger.for_network(net, n_trains=n_trains)
        return cls._build(model, tables, PowerSolver(net, method=method), ledger, spacing_m)

    @classmethod
    def _build(
        cls,
        model: RunModel,
        tables: NetworkTables,
        solver: PowerSolver,
        ledger: EnergyLedger,
        spacing_m: float,
    ) -> PowerState:
        assert model.power is not None
        subs, sto = model.power.substation_ids, model.power.storage_ids
        sp = np.array([subs.index(s) for s in tables.substations.ids], np.intp)
        kp = np.array([sto.index(s) for s in tables.storage.ids], np.intp)
        complete = tables.substations.ids == subs and tables.storage.ids == sto
        profile = VoltageProfile(solver.net, model, spacing_m=spacing_m)
        return cls(tables, solver, ledger, profile, sp, kp, complete)

    def accounts(self) -> dict[str, FloatArray]:
        """Every source's accounts so far by id, those out of the network included
        (``EnergyLedger.source_accounts`` rows)."""
        t, led = self.tables, self.ledger
        now = led.source_accounts(t.substations.ids, t.storage.ids)
        return {**led.away_substations, **led.away_storage, **now}

    def carried(
        self, model: RunModel, tables: NetworkTables, *, soc: dict[str, float], spacing_m: float
    ) -> PowerState:
        """The state for the recompiled ``tables``: the ledger carried over by id, and each
        storage unit's state of charge from ``soc`` (by id, every unit's last)."""
        st = tables.storage
        initial = np.array([soc.get(s, st.initial_soc[j]) for j, s in enumerate(st.ids)])
        tables = dataclasses.replace(tables, storage=dataclasses.replace(st, initial_soc=initial))
        net = compile_network(tables)
        solver = PowerSolver(net, method=self.solver.method)
        old = (self.tables.substations.ids, self.tables.storage.ids)
        ledger = self.ledger.carried_to(net, old, (tables.substations.ids, st.ids))
        return PowerState._build(model, tables, solver, ledger, spacing_m)


class LiveSupply:
    """The run's supply with the changes asked for so far (see the module docstring)."""

    def __init__(self, model: RunModel) -> None:
        assert model.power is not None
        self.model = model
        self.supply: PowerSupply = model.scenario.power_supply
        self.substation_ids = model.power.substation_ids
        self.storage_ids = model.power.storage_ids
        self.in_service = dict.fromkeys(self.substation_ids + self.storage_ids, True)
        self.control = {s.id: s.control for s in self.supply.storage if s.id in self.storage_ids}
        self.pending = False

    def _known(self, element_id: object) -> str:
        if not isinstance(element_id, str):
            raise ValueError(f"element must be a string id, not {element_id!r}")
        if element_id not in self.in_service:
            fixed = self.model.power.out_of_service if self.model.power else ()
            why = " (out of service in the scenario: it stays out)" if element_id in fixed else ""
            known = ", ".join(self.substation_ids + self.storage_ids)
            raise ValueError(f"unknown element {element_id!r}{why}; known: {known}")
        return element_id

    def set_in_service(self, element_id: str, in_service: bool) -> None:
        eid = self._known(element_id)
        if not isinstance(in_service, bool):
            raise ValueError(f"in_service must be true or false, not {in_service!r}")
        feeding = [s for s in self.substation_ids if self.in_service[s] and s != eid]
        if eid in self.substation_ids and not in_service and not feeding:
            raise ValueError(f"{eid} is the last substation in service: it cannot be taken out")
        if self.in_service[eid] != in_service:
            self.in_service[eid] = in_service
            self.pending = True

    def set_storage_control(self, storage_id: str, set_points: dict[str, object]) -> None:
        sid = self._known(storage_id)
        if sid not in self.storage_ids:
            raise ValueError(f"{sid} is a substation, not a storage unit")
        now = self.control[sid]
        if not isinstance(now, ConverterControl):
            raise ValueError(f"{sid} is passive storage: it has no set points to change")
        if not set_points:
            raise ValueError(f"give at least one of {', '.join(SET_POINTS)}")
        for name, value in set_points.items():
            if name not in SET_POINTS:
                raise ValueError(f"unknown set point {name!r}; expected {', '.join(SET_POINTS)}")
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not ok or not math.isfinite(float(value)) or float(value) <= 0:  # type: ignore[arg-type]
                raise ValueError(f"{name} must be a positive number of volts, not {value!r}")
        try:
            new = ConverterControl.model_validate({**now.model_dump(), **set_points})
        except ValidationError as exc:
            raise ValueError("; ".join(e["msg"] for e in exc.errors())) from None
        if new != now:
            self.control[sid] = new
            self.pending = True

    def tables(self) -> NetworkTables:
        """The supply compiled as it is now (clears the pending flag)."""
        sup = self.supply
        on = self.in_service
        subs = [s.model_copy(update={"in_service": on.get(s.id, False)}) for s in sup.substations]
        sto = [
            s.model_copy(
                update={
                    "in_service": self.in_service.get(s.id, False),
                    "control": self.control.get(s.id, s.control),
                }
            )
            for s in sup.storage
        ]
        supply = sup.model_copy(update={"substations": subs, "storage": sto})
        self.pending = False
        return network_tables(self.model.scenario.line, supply).tables
