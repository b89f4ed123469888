"""A real libsumo run driven by netsim-style set_speed, and its in-memory twin."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from netsim.scenario.line import Station
from netsim.scenario.model import Scenario
from netsim.scenario.schedule import Trip, TripStop, Turn, expand_trips
from netsim.traffic.sumo import (
    FakeTraffic,
    SafetyCounters,
    SumoNetwork,
    SumoTraffic,
    Traffic,
    VehicleInfo,
    build_network,
    write_routes,
)

from .conftest import Trace, drive

DT = 1.0


def _tiny_run(
    tiny: Scenario, network: SumoNetwork, tmp_path: Path
) -> tuple[dict[str, VehicleInfo], Path]:
    trips = expand_trips(tiny.timetable, tiny.line)
    path = tmp_path / "tiny.rou.xml"
    return write_routes(trips, network, tiny.line, tiny.rolling_stock, path), path


def _sumo(network: SumoNetwork, routes: Path, tiny: Scenario, end_s: float) -> SumoTraffic:
    return SumoTraffic(network, routes, begin_s=tiny.simulation.start, end_s=end_s, step_s=DT)


def _integrated_m(trace: Trace, vid: str, start_m: float, direction: int) -> np.ndarray:
    speed = trace.column(vid, 2)
    steps = 0.5 * (speed[1:] + speed[:-1]) * DT
    return start_m + direction * np.concatenate([[0.0], np.cumsum(steps)])


@pytest.mark.sumo
def test_tiny_trips_run_stop_and_arrive(
    tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path
) -> None:
    vehicles, routes = _tiny_run(tiny, tiny_network, tmp_path)
    with _sumo(tiny_network, routes, tiny, tiny.simulation.end) as traffic:
        trace = drive(traffic, vehicles, until_s=tiny.simulation.end, dt=DT)
        assert traffic.safety() == SafetyCounters(0, 0, 0)
    assert set(trace.arrived) == {"T101", "T202"}
    for vid, info in vehicles.items():
        assert trace.departed[vid] == info.departure_s + DT
        x, stopped = trace.column(vid, 1), trace.column(vid, 3).astype(bool)
        assert set(trace.column(vid, 4)) == {info.track}
        last = info.stops[-1].chainage_m
        assert stopped[-1] and x[-1] == pytest.approx(last, abs=0.01)
        assert np.abs(x - _integrated_m(trace, vid, x[0], info.direction)).max() < 1.0
        assert trace.arrived[vid] - trace.rows[vid][-1][0] <= 1.0


def _gamma(tiny: Scenario, network_cache: Path) -> tuple[SumoNetwork, Scenario]:
    stations = [tiny.line.stations[0], Station(id="GAMMA", name="Gamma", chainage_m=5000.0)]
    line = tiny.line.model_copy(update={"stations": [*stations, tiny.line.stations[1]]})
    return build_network(line, cache_dir=network_cache), tiny.model_copy(update={"line": line})


@pytest.mark.sumo
def test_train_driven_into_a_stop_dwells_until_its_departure(
    tiny: Scenario, sumo_cache: Path, tmp_path: Path
) -> None:
    network, scenario = _gamma(tiny, sumo_cache)
    t0 = tiny.simulation.start
    stops = (
        TripStop("ALPHA", None, t0 + 60, 0.0),
        TripStop("GAMMA", t0 + 300, t0 + 360, 30.0),
        TripStop("BETA", t0 + 700, None, 0.0),
    )
    trip = Trip("A1", "A", "emu", 1, None, "up", ("ALPHA", "GAMMA", "BETA"), t0 + 60, stops)
    path = tmp_path / "gamma.rou.xml"
    vehicles = write_routes([trip], network, scenario.line, tiny.rolling_stock, path)
    with SumoTraffic(network, path, begin_s=t0, end_s=t0 + 900, step_s=DT) as traffic:
        trace = drive(traffic, vehicles, until_s=t0 + 900, dt=DT)
    t, x, stopped = trace.column("A1", 0), trace.column("A1", 1), trace.column("A1", 3)
    at_gamma = t[(stopped > 0) & (np.abs(x - 5000.0) < 1.0)]
    assert at_gamma.size > 0
    assert at_gamma.max() == t0 + 360  # held until `until`, released in the next step
    assert x[t == t0 + 362][0] > 5000.0
    assert "A1" in trace.arrived


@pytest.mark.sumo
def test_a_second_simulation_starts_after_close(
    tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path
) -> None:
    _, routes = _tiny_run(tiny, tiny_network, tmp_path)
    first = _sumo(tiny_network, routes, tiny, tiny.simulation.end)
    with pytest.raises(RuntimeError, match="already running"):
        _sumo(tiny_network, routes, tiny, tiny.simulation.end)
    first.step()
    first.close()
    first.close()
    with _sumo(tiny_network, routes, tiny, tiny.simulation.end) as second:
        assert second.step().time_s == tiny.simulation.start + DT


@pytest.mark.sumo
def test_follower_waits_at_a_red_signal(
    tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path
) -> None:
    (up, _) = expand_trips(tiny.timetable, tiny.line)
    leader = up
    follower = Trip(
        "F1", "F", "emu", 1, None, "up", up.route, up.departure_s + 180, (
            TripStop("ALPHA", None, up.departure_s + 180, 0.0),
            TripStop("BETA", up.departure_s + 900, None, 0.0),
        ),
    )  # fmt: skip
    path = tmp_path / "follow.rou.xml"
    vehicles = write_routes([leader, follower], tiny_network, tiny.line, tiny.rolling_stock, path)
    end = tiny.simulation.start + 1800
    with _sumo(tiny_network, path, tiny, end) as traffic:
        trace = drive(traffic, vehicles, until_s=end, dt=DT, top_speed={"T101": 10.0})
        assert traffic.safety() == SafetyCounters(0, 0, 0)
    assert set(trace.arrived) == {"T101", "F1"}
    lead = dict(zip(trace.column("T101", 0), trace.column("T101", 1), strict=True))
    t, x, v = trace.column("F1", 0), trace.column("F1", 1), trace.column("F1", 2)
    gaps = [lead[ti] - xi for ti, xi in zip(t, x, strict=True) if ti in lead]
    assert min(gaps) > 105.0  # never closer than a train length
    held = (v < 0.01) & (x > 1000.0) & (x < 2000.0)  # at rest before the 2 km signal
    assert held.sum() > 30
    assert np.array(trace.commands["F1"])[held].min() > 0.0  # although told to go


@pytest.mark.sumo
def test_fake_traffic_matches_sumo(
    tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path
) -> None:
    vehicles, routes = _tiny_run(tiny, tiny_network, tmp_path)
    end = tiny.simulation.end
    with _sumo(tiny_network, routes, tiny, end) as traffic:
        real = drive(traffic, vehicles, until_s=end, dt=DT)
    fake = drive(FakeTraffic(vehicles, begin_s=tiny.simulation.start, step_s=DT), vehicles,
                 until_s=end, dt=DT)  # fmt: skip
    assert set(fake.arrived) == set(real.arrived) == set(vehicles)
    for vid in vehicles:
        assert fake.departed[vid] == real.departed[vid]
        assert abs(fake.arrived[vid] - real.arrived[vid]) <= 2.0
        assert fake.rows[vid][-1][1] == pytest.approx(real.rows[vid][-1][1], abs=3.0)
        a = dict(zip(real.column(vid, 0), real.column(vid, 1), strict=True))
        b = dict(zip(fake.column(vid, 0), fake.column(vid, 1), strict=True))
        assert max(abs(a[t] - b[t]) for t in a.keys() & b.keys()) < 3.0


@pytest.mark.sumo
def test_cost_per_step_is_small(tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path) -> None:
    vehicles, routes = _tiny_run(tiny, tiny_network, tmp_path)
    ids = list(vehicles)
    n = len(ids)
    track, x, v = np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n)
    stopped = np.zeros(n, dtype=np.bool_)
    with _sumo(tiny_network, routes, tiny, tiny.simulation.end) as traffic:
        while traffic.step().time_s < vehicles["T202"].departure_s + 10.0:
            pass
        start = time.perf_counter()
        for _ in range(200):
            traffic.read(ids, track=track, chainage_m=x, speed_m_per_s=v, stopped=stopped)
            traffic.set_speed(ids, np.full(n, 20.0))
        per_train_s = (time.perf_counter() - start) / 200 / n
    assert per_train_s < 50e-6


def _turning_pair(tiny: Scenario, layover_s: float) -> tuple[list[Trip], list[Turn]]:
    """T101 up to BETA, and its unit back as T202 leaving BETA ``layover_s`` after T101's
    scheduled arrival there, calling at GAMMA (km 5) for a minute (a circulation with a
    120 s minimum turnaround)."""
    up, down = expand_trips(tiny.timetable, tiny.line)
    assert up.arrival_s is not None
    t = up.arrival_s + layover_s
    stops = (
        TripStop("BETA", None, t, 0.0),
        TripStop("GAMMA", t + 200.0, t + 260.0, 30.0),
        TripStop("ALPHA", t + 500.0, None, 0.0),
    )
    back = replace(down, route=("BETA", "GAMMA", "ALPHA"), departure_s=t, stops=stops)
    return [up, back], [Turn("U1", up.id, back.id, back.departure_s, 120.0)]


def _stood_s(trace: Trace, vid: str, chainage_m: float) -> np.ndarray:
    """The times ``vid`` was reported stopped at ``chainage_m``."""
    x, stood = trace.column(vid, 1), trace.column(vid, 3).astype(bool)
    t: np.ndarray = trace.column(vid, 0)[stood & (np.abs(x - chainage_m) < 1.0)]
    return t


@pytest.mark.sumo
@pytest.mark.parametrize("twin", [False, True], ids=["sumo", "twin"])
def test_a_turning_unit_stands_at_its_departure_platform_through_its_turnaround(
    tiny: Scenario, sumo_cache: Path, tmp_path: Path, twin: bool
) -> None:
    """T101 ends at BETA as any trip does (it leaves a second after coming to rest) and in
    that step its unit is T202, at rest and stopped at BETA's down platform. On time, it
    leaves at T202's departure. Late (driven at 8 m/s, some 14 min behind), it waits out
    the 120 s turnaround, not its timetable."""
    network, scenario = _gamma(tiny, sumo_cache)
    trips, turns = _turning_pair(scenario, layover_s=330.0)
    path = tmp_path / "turn.rou.xml"
    vehicles = write_routes(trips, network, scenario.line, tiny.rolling_stock, path, turns=turns)
    back = trips[1]
    assert vehicles["T202"].deferred is not None and vehicles["T202"].unit == "U1"
    assert vehicles["T101"].stops[-1].departure_s is None
    first = vehicles["T202"].stops[0]
    assert (first.departure_s, first.dwell_s) == (back.departure_s, 120.0)
    end = back.departure_s + 1500.0
    for slow, late in ((None, False), ({"T101": 8.0}, True)):
        if twin:
            traffic: Traffic = FakeTraffic(vehicles, begin_s=tiny.simulation.start, step_s=DT)
        else:
            traffic = SumoTraffic(
                network, path, begin_s=tiny.simulation.start, end_s=end, step_s=DT,
                vehicles=vehicles,
            )  # fmt: skip
        try:
            trace = drive(traffic, vehicles, until_s=end, dt=DT, top_speed=slow)
            assert traffic.safety() == SafetyCounters(0, 0, 0)
        finally:
            traffic.close()
        rest = _stood_s(trace, "T101", 9800.0)[0]
        assert trace.arrived["T101"] == rest + DT
        appeared = trace.departed["T202"]
        assert appeared == trace.arrived["T101"]
        at_beta = _stood_s(trace, "T202", first.chainage_m)
        assert at_beta[0] == appeared  # stopped from its first step, never moving before
        assert np.array_equal(at_beta, np.arange(appeared, at_beta[-1] + DT / 2, DT))
        if late:
            assert appeared > back.departure_s
            assert at_beta[-1] == appeared + 120.0
        else:
            assert appeared + 120.0 < back.departure_s
            assert at_beta[-1] == back.departure_s
        # it calls at GAMMA and leaves there at its departure (an until SUMO counted from the
        # vehicle's departure would hold it there for hours), or as soon as it has dwelt
        at_gamma = _stood_s(trace, "T202", 5000.0)
        assert at_gamma.size >= 30
        assert at_gamma[-1] <= max(back.stops[1].departure_s or 0.0, at_gamma[0] + 30.0) + DT
        assert "T202" in trace.arrived


@pytest.mark.sumo
def test_a_turned_trips_route_is_loaded_when_its_unit_is_due(
    tiny: Scenario, sumo_cache: Path, tmp_path: Path
) -> None:
    """SUMO reads a route file as time goes on (200 s ahead): a turned trip's route must be
    loaded when its unit is due, although the file lists vehicles departing later (T303,
    400 s after T202)."""
    network, scenario = _gamma(tiny, sumo_cache)
    trips, turns = _turning_pair(scenario, layover_s=330.0)
    up, back = trips
    shift = back.departure_s + 400.0 - up.departure_s
    t303 = replace(
        up,
        id="T303",
        service="T303",
        departure_s=up.departure_s + shift,
        stops=tuple(
            replace(s, arrival_s=s.arrival_s and s.arrival_s + shift,
                    departure_s=s.departure_s and s.departure_s + shift)
            for s in up.stops
        ),
    )  # fmt: skip
    path = tmp_path / "late-route.rou.xml"
    vehicles = write_routes(
        [*trips, t303], network, scenario.line, tiny.rolling_stock, path, turns=turns
    )
    end = t303.departure_s + 600.0
    with SumoTraffic(
        network, path, begin_s=tiny.simulation.start, end_s=end, step_s=DT, vehicles=vehicles
    ) as traffic:
        trace = drive(traffic, vehicles, until_s=end, dt=DT)
        assert traffic.safety() == SafetyCounters(0, 0, 0)
    assert trace.departed["T202"] == trace.arrived["T101"]
    assert {"T101", "T202", "T303"} <= set(trace.arrived)
