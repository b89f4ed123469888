"""The one compile of a power supply: shipped scenarios solve, outages are data, a snapshot
and the scenario it includes give the same tables, and the one limitation rule."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from netsim.power import PowerSolver, check_result, compile_network
from netsim.power.from_scenario import (
    ScenarioNetwork,
    network_tables,
    train_limitation,
    train_max_voltage,
    voltage_limits,
)
from netsim.power.result import PowerResult
from netsim.power.snapshot import load_snapshot, snapshot_network
from netsim.scenario import Scenario, load_scenario
from netsim.scenario.power_supply import PowerSupply
from netsim.scenario.tables import CurrentLimitTable
from tests.conftest import CliRunner

REPO = Path(__file__).resolve().parents[2]
SHIPPED = ("tiny", "direttissima", "metro-750v", "kiss-3kv")
TOL = 1e-9


@pytest.fixture(scope="module")
def scenarios() -> dict[str, Scenario]:
    return {name: load_scenario(REPO / "timetables" / f"{name}.yaml") for name in SHIPPED}


def solve_instant(
    sc: Scenario, supply: PowerSupply, chainage_m: list[float], power_w: float
) -> tuple[ScenarioNetwork, PowerResult]:
    """Trains at the given chainages on every track, each drawing ``power_w``; KCL checked."""
    net = network_tables(sc.line, supply)
    tracks = sc.line.track_ids()
    cond = np.array([net.conductor_of_track[t] for t in tracks for _ in chainage_m], np.int64)
    pos = np.array([x for _ in tracks for x in chainage_m])
    n = pos.size
    solver = PowerSolver(compile_network(net.tables))
    res = solver.solve(
        cond,
        pos,
        np.full(n, power_w),
        max_voltage_v=train_max_voltage([None] * n, net),
        limitation=train_limitation([None] * n, net),
        warm=False,
    )
    rep = check_result(solver, res, cond, pos)
    assert rep.kcl_relative <= TOL and rep.balance_relative <= TOL
    return net, res


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_supplies_compile_and_solve_an_instant(
    name: str, scenarios: dict[str, Scenario]
) -> None:
    sc = scenarios[name]
    length = sc.line.length_m
    places = [0.13 * length, 0.5 * length, 0.87 * length]
    nominal = sc.line.electrification.nominal_voltage_v
    net, res = solve_instant(sc, sc.power_supply, places, 0.5e6 * nominal / 750.0)
    assert res.status == "ok"
    assert net.conductor_of_track.keys() == set(sc.line.track_ids())
    assert np.all(net.tables.conductors.length_m == length)
    lim = net.limits
    assert np.all(res.train_voltage_v > lim.min_voltage_v)
    assert np.all(res.train_voltage_v < lim.max_voltage_v)
    assert net.out_of_service == ()


def test_en50163_defaults_by_nominal_voltage() -> None:
    supply = load_scenario(REPO / "timetables" / "tiny.yaml").power_supply
    for nominal, umin1, umax2 in ((3000.0, 2000.0, 3900.0), (1500.0, 1000.0, 1950.0),
                                  (750.0, 500.0, 1000.0)):  # fmt: skip
        lim = voltage_limits(supply, nominal)
        assert (lim.min_voltage_v, lim.max_voltage_v) == (umin1, umax2)
        assert lim.zero_power_voltage_v == nominal / 3.0


def out_of_service(supply: PowerSupply, group: str, ident: str) -> PowerSupply:
    items = [
        x.model_copy(update={"in_service": False}) if x.id == ident else x
        for x in getattr(supply, group)
    ]
    return supply.model_copy(update={group: items})


def test_substation_out_of_service_lowers_the_voltage_near_it(
    scenarios: dict[str, Scenario],
) -> None:
    sc = scenarios["tiny"]
    near = [500.0]
    _, both = solve_instant(sc, sc.power_supply, near, 4e6)
    net, n_1 = solve_instant(sc, out_of_service(sc.power_supply, "substations", "SSE_A"), near, 4e6)
    assert net.out_of_service == ("SSE_A",)
    assert net.tables.substations.ids == ("SSE_B",)
    assert n_1.status == "ok"
    assert np.all(n_1.train_voltage_v < both.train_voltage_v - 100.0)  # fed from 10 km away


def test_storage_out_of_service_is_absent(scenarios: dict[str, Scenario]) -> None:
    sc = scenarios["metro-750v"]
    supply = out_of_service(sc.power_supply, "storage", "SC01")
    net, res = solve_instant(sc, supply, [5000.0, 11000.0], 1e6)
    assert net.tables.storage.ids == ("BAT01",) and net.out_of_service == ("SC01",)
    assert res.source_power_w.size == len(net.tables.substations.ids) + 1
    assert res.status == "ok"


def test_paralleling_post_out_of_service_does_not_tie(scenarios: dict[str, Scenario]) -> None:
    sc = scenarios["kiss-3kv"]
    post = sc.power_supply.paralleling_posts[0].id
    net = network_tables(sc.line, out_of_service(sc.power_supply, "paralleling_posts", post))
    assert post not in net.tables.ties.ids and net.out_of_service == (post,)


def assert_same_tables(a: object, b: object) -> None:
    for f in fields(a):  # type: ignore[arg-type]
        x, y = getattr(a, f.name), getattr(b, f.name)
        if hasattr(x, "__dataclass_fields__"):
            assert_same_tables(x, y)
        elif isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
        elif isinstance(x, tuple) and x and isinstance(x[0], np.ndarray):
            for u, v in zip(x, y, strict=True):
                np.testing.assert_array_equal(u, v, err_msg=f.name)
        else:
            assert x == y, f.name


def test_snapshot_and_scenario_give_identical_tables(scenarios: dict[str, Scenario]) -> None:
    sc = scenarios["direttissima"]
    path = REPO / "examples" / "power" / "direttissima_instant.yaml"
    snap = load_snapshot(path, allow_outside=True)  # its parts are the scenario's, elsewhere
    from_snapshot, from_scenario = snapshot_network(snap), network_tables(sc.line, sc.power_supply)
    assert_same_tables(from_snapshot.tables, from_scenario.tables)
    assert from_snapshot.conductor_of_track == from_scenario.conductor_of_track
    assert from_snapshot.limits == from_scenario.limits


def test_snapshot_with_tracks_equals_the_scenario(
    scenarios: dict[str, Scenario], tmp_path: Path
) -> None:
    """tiny.yaml's power_supply written into a snapshot with explicit tracks."""
    sc = scenarios["tiny"]
    text = (REPO / "timetables" / "tiny.yaml").read_text()
    supply = text[text.index("power_supply:") : text.index("timetable:")]
    path = tmp_path / "snap.yaml"
    path.write_text(
        'nominal_voltage_v: 3000\ntracks:\n  - {id: "1", length_m: 10000}\n'
        '  - {id: "2", length_m: 10000}\n' + supply
    )
    net = snapshot_network(load_snapshot(path))
    assert_same_tables(net.tables, network_tables(sc.line, sc.power_supply).tables)


def test_train_limitation_own_table_else_the_rule(scenarios: dict[str, Scenario]) -> None:
    net = network_tables(scenarios["tiny"].line, scenarios["tiny"].power_supply)
    own = CurrentLimitTable(voltage_v=[1800.0, 2200.0, 2700.0], power_fraction=[0.0, 0.4, 1.0])
    lim = train_limitation([None, own, own, None], net)
    u = np.array([1500.0, 2000.0, 2450.0, 2500.0])
    np.testing.assert_allclose(lim.at(u), [0.5, 0.2, 0.7, 1.0])
    assert lim.size == 4
    off = voltage_limits(net_supply_without_limitation(scenarios["tiny"].power_supply), 3000.0)
    np.testing.assert_array_equal(train_limitation([None, None], off).at(u[:2]), [1.0, 1.0])


def net_supply_without_limitation(supply: PowerSupply) -> PowerSupply:
    return supply.model_copy(update={"low_voltage_limitation": False})


def test_bad_in_service_and_unknown_reference_exit_2_with_file_line_field(
    run_cli: CliRunner, tmp_path: Path
) -> None:
    example = (REPO / "examples" / "power" / "double_track.yaml").read_text()
    diode = "internal_resistance_ohm: 0.08, type: diode"
    bad = example.replace(diode + "}", diode + ", in_service: maybe}")
    bad = bad.replace("- {id: PP2, chainage_m: 30000, tracks: [track1, track2]}",
                      "- {id: PP2, chainage_m: 30000, tracks: [track1, track3]}")  # fmt: skip
    path = tmp_path / "bad.yaml"
    path.write_text(bad)
    res = run_cli("power", "solve", str(path), "--json")
    assert res.code == 2 and "Traceback" not in res.err
    line = 1 + bad.splitlines().index(next(x for x in bad.splitlines() if "in_service" in x))
    assert f"{path}:{line}: power_supply.substations[0].in_service: expected true or false" in (
        res.err
    )
    path.write_text(bad.replace(", in_service: maybe", ", in_service: false"))
    res = run_cli("power", "solve", str(path))
    assert res.code == 2
    assert "power_supply.paralleling_posts[1].tracks[1]: unknown track 'track3'" in res.err


def test_scenario_with_bad_in_service_is_invalid(run_cli: CliRunner, tmp_path: Path) -> None:
    tiny = (REPO / "timetables" / "tiny.yaml").read_text()
    path = tmp_path / "tiny.yaml"
    path.write_text(tiny.replace("internal_resistance_ohm: 0.1, type: diode}",
                                 'internal_resistance_ohm: 0.1, type: diode, in_service: "no"}',
                                 1))  # fmt: skip
    res = run_cli("validate", str(path))
    assert res.code == 2
    assert "power_supply.substations[0].in_service: expected true or false" in res.err
