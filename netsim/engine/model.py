"""One compile step: a validated scenario → everything the step loop needs.

``compile_run(scenario)`` expands the timetable into vehicles (one per trip; a
circulation's unit turning at a terminus links two of them, ``turns``), compiles
their rolling stock into one fleet (a slot per vehicle), the line into a physics profile
and braking envelopes per (track, direction, rolling stock), and — unless the supply is
ideal — the power supply into the solver's tables with a track → conductor map and the
per-vehicle regeneration limits and low-voltage limitation tables.

One owner per rule in the coupled run: the power solver applies the low-voltage
limitation (the trains' tables are handed to it; the train physics has none of its own and
takes what the line delivered); on-board storage belongs
to the train physics (the solver is told there is none); the regeneration limit belongs
to the solver (``max_voltage_v`` per vehicle).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from netsim.errors import InputError
from netsim.scenario import Scenario, Trip, expand_trips, format_time
from netsim.scenario.rolling_stock import RollingStock
from netsim.scenario.schedule import Turn, circulation_turns
from netsim.traffic.envelope import EnvelopeSpec, SpeedEnvelopes, build_envelopes
from netsim.traffic.fleet import Fleet, compile_fleet
from netsim.traffic.line_profile import LineProfile, profile_from_line
from netsim.traffic.signals import SignalTable
from netsim.traffic.sumo.geometry import signal_points_m
from netsim.traffic.sumo.routes import trip_track

if TYPE_CHECKING:
    from netsim.power.limitation import Limitation
    from netsim.power.tables import NetworkTables

__all__ = ["PowerModel", "RunModel", "compile_run"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
KMH = 1.0 / 3.6


@dataclass(frozen=True)
class PowerModel:
    """The power supply as the solver sees it, and the vehicles' limits (by slot)."""

    tables: NetworkTables
    conductor_of_track: IntArray  # by track index; −1: track not electrified
    max_voltage_v: FloatArray  # per slot: regeneration limit at the pantograph
    limitation: Limitation  # per slot: low-voltage limitation tables
    substation_ids: tuple[str, ...]
    storage_ids: tuple[str, ...]
    out_of_service: tuple[str, ...]


@dataclass(frozen=True)
class RunModel:
    """Everything fixed about a run (built once)."""

    scenario: Scenario
    start_s: float
    end_s: float
    step_s: float
    trips: tuple[Trip, ...]
    turns: tuple[Turn, ...]  # the circulations' units turning between two of the trips
    vehicle_ids: tuple[str, ...]
    fleet: Fleet
    profile: LineProfile
    envelopes: SpeedEnvelopes
    envelope_row: IntArray  # per slot: row offset of its (track, direction, stock) envelope
    signals: SignalTable  # every block signal of the line (what the driver sees)
    track_ids: tuple[str, ...]
    track_of: IntArray  # per slot: the trip's track index
    direction: FloatArray  # per slot: +1 up, −1 down
    auxiliary_power_w: FloatArray  # per slot, as compiled (the engine masks the fleet's copy)
    nominal_voltage_v: float
    umin1_v: float
    umax2_v: float
    power: PowerModel | None  # None: ideal supply at nominal voltage (--no-power)


def _problem(field: str, message: str, source: str | None = None) -> InputError:
    return InputError.single(source, field, message)


def _stock(scenario: Scenario, trips: list[Trip], source: str | None) -> list[RollingStock]:
    stocks = []
    for trip in trips:
        if trip.units != 1:
            raise _problem(
                f"timetable.services.{trip.service}.units",
                "the engine runs single units only for now (units: 1)",
                source,
            )
        stocks.append(scenario.rolling_stock[trip.rolling_stock])
    return stocks


def compile_run(
    scenario: Scenario,
    *,
    start_s: float | None = None,
    end_s: float | None = None,
    step_s: float | None = None,
    power: bool = True,
    source: str | None = None,
) -> RunModel:
    """Compile ``scenario`` for a run over [start, end) with steps of ``step_s``;
    ``source`` (the scenario's file) is named in the errors."""
    sim = scenario.simulation
    t0 = sim.start if start_s is None else start_s
    t1 = sim.end if end_s is None else end_s
    dt = sim.step_s if step_s is None else step_s
    if not t1 > t0:
        raise _problem(
            "simulation.end",
            f"the run must end after it starts ({format_time(t0)}..{format_time(t1)})",
            source,
        )
    if not 0.0 < dt <= 10.0:
        raise _problem("simulation.step_s", f"step must be in (0, 10] s ({dt:g} given)", source)
    line = scenario.line
    trips = [t for t in expand_trips(scenario.timetable, line) if t0 <= t.departure_s < t1]
    if not trips:
        raise _problem(
            "timetable",
            f"no trip departs inside the simulated window {format_time(t0)}..{format_time(t1)}",
            source,
        )
    stocks = _stock(scenario, trips, source)
    ids = tuple(t.id for t in trips)
    fleet = compile_fleet(stocks, names=ids)
    track_ids = tuple(line.track_ids())
    try:
        track_of = np.array([trip_track(t, line) for t in trips], dtype=np.intp)
    except ValueError as exc:
        raise _problem("timetable.services", str(exc), source) from None
    track_name = [track_ids[k] for k in track_of]
    direction = np.array([1.0 if t.direction == "up" else -1.0 for t in trips])
    profile = profile_from_line(line, track=track_ids[0])
    keys: dict[tuple[str, float, str], int] = {}
    specs: list[EnvelopeSpec] = []
    rows = np.zeros(len(trips), dtype=np.intp)
    for k, (trip, tname) in enumerate(zip(trips, track_name, strict=True)):
        key = (tname, float(direction[k]), trip.rolling_stock)
        if key not in keys:
            rs = scenario.rolling_stock[trip.rolling_stock]
            keys[key] = len(specs)
            specs.append(
                EnvelopeSpec(
                    float(direction[k]),
                    rs.length_m,
                    rs.max_speed_kmh * KMH,
                    rs.braking.service_deceleration_m_per_s2,
                    rs.rotating_mass_factor,
                    limits=profile_from_line(line, track=tname).speed_limits,
                )
            )
        rows[k] = keys[key]
    envelopes = build_envelopes(profile, specs)
    nominal = line.electrification.nominal_voltage_v
    from netsim.power.from_scenario import en50163_limits

    umin1, umax2 = en50163_limits(nominal)
    power_model = _power_model(scenario, trips, track_ids, source) if power else None
    return RunModel(
        scenario=scenario,
        start_s=t0,
        end_s=t1,
        step_s=dt,
        trips=tuple(trips),
        turns=tuple(circulation_turns(scenario.timetable, trips)),
        vehicle_ids=ids,
        fleet=fleet,
        profile=profile,
        envelopes=envelopes,
        envelope_row=envelopes.row_offset(rows),
        signals=SignalTable.of([signal_points_m(line, k) for k in range(len(track_ids))]),
        track_ids=track_ids,
        track_of=track_of,
        direction=direction,
        auxiliary_power_w=fleet.auxiliary_power_w.copy(),
        nominal_voltage_v=nominal,
        umin1_v=umin1,
        umax2_v=umax2,
        power=power_model,
    )


def _power_model(
    scenario: Scenario, trips: list[Trip], track_ids: tuple[str, ...], source: str | None
) -> PowerModel:
    from netsim.power.from_scenario import network_tables, train_limitation, train_max_voltage

    net = network_tables(scenario.line, scenario.power_supply)
    missing = [t for t in track_ids if t not in net.conductor_of_track]
    if missing:
        raise _problem(
            "power_supply.conductors",
            f"track(s) {', '.join(missing)} have no conductor: every track of the line needs "
            "one (the engine runs electric trains only)",
            source,
        )
    cond = np.array([net.conductor_of_track[t] for t in track_ids], dtype=np.intp)
    stocks = [scenario.rolling_stock[t.rolling_stock] for t in trips]
    return PowerModel(
        tables=net.tables,
        conductor_of_track=cond,
        max_voltage_v=train_max_voltage([rs.max_regen_voltage_v for rs in stocks], net),
        limitation=train_limitation([rs.traction_current_limitation for rs in stocks], net),
        substation_ids=net.tables.substations.ids,
        storage_ids=net.tables.storage.ids,
        out_of_service=tuple(net.out_of_service),
    )
