"""The shipped scenarios (timetables/*.yaml): they validate, and they have the
properties the issue asks of them, computed from the loaded data — so these tests
fail when someone breaks a file, not only when the format changes."""

from __future__ import annotations

import functools
import itertools
import typing
from pathlib import Path

import numpy as np
import pytest
from pydantic import BaseModel

from netsim.errors import Problem
from netsim.power.snapshot import load_snapshot
from netsim.scenario import Scenario, Trip, expand_trips, load_scenario, parse_time
from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.braking import load_case
from tests.conftest import REPO, CliRunner

TIMETABLES = REPO / "timetables"
SHIPPED = sorted(p.name for p in TIMETABLES.glob("*.yaml"))
G = 9.81


@functools.cache
def _load(name: str) -> Scenario:
    return load_scenario(TIMETABLES / name)


@functools.cache
def _trips(name: str) -> tuple[Trip, ...]:
    sc = _load(name)
    return tuple(expand_trips(sc.timetable, sc.line))


def _chainages(sc: Scenario) -> dict[str, float]:
    return {s.id: s.chainage_m for s in sc.line.stations}


def _timed_points(trip: Trip, chainage: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(chainage, time) of every timed event of a trip, in running order."""
    xs, ts = [], []
    for stop in trip.stops:
        for t in (stop.arrival_s, stop.departure_s):
            if t is not None:
                xs.append(chainage[stop.station])
                ts.append(t)
    return np.array(xs), np.array(ts)


def _passing_times(trips: list[Trip], chainage: dict[str, float], at_m: np.ndarray) -> np.ndarray:
    """Times (rows: trips, columns: positions) by linear interpolation of the timed points;
    NaN where a trip does not cover the position."""
    out = np.full((len(trips), len(at_m)), np.nan)
    for i, trip in enumerate(trips):
        xs, ts = _timed_points(trip, chainage)
        sign = 1.0 if trip.direction == "up" else -1.0
        inside = (at_m >= xs.min()) & (at_m <= xs.max())
        out[i, inside] = np.interp(sign * at_m[inside], sign * xs, ts)
    return out


def _max_speed_kmh(sc: Scenario, a_m: float, b_m: float) -> float:
    lo, hi = min(a_m, b_m), max(a_m, b_m)
    return max(lim.speed_kmh for lim in sc.line.speed_limits if lim.from_m < hi and lim.to_m > lo)


def _effort_kn(rs: RollingStock, speed_kmh: float) -> float:
    e = rs.traction.effort
    return float(np.interp(speed_kmh, e.speed_kmh, e.force_kn))


# --- every file ---------------------------------------------------------------------


def test_the_three_scenarios_of_the_issue_are_shipped() -> None:
    assert {"direttissima.yaml", "metro-750v.yaml", "kiss-3kv.yaml", "tiny.yaml"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_validates_through_the_cli(run_cli: CliRunner, name: str) -> None:
    res = run_cli("validate", f"timetables/{name}")
    assert res.code == 0, res.err
    assert "valid" in res.out
    # the shipped scenarios say what they mean: no cross-field warning either
    assert res.err == "", res.err


@pytest.mark.parametrize(
    "path",
    sorted((REPO / "timetables" / "braking").glob("*.yaml"))
    + sorted((REPO / "examples" / "power").glob("*.yaml")),
    ids=lambda p: p.name,
)
def test_shipped_cases_and_snapshots_pass_the_ranges_and_checks(path: Path) -> None:
    """Every number of the shipped braking cases and snapshots is inside the ranges of
    netsim.quantities and they pass the checks across fields, with no warning."""
    warnings: list[Problem] = []
    if path.parent.name == "braking":
        load_case(path)
    else:
        # direttissima_instant.yaml includes the scenario's own parts, outside its folder
        load_snapshot(path, warnings=warnings, allow_outside=True)
    assert warnings == []


@pytest.mark.parametrize("name", SHIPPED)
def test_no_trip_is_timed_faster_than_the_speed_limits_allow(name: str) -> None:
    sc = _load(name)
    chainage = _chainages(sc)
    for trip in _trips(name):
        xs, ts = _timed_points(trip, chainage)
        for (x0, t0), (x1, t1) in itertools.pairwise(zip(xs, ts, strict=True)):
            if x0 == x1:
                continue
            limit = _max_speed_kmh(sc, x0, x1) / 3.6
            assert abs(x1 - x0) / (t1 - t0) < limit, f"{trip.id} {x0:g}→{x1:g} m"


@pytest.mark.parametrize(
    ("name", "min_gap_s"),
    [("direttissima.yaml", 180.0), ("metro-750v.yaml", 120.0), ("kiss-3kv.yaml", 180.0)],
)
def test_trains_on_one_track_never_overtake_and_keep_apart(name: str, min_gap_s: float) -> None:
    """One track per direction: the order of trains must hold along the whole line and
    consecutive trains keep a headway (timed points interpolated linearly)."""
    sc = _load(name)
    chainage = _chainages(sc)
    at_m = np.linspace(sc.line.stations[0].chainage_m, sc.line.stations[-1].chainage_m, 200)
    for direction in ("up", "down"):
        trips = [t for t in _trips(name) if t.direction == direction]
        times = _passing_times(trips, chainage, at_m)
        for j in range(len(at_m)):
            col = times[:, j]
            gaps = np.diff(np.sort(col[~np.isnan(col)]))
            assert gaps.min() >= min_gap_s, f"{gaps.min():.0f} s at {at_m[j]:.0f} m"
            if j == 0:
                continue
            both = ~np.isnan(col) & ~np.isnan(times[:, j - 1])
            before = np.argsort(times[both, j - 1])
            after = np.argsort(col[both])
            assert (before == after).all(), f"overtaking at {at_m[j]:.0f} m ({direction})"


@pytest.mark.parametrize("name", SHIPPED)
def test_effort_tables_respect_the_stated_power(name: str) -> None:
    for rs_id, rs in _load(name).rolling_stock.items():
        for table, power in (
            (rs.traction.effort, rs.traction.max_power_w),
            *(
                [(rs.braking.electric.effort, rs.braking.electric.max_power_w)]
                if rs.braking.electric
                else []
            ),
        ):
            for v_kmh, f_kn in zip(table.speed_kmh, table.force_kn, strict=True):
                assert f_kn * 1e3 * v_kmh / 3.6 <= power * 1.01, f"{rs_id} at {v_kmh} km/h"


# --- direttissima -------------------------------------------------------------------

DD = "direttissima.yaml"


def test_direttissima_line() -> None:
    line = _load(DD).line
    assert 240_000 <= line.length_m <= 265_000
    assert line.electrification.nominal_voltage_v == 3000
    assert sorted(t.direction for t in line.tracks) == ["down", "up"]
    names = [s.name for s in line.stations]
    assert names[0].startswith("Firenze") and names[-1] == "Roma Termini"
    assert line.stations[0].turnback and line.stations[-1].turnback
    assert max(lim.speed_kmh for lim in line.speed_limits) == 250
    assert all(abs(g.gradient_permille) <= 8.0 for g in line.gradients)
    assert 1350 <= (line.signals.block_length_m or 0) <= 2000


def test_direttissima_substations_and_paralleling_posts() -> None:
    ps = _load(DD).power_supply
    subs = sorted(ps.substations, key=lambda s: s.chainage_m)
    spacing_km = np.diff([s.chainage_m for s in subs]) / 1000
    assert spacing_km.min() >= 14.5 and spacing_km.max() <= 20.5, spacing_km
    assert {s.no_load_voltage_v for s in subs} == {3600}
    assert all(0.05 <= s.internal_resistance_ohm <= 0.15 for s in subs)
    posts = [p.chainage_m for p in ps.paralleling_posts]
    for a, b in itertools.pairwise(subs):
        between = [x for x in posts if a.chainage_m < x < b.chainage_m]
        assert len(between) == 1, (a.id, b.id)
        assert abs(between[0] - (a.chainage_m + b.chainage_m) / 2) < 2000
    assert all(set(p.tracks) == {"1", "2"} for p in ps.paralleling_posts)
    assert {c.catenary_resistance_ohm_per_km for c in ps.conductors} == {0.034}


def test_direttissima_etr1000_matches_published_data() -> None:
    rs = _load(DD).rolling_stock["etr1000"]
    assert rs.length_m == 202 and rs.tare_mass_t == 454
    assert rs.mass_kg == pytest.approx(501_000)
    assert _effort_kn(rs, 0) == 370
    assert rs.traction.max_power_w == pytest.approx(6.9e6)
    # the constant-effort zone ends where 370 kN meets P/v (~67 km/h)
    corner_kmh = rs.traction.effort.speed_kmh[1]
    assert 60 <= corner_kmh <= 70
    corner_power_w = _effort_kn(rs, corner_kmh) * 1e3 * corner_kmh / 3.6
    assert corner_power_w == pytest.approx(rs.traction.max_power_w, rel=0.01)
    start = (_effort_kn(rs, 0) * 1e3 - rs.davis.a_n) / (rs.mass_kg * rs.rotating_mass_factor)
    assert start == pytest.approx(0.7, abs=0.03)  # published starting acceleration
    assert rs.braking.electric is not None and rs.braking.electric.max_power_w == 5.0e6
    assert rs.max_regen_voltage_v == 3900
    # OSRD's per-kg Davis set times the mass in service
    assert rs.davis.a_n == pytest.approx(0.0076 * rs.mass_kg, rel=1e-3)
    assert rs.davis.c_n_per_m_per_s2 == pytest.approx(0.000014256 * rs.mass_kg, rel=1e-3)


def test_direttissima_day_has_120_trips_both_ways_0600_2300() -> None:
    trips = _trips(DD)
    day = [t for t in trips if parse_time("06:00") <= t.departure_s <= parse_time("23:00")]
    assert len(day) == len(trips) >= 120
    for direction in ("up", "down"):
        mine = sorted(t.departure_s for t in day if t.direction == direction)
        assert len(mine) >= 60
        assert mine[0] <= parse_time("06:30") and mine[-1] >= parse_time("22:00")
        assert np.diff(mine).max() <= 30 * 60  # a train at least every 30 min
    assert all(t.rolling_stock == "etr1000" for t in trips)


def test_direttissima_services_stop_at_intermediate_stations() -> None:
    sc = _load(DD)
    served = {s.station for t in _trips(DD) for s in t.stops[1:-1]}
    assert {"ARZ", "CHI", "ORV", "ORT", "RM_TIB"} <= served
    for t in _trips(DD):
        for s in t.stops[1:-1]:
            assert s.dwell_s >= 60, (t.id, s.station)
    # repeats are numbered realistically: copies step by 2, odd up, even down
    ids = {t.id: t for t in _trips(DD)}
    assert ids["FR9501"].direction == "up" and ids["FR9500"].direction == "down"
    assert ids["FR9503"].departure_s - ids["FR9501"].departure_s == 3600
    assert all(int(t.id[2:]) % 2 == (t.direction == "up") for t in ids.values())
    assert sc.timetable.circulations


def test_direttissima_circulations_reverse_at_the_termini() -> None:
    sc = _load(DD)
    by_id = {t.id: t for t in _trips(DD)}
    termini = {s.id for s in sc.line.stations if s.turnback}
    for circ in sc.timetable.circulations:
        legs = [by_id[i] for i in circ.services]
        for a, b in itertools.pairwise(legs):
            assert a.route[-1] == b.route[0] and a.route[-1] in termini
            assert a.direction != b.direction
            assert a.arrival_s is not None
            assert b.departure_s - a.arrival_s >= circ.min_turnaround_s >= 600


def test_direttissima_is_split_into_included_parts() -> None:
    sc = _load(DD)
    assert len(sc.include) >= 3
    assert all((TIMETABLES / part).is_file() for part in sc.include)


# --- metro 750 V --------------------------------------------------------------------

METRO = "metro-750v.yaml"


def test_metro_line_and_supply() -> None:
    sc = _load(METRO)
    line, ps = sc.line, sc.power_supply
    assert 18_000 <= line.length_m <= 22_000
    assert 18 <= len(line.stations) <= 22
    assert line.electrification.nominal_voltage_v == 750
    spacing = np.diff([s.chainage_m for s in line.stations])
    assert spacing.min() >= 800 and spacing.max() <= 1300
    assert line.stations[0].turnback and line.stations[-1].turnback
    sub_spacing = np.diff(sorted(s.chainage_m for s in ps.substations))
    assert sub_spacing.min() >= 2000 and sub_spacing.max() <= 3000
    assert all(790 <= s.no_load_voltage_v <= 825 for s in ps.substations)
    assert 1 <= len(ps.storage) <= 2
    assert {s.technology for s in ps.storage} == {"supercapacitor", "battery"}


def test_metro_emu_regenerates_strongly() -> None:
    rs = _load(METRO).rolling_stock["metro4"]
    assert 160_000 <= rs.mass_kg <= 200_000
    assert 80 <= rs.max_speed_kmh <= 90
    brake = rs.braking.electric
    assert brake is not None
    # electric brake still strong at 5 km/h and able to stop the train by itself
    assert np.interp(5, brake.effort.speed_kmh, brake.effort.force_kn) > 200
    assert rs.max_regen_voltage_v is not None and 900 <= rs.max_regen_voltage_v <= 1000
    assert rs.traction_current_limitation is not None


def test_metro_peak_headway_is_at_most_3_min() -> None:
    sc = _load(METRO)
    chainage = _chainages(sc)
    middle = np.array([chainage["S10"]])
    for direction in ("up", "down"):
        trips = [t for t in _trips(METRO) if t.direction == direction]
        passing = _passing_times(trips, chainage, middle)[:, 0]
        for lo, hi in (("07:30", "09:00"), ("17:00", "19:00")):
            peak = np.sort(passing[(passing >= parse_time(lo)) & (passing <= parse_time(hi))])
            assert len(peak) >= 30
            assert np.diff(peak).max() <= 180


def test_metro_dwells_and_circulations() -> None:
    sc = _load(METRO)
    trips = _trips(METRO)
    for t in trips:
        assert len(t.stops) == len(sc.line.stations)  # all stations
        assert all(20 <= s.dwell_s <= 30 for s in t.stops[1:-1])
    covered = [i for c in sc.timetable.circulations for i in c.services]
    assert sorted(covered) == sorted(t.id for t in trips)  # the whole fleet is scheduled


# --- KISS 3 kV ----------------------------------------------------------------------

KISS = "kiss-3kv.yaml"


def test_kiss_rolling_stock_is_seed_001s_train() -> None:
    rs = _load(KISS).rolling_stock["kiss"]
    assert rs.mass_kg == pytest.approx(236_000)
    assert rs.max_speed_kmh == 160
    assert rs.rotating_mass_factor == 1.084
    start = (_effort_kn(rs, 0) * 1e3 - rs.davis.a_n) / (rs.mass_kg * rs.rotating_mass_factor)
    assert start == pytest.approx(1.1, abs=0.1)
    # seed 001 eq. 10 specific resistance w' at 160 km/h, N/kN
    w_160 = 2.4 + 0.011 * 160 + 0.00035 * 160**2
    v = 160 / 3.6
    r = rs.davis.a_n + rs.davis.b_n_per_m_per_s * v + rs.davis.c_n_per_m_per_s2 * v**2
    assert r / (rs.mass_kg * G / 1000) == pytest.approx(w_160, rel=1e-3)


def test_kiss_line_and_service() -> None:
    sc = _load(KISS)
    line, ps = sc.line, sc.power_supply
    assert 40_000 <= line.length_m <= 60_000
    assert 8 <= len(line.stations) <= 12
    assert line.electrification.nominal_voltage_v == 3000
    spacing = np.diff(sorted(s.chainage_m for s in ps.substations))
    assert spacing.min() >= 10_000 and spacing.max() <= 15_000
    assert any(g.gradient_permille == -10 for g in line.gradients)  # seed 001's slope
    for direction, origin in (("up", line.stations[0].id), ("down", line.stations[-1].id)):
        base = sorted(
            t.departure_s for t in _trips(KISS) if t.direction == direction and t.route[0] == origin
        )
        assert base[0] <= parse_time("06:00") and base[-1] >= parse_time("22:30")
        assert np.diff(base).max() <= 30 * 60
    full = {t.route for t in _trips(KISS)}
    assert len(full) > 2  # peak extras with a shorter route besides the two full ones


# --- the format's documentation -----------------------------------------------------


def _models(cls: type[BaseModel], seen: set[type[BaseModel]]) -> None:
    if cls in seen:
        return
    seen.add(cls)
    for field in cls.model_fields.values():
        stack = [field.annotation]
        while stack:
            t = stack.pop()
            stack.extend(typing.get_args(t))
            if isinstance(t, type) and issubclass(t, BaseModel):
                _models(t, seen)


def test_docs_name_every_field_of_the_format() -> None:
    """docs/scenario.md must document each field of each scenario model (as `name`)."""
    doc = (REPO / "docs" / "scenario.md").read_text(encoding="utf-8")
    models: set[type[BaseModel]] = set()
    _models(Scenario, models)
    assert len(models) > 30
    missing = [
        f"{m.__name__}.{name}" for m in models for name in m.model_fields if f"`{name}`" not in doc
    ]
    assert not missing


def _broken_variants(tiny: str) -> dict[str, str]:
    """The broken copies of tiny.yaml whose messages docs/scenario.md quotes."""
    broken = (
        tiny.replace("speed_kmh: [0, 60, 100, 160]", "speed_kmh: [0, 60, 50, 160]")
        .replace("    max_speed_kmh: 160", "    max_speed: 160")
        .replace('departure: "08:02"\n', 'departure: "8:61"\n')
    )
    typo = tiny.replace("route: [ALPHA, BETA]", "route: [ALPHA, BETTA]")
    return {"broken.yaml": broken, "typo.yaml": typo}


def test_docs_quote_real_validation_messages(run_cli: CliRunner, tmp_path: Path) -> None:
    doc = (REPO / "docs" / "scenario.md").read_text(encoding="utf-8")
    tiny = (TIMETABLES / "tiny.yaml").read_text(encoding="utf-8")
    for name, text in _broken_variants(tiny).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
        res = run_cli("validate", name, cwd=tmp_path)
        assert res.code == 2
        lines = res.err.strip().splitlines()
        assert len(lines) >= 2
        for line in lines:
            field_and_message = line.split(": ", 1)[1]  # drop "file:line"
            assert field_and_message in doc, line


@pytest.mark.parametrize("name", ["direttissima.yaml", "metro-750v.yaml", "kiss-3kv.yaml"])
def test_circulation_turns_pair_trips_inside_a_window(name: str) -> None:
    """The whole day: one turn per consecutive pair of each circulation; a window (trips
    departing before noon): only the pairs with both trips inside, each with the departing
    trip's own departure."""
    from netsim.scenario.schedule import circulation_turns

    sc = _load(name)
    trips = _trips(name)
    pairs = sum(len(c.services) - 1 for c in sc.timetable.circulations)
    assert len(circulation_turns(sc.timetable, trips)) == pairs > 0
    morning = [t for t in trips if t.departure_s < parse_time("12:00")]
    inside = {t.id: t for t in morning}
    turns = circulation_turns(sc.timetable, morning)
    expected = sum(
        a in inside and b in inside
        for c in sc.timetable.circulations
        for a, b in itertools.pairwise(c.services)
    )
    assert len(turns) == expected < pairs
    for turn in turns:
        assert turn.arriving in inside and turn.departing in inside
        assert turn.departure_s == inside[turn.departing].departure_s
        circ = next(c for c in sc.timetable.circulations if c.id == turn.unit)
        assert turn.min_turnaround_s == circ.min_turnaround_s
