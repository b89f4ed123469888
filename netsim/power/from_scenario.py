"""Compile a power supply (the scenario schema) to the solver's element tables.

The one compile of power elements: ``network_tables(line, supply)`` for a scenario, and
``supply_network(track_lengths, nominal, supply)`` for a snapshot (whose tracks each have
their own length). Elements with ``in_service: false`` are left out of the tables (a
substation out of service does not feed, a storage unit is absent, a post does not tie)
and listed in ``ScenarioNetwork.out_of_service``.

``train_limitation`` is the one owner of the low-voltage traction limitation: each
train's own table (rolling stock, or a snapshot train) or else the supply's rule.
Voltage defaults follow EN 50163 by nominal voltage (../shared/notes/dc-traction-power.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from netsim.power.limitation import Limitation
from netsim.power.tables import (
    OCV_CONSTANT,
    OCV_SQRT,
    OCV_TABLE,
    ConductorTable,
    FeedTable,
    FloatArray,
    GapTable,
    NetworkTables,
    StorageTable,
    TieTable,
)
from netsim.scenario.line import Line
from netsim.scenario.power_supply import PowerSupply, Storage
from netsim.scenario.tables import CurrentLimitTable

__all__ = [
    "EN50163_UMIN1_UMAX2_V",
    "ScenarioNetwork",
    "VoltageLimits",
    "en50163_limits",
    "network_tables",
    "supply_network",
    "train_limitation",
    "train_max_voltage",
    "voltage_limits",
]

KWH_J = 3.6e6

#: EN 50163 (DC) by nominal voltage: (Umin1, Umax2). Other nominal voltages scale 3 kV's.
EN50163_UMIN1_UMAX2_V: dict[float, tuple[float, float]] = {
    3000.0: (2000.0, 3900.0),
    1500.0: (1000.0, 1950.0),
    750.0: (500.0, 1000.0),
}

Table = tuple[tuple[float, ...], tuple[float, ...]]


def en50163_limits(nominal_voltage_v: float) -> tuple[float, float]:
    """(Umin1, Umax2) of EN 50163 for a DC nominal voltage; other voltages scale 3 kV's."""
    return EN50163_UMIN1_UMAX2_V.get(
        float(nominal_voltage_v), (nominal_voltage_v * 2.0 / 3.0, nominal_voltage_v * 1.3)
    )


@dataclass(frozen=True)
class VoltageLimits:
    """The voltage limits in force for trains without their own.

    ``max_voltage_v``: regeneration limit. Low-voltage limitation (when
    ``low_voltage_limitation``): ``table`` if given, else the ramp from no power at
    ``zero_power_voltage_v`` to full power at ``min_voltage_v``.
    """

    nominal_voltage_v: float
    max_voltage_v: float
    min_voltage_v: float
    zero_power_voltage_v: float
    low_voltage_limitation: bool = True
    table: Table | None = None

    def default_table(self) -> Table:
        """The supply's rule as a table (``((0,), (1,))``: no limitation)."""
        if not self.low_voltage_limitation:
            return ((0.0,), (1.0,))
        if self.table is not None:
            return self.table
        return ((self.zero_power_voltage_v, self.min_voltage_v), (0.0, 1.0))


def voltage_limits(supply: PowerSupply, nominal_voltage_v: float) -> VoltageLimits:
    """The supply's limits with EN 50163 defaults (Umax2, Umin1, nominal / 3)."""
    umin1, umax2 = en50163_limits(nominal_voltage_v)
    tab = supply.traction_current_limitation
    return VoltageLimits(
        nominal_voltage_v=nominal_voltage_v,
        max_voltage_v=supply.max_voltage_v if supply.max_voltage_v is not None else umax2,
        min_voltage_v=supply.min_voltage_v if supply.min_voltage_v is not None else umin1,
        zero_power_voltage_v=(
            supply.zero_power_voltage_v
            if supply.zero_power_voltage_v is not None
            else nominal_voltage_v / 3.0
        ),
        low_voltage_limitation=supply.low_voltage_limitation,
        table=None if tab is None else (tuple(tab.voltage_v), tuple(tab.power_fraction)),
    )


@dataclass(frozen=True)
class ScenarioNetwork:
    """A compiled power supply: the solver's tables and what the caller needs besides."""

    tables: NetworkTables
    conductor_of_track: dict[str, int]  # conductor index (row of tables.conductors) per track
    limits: VoltageLimits
    out_of_service: tuple[str, ...]  # ids left out of the tables (in_service: false)

    @property
    def max_voltage_v(self) -> float:
        """The regeneration limit for trains without their own."""
        return self.limits.max_voltage_v


def network_tables(line: Line, supply: PowerSupply) -> ScenarioNetwork:
    """A scenario's power supply for the solver (every track spans the line)."""
    lengths = dict.fromkeys(line.track_ids(), line.length_m)
    return supply_network(lengths, line.electrification.nominal_voltage_v, supply)


def _f(values: Sequence[float | None], default: float) -> FloatArray:
    return np.array([default if v is None else v for v in values], np.float64)


def supply_network(
    track_lengths: Mapping[str, float], nominal_voltage_v: float, supply: PowerSupply
) -> ScenarioNetwork:
    """Compile a cross-checked power supply; ``track_lengths`` in m by track id."""
    cs = supply.conductors
    cidx = {c.track: k for k, c in enumerate(cs)}
    conductors = ConductorTable(
        tuple(c.track for c in cs),
        _f([track_lengths[c.track] for c in cs], 0.0),
        _f([c.catenary_resistance_ohm_per_km / 1000.0 for c in cs], 0.0),
        _f([c.rail_resistance_ohm_per_km / 1000.0 for c in cs], 0.0),
    )
    ss = [s for s in supply.substations if s.in_service]
    subs = FeedTable(
        tuple(s.id for s in ss),
        _f([s.chainage_m for s in ss], 0.0),
        tuple(tuple(cidx[t] for t in s.tracks) for s in ss),
        _f([s.no_load_voltage_v for s in ss], 0.0),
        _f([s.internal_resistance_ohm for s in ss], 0.0),
        np.array([s.type == "reversible" for s in ss], bool),
        _f([s.current_limit_a for s in ss], math.inf),
        _f([s.return_current_limit_a for s in ss], math.inf),
        _f([s.inverter_voltage_v for s in ss], math.nan),
    )
    pp = [p for p in supply.paralleling_posts if p.in_service]
    ties = TieTable(
        tuple(p.id for p in pp),
        _f([p.chainage_m for p in pp], 0.0),
        tuple(tuple(cidx[t] for t in p.tracks) for p in pp),
        _f([p.resistance_ohm for p in pp], 0.0),
        _f([p.rail_resistance_ohm for p in pp], 0.0),
        np.array([p.bond_rails for p in pp], bool),
    )
    gaps = GapTable(
        np.array([cidx[g.track] for g in supply.section_gaps], np.int64),
        _f([g.chainage_m for g in supply.section_gaps], 0.0),
    )
    storage = _storage_table([s for s in supply.storage if s.in_service], cidx)
    out = tuple(
        e.id
        for group in (supply.substations, supply.storage, supply.paralleling_posts)
        for e in group
        if not e.in_service
    )
    return ScenarioNetwork(
        NetworkTables(conductors, subs, ties, gaps, storage),
        cidx,
        voltage_limits(supply, nominal_voltage_v),
        out,
    )


_OCV_KIND = {"thevenin": OCV_CONSTANT, "battery": OCV_TABLE, "supercapacitor": OCV_SQRT}


def _ocv_v(s: Storage) -> float:
    """OCV_CONSTANT: the voltage (a converter thevenin without one: its charge threshold);
    OCV_SQRT: the voltage at SOC 1; OCV_TABLE: unused."""
    if s.technology == "supercapacitor":
        return s.rated_voltage_v or 0.0
    if s.open_circuit_voltage_v is not None:
        return s.open_circuit_voltage_v
    return s.control.charge_above_v if s.control.mode == "converter" else 0.0


def _limits(st: Sequence[Storage], own: str, both: str) -> list[float | None]:
    """A directional limit, else the one for both directions (e.g. ``max_power_w``)."""
    out = []
    for s in st:
        v = getattr(s, own)
        out.append(v if v is not None else getattr(s, both))
    return out


def _storage_table(st: Sequence[Storage], cidx: Mapping[str, int]) -> StorageTable:
    conv = [s.control if s.control.mode == "converter" else None for s in st]
    cap = [s.capacity_kwh * KWH_J if s.capacity_kwh and s.technology != "thevenin" else None
           for s in st]  # fmt: skip
    ocv = [s.open_circuit_voltage for s in st]
    return StorageTable(
        ids=tuple(s.id for s in st),
        position_m=_f([s.chainage_m for s in st], 0.0),
        conductors=tuple(tuple(cidx[t] for t in s.tracks) for s in st),
        series_resistance_ohm=_f([s.series_resistance_ohm for s in st], 0.0),
        parallel_resistance_ohm=_f([s.parallel_resistance_ohm for s in st], math.inf),
        converter=np.array([c is not None for c in conv], bool),
        ocv_kind=np.array([_OCV_KIND[s.technology] for s in st], np.int64),
        open_circuit_voltage_v=_f([_ocv_v(s) for s in st], 0.0),
        ocv_soc=tuple(_f(list(t.soc) if t else [], 0.0) for t in ocv),
        ocv_voltage_v=tuple(_f(list(t.voltage_v) if t else [], 0.0) for t in ocv),
        capacity_j=_f(cap, math.inf),
        initial_soc=_f([s.soc_initial for s in st], 0.5),
        soc_min=_f([s.soc_min for s in st], 0.0),
        soc_max=_f([s.soc_max for s in st], 1.0),
        efficiency=_f([s.efficiency for s in st], 1.0),
        max_charge_power_w=_f(_limits(st, "max_charge_power_w", "max_power_w"), math.inf),
        max_discharge_power_w=_f(_limits(st, "max_discharge_power_w", "max_power_w"), math.inf),
        max_charge_current_a=_f(_limits(st, "max_charge_current_a", "max_current_a"), math.inf),
        max_discharge_current_a=_f(
            _limits(st, "max_discharge_current_a", "max_current_a"), math.inf
        ),
        charge_above_v=_f([c.charge_above_v if c else None for c in conv], 0.0),
        discharge_below_v=_f([c.discharge_below_v if c else None for c in conv], 0.0),
    )


def train_limitation(
    tables_per_train: Sequence[CurrentLimitTable | None],
    supply_rule: VoltageLimits | ScenarioNetwork,
) -> Limitation:
    """Per-train low-voltage limitation: a train's own table, else the supply's rule.

    The one owner of the limitation (docs/power.md). Trains sharing a table (one rolling
    stock) share a row: the tables are stacked once and indexed, so calling this once per
    run (or whenever the set of trains changes) is cheap.
    """
    limits = supply_rule.limits if isinstance(supply_rule, ScenarioNetwork) else supply_rule
    default = limits.default_table()
    if not limits.low_voltage_limitation:
        return Limitation.none(len(tables_per_train))
    rows: list[Table] = [default]
    row_of: dict[int, int] = {}
    index = np.zeros(len(tables_per_train), np.int64)
    for k, tab in enumerate(tables_per_train):
        if tab is None:
            continue
        key = id(tab)
        if key not in row_of:
            row_of[key] = len(rows)
            rows.append((tuple(tab.voltage_v), tuple(tab.power_fraction)))
        index[k] = row_of[key]
    return Limitation.from_tables(rows).take(index)


def train_max_voltage(
    per_train_v: Sequence[float | None], supply_rule: VoltageLimits | ScenarioNetwork
) -> FloatArray:
    """Per-train regeneration limit: a train's own, else the supply's ``max_voltage_v``."""
    limits = supply_rule.limits if isinstance(supply_rule, ScenarioNetwork) else supply_rule
    return _f(per_train_v, limits.max_voltage_v)
