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
