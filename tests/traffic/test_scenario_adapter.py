"""A shipped scenario's line and rolling stock driven by the dynamics (from_line adapter)."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.scenario.load import load_scenario
from netsim.traffic.line_profile import profile_from_line
from tests.traffic.conftest import drive_run


def test_tiny_scenario_up_and_down_between_platforms(repo) -> None:  # type: ignore[no-untyped-def]
    scenario = load_scenario(repo / "timetables" / "tiny.yaml")
    line = scenario.line
    stock = next(iter(scenario.rolling_stock.values()))
    alpha, beta = line.stations[0], line.stations[-1]
    stop = {(s.id, p.track): p.stop_position_m for s in (alpha, beta) for p in s.platforms}
    up = profile_from_line(line, track="1")
    run = drive_run(
        [stock],
        up,
        dt_s=1.0,
        duration_s=1200.0,
        position_m=[stop[("ALPHA", "1")]],
        stop_m=[stop[("BETA", "1")]],
    )
    assert abs(run.state.position_m[0] - stop[("BETA", "1")]) < 1.0
    assert run.speed_m_per_s.max() <= 140 / 3.6
    down = profile_from_line(line, track="2")
    back = drive_run(
        [stock],
        down,
        dt_s=1.0,
        duration_s=1200.0,
        direction=[-1.0],
        position_m=[stop[("BETA", "2")]],
        stop_m=[stop[("ALPHA", "2")]],
    )
    assert abs(back.state.position_m[0] - stop[("ALPHA", "2")]) < 1.0
    # up climbs 8 ‰ over 3 km then falls 5 ‰ over 2 km: net rise 14 m, down the reverse
    assert run.state.energy.gradient_j[0] > 0 > back.state.energy.gradient_j[0]
    assert np.sign(run.state.energy.gradient_j[0]) == -np.sign(back.state.energy.gradient_j[0])


def test_unknown_track_is_an_error(repo) -> None:  # type: ignore[no-untyped-def]
    scenario = load_scenario(repo / "timetables" / "tiny.yaml")
    with pytest.raises(ValueError, match="unknown track"):
        profile_from_line(scenario.line, track="9")


def test_etr1000_florence_rovezzano_to_arezzo_on_the_shipped_direttissima(repo) -> None:  # type: ignore[no-untyped-def]
    scenario = load_scenario(repo / "timetables" / "direttissima.yaml")
    line = scenario.line
    start, stop = line.station("FI_ROV"), line.station("ARZ")
    assert start is not None and stop is not None
    profile = profile_from_line(line, track="1")
    run = drive_run(
        [scenario.rolling_stock["etr1000"]],
        profile,
        dt_s=1.0,
        duration_s=3600.0,
        position_m=[start.chainage_m],
        stop_m=[stop.chainage_m],
    )
    distance = stop.chainage_m - start.chainage_m
    assert abs(run.state.position_m[0] - stop.chainage_m) < 1.0
    # it reaches the 250 km/h line speed and never exceeds it (nor the 200 km/h section)
    assert 245 / 3.6 < run.speed_m_per_s.max() <= 250 / 3.6
    # slower than running the whole way at 250 km/h, but not absurdly
    t_min = distance / (250 / 3.6)
    assert t_min < run.time_s[-1] < 1.4 * t_min
    e = run.state.energy
    kwh_per_km = e.line_traction_j[0] / 3.6e6 / (distance / 1000.0)
    assert 10.0 < kwh_per_km < 40.0  # high-speed EMU at 250 km/h, net climb towards Arezzo
    assert e.gradient_j[0] > 0 and e.regen_accepted_j[0] > 0
