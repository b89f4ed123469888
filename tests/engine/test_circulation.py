"""Circulations: a unit turns at a terminus and runs its next trip.

tiny's T101 arrives at BETA at 08:06:30 and its unit returns as T202 at 08:10 (a 120 s
minimum turnaround). T101 ends as any trip does; in that step the unit is T202, at rest
at BETA's down platform (off SUMO's tracks), drawing its auxiliaries there, and it leaves
no earlier than its timetable and no earlier than the turnaround after it got there;
on-board storage carries over."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from netsim.engine.run import RunResult
from netsim.scenario.timetable import format_time, parse_time
from tests.engine.conftest import REPO, Runner, scenario_from, tiny_data

AUX_W = 80_000.0  # tiny's emu
TURN_S = 120.0


def _circulating(
    *, back: str = "08:10", arrival: str = "08:06:30", storage: bool = False, link: bool = True
) -> dict[str, Any]:
    data = tiny_data()
    up, down = data["timetable"]["services"]
    up["stops"][-1]["arrival"] = arrival
    t = parse_time(back)
    down["departure"] = back
    down["stops"] = [
        {"station": "BETA", "departure": back},
        {"station": "ALPHA", "arrival": t + 330.0},
    ]
    data["simulation"]["end"] = "08:30"
    if link:
        data["timetable"]["circulations"] = [
            {"id": "U1", "services": ["T101", "T202"], "min_turnaround_s": TURN_S}
        ]
    if storage:
        data = copy.deepcopy(data)
        data["rolling_stock"]["emu"]["onboard_storage"] = {
            "capacity_kwh": 20.0,
            "max_power_w": 1.0e6,
            "efficiency": 0.9,
            "soc_initial": 0.5,
        }
    return data


def _times(res: RunResult, trip: str) -> tuple[float, float]:
    k = res.engine.slots.slot_of[trip]
    return float(res.engine.tally.entered_s[k]), float(res.engine.tally.left_s[k])


def _first_soc(res: RunResult, trip: str, capacity_j: float, efficiency: float) -> float:
    """The state of charge a trip started with: its last one less what its own charging and
    discharging changed (the kernel's rule: charge·η in, discharge/η out)."""
    k = res.engine.slots.slot_of[trip]
    e = res.engine.state.energy
    own = (e.storage_charge_j[k] * efficiency - e.storage_discharge_j[k] / efficiency) / capacity_j
    return float(res.engine.state.storage_soc[k] - own)


def _left_first_stop(res: RunResult, trip: str) -> float:
    return float(res.engine.stops.left_s[res.engine.slots.slot_of[trip]][0])


def test_the_unit_stands_through_its_turn_and_its_storage_carries_over(
    run_fake: Runner, tmp_path: Path
) -> None:
    """In-memory traffic, ideal supply: the engine's own logic."""
    alone = run_fake(
        scenario_from(_circulating(link=False, storage=True), tmp_path, "a"), power=False
    )
    turned = run_fake(scenario_from(_circulating(storage=True), tmp_path, "b"), power=False)
    dt = turned.engine.dt
    t_back = parse_time("08:10")
    # T101 ends as it does alone; in that step its unit is T202, standing at BETA
    _, left_101 = _times(turned, "T101")
    assert left_101 == _times(alone, "T101")[1] < parse_time("08:07")
    entered, left = _times(turned, "T202")
    assert entered == left_101
    assert _times(alone, "T202")[0] == t_back + dt
    assert _left_first_stop(turned, "T202") == t_back + dt  # the engine sees it a step on
    assert unit_delay(turned, "T202") == pytest.approx(0.0)
    # auxiliaries drawn every step the unit stood or ran: 80 kW over the trip's whole life,
    # the turn at BETA included
    aux = turned.engine.state.energy.auxiliaries_j[turned.engine.slots.slot_of["T202"]]
    assert aux == pytest.approx(AUX_W * (left - entered), abs=AUX_W * 2 * dt)
    aux_alone = alone.engine.state.energy.auxiliaries_j[alone.engine.slots.slot_of["T202"]]
    extra = _times(alone, "T202")[0] - entered
    assert aux - aux_alone == pytest.approx(AUX_W * extra, abs=AUX_W * 2 * dt)
    # on-board storage: T202 starts where T101 left it (alone: at soc_initial)
    cap, eff = 20.0 * 3.6e6, 0.9
    k101 = turned.engine.slots.slot_of["T101"]
    end_101 = float(turned.engine.state.storage_soc[k101])
    assert abs(end_101 - 0.5) > 0.01  # T101 charged or drew from it
    assert _first_soc(turned, "T202", cap, eff) == pytest.approx(end_101, abs=1e-9)
    assert _first_soc(alone, "T202", cap, eff) == pytest.approx(0.5, abs=1e-9)
    unit = turned.summary["per_unit"]["U1"]
    assert unit["trips"] == ["T101", "T202"]
    per_train = turned.summary["per_train"]
    assert per_train["T101"]["unit"] == "U1"
    total = sum(per_train[t]["pantograph_drawn_kwh"] for t in ("T101", "T202"))
    assert unit["pantograph_drawn_kwh"] == pytest.approx(total, rel=1e-9)
    assert alone.summary["per_unit"] == {}
    # the trip departs when its turn ends, not when its unit arrived (as a timed trip:
    # at the end of the step that begins at its departure)
    assert per_train["T202"]["departed"] == alone.summary["per_train"]["T202"]["departed"]
    assert per_train["T202"]["departed"] == format_time(t_back + dt)


def unit_delay(res: RunResult, trip: str) -> float:
    delay: float = res.summary["per_unit"]["U1"]["turn_departure_delay_s"][trip]
    return delay


@pytest.mark.sumo
def test_a_late_arrival_delays_the_next_trip_by_the_turnaround(
    run_sumo: Runner, tmp_path: Path
) -> None:
    """Real SUMO and the power network. T101 is timed to reach BETA at 08:03, which it
    cannot (it needs about 5.5 min for the 9.4 km), and its unit's next trip leaves at
    08:05: the turnaround after T101 really came to rest decides, and T202 runs late."""
    data = _circulating(back="08:05", arrival="08:03")
    res = run_sumo(scenario_from(data, tmp_path))
    s = res.summary
    assert res.outcome.status == "finished"
    assert s["safety"] == {"collisions": 0, "emergency_braking": 0, "teleports": 0}
    arr = {(a["train"], a["station"]): a["delay_s"] for a in s["punctuality"]["arrivals"]}
    late_101 = arr[("T101", "BETA")]
    assert late_101 > 60.0
    rest = parse_time("08:03") + late_101  # when T101 came to rest at BETA
    dt = res.engine.dt
    entered, _ = _times(res, "T202")
    assert entered == rest + dt  # T101 leaves a step after rest: the unit is T202 from then
    # it stands the 120 s turnaround from its first step (the engine sees the stop end at
    # the end of the step after it)
    assert _left_first_stop(res, "T202") == entered + TURN_S + dt
    delay = unit_delay(res, "T202")
    assert delay == pytest.approx(entered + TURN_S - parse_time("08:05"))
    # the timetable allows exactly the minimum turnaround: the whole delay carries over
    assert delay >= late_101
    # it carries the delay on: it reaches ALPHA late too, by about as much as it left late
    assert arr[("T202", "ALPHA")] == pytest.approx(delay, abs=30.0)
    assert s["energy_kwh"]["balance_error_kwh"] == pytest.approx(0.0, abs=1e-3)
    assert np.isfinite(s["voltage"]["min_pantograph_voltage_v"])


@pytest.mark.sumo
@pytest.mark.slow
def test_kiss_morning_keeps_time_through_its_turns(run_sumo: Runner) -> None:
    """kiss-3kv.yaml 05:50-08:30 (every trip is in a circulation; units turn at K01, K06
    and K10 after at least 10 min): undisturbed, every turn leaves on time and every
    arrival is within a minute of the timetable (the issue's rule for shipped scenarios)."""
    res = run_sumo(
        REPO / "timetables" / "kiss-3kv.yaml",
        start_s=parse_time("05:50"),
        end_s=parse_time("08:30"),
    )
    s = res.summary
    assert res.outcome.status == "finished"
    assert s["safety"] == {"collisions": 0, "emergency_braking": 0, "teleports": 0}
    delays = [d for u in s["per_unit"].values() for d in u["turn_departure_delay_s"].values()]
    assert len(delays) >= 8  # units turned inside the window
    assert max(delays) <= res.engine.dt
    p = s["punctuality"]
    assert p["not_reached"] == 0
    assert p["within_60_s"] == len([a for a in p["arrivals"] if a["delay_s"] is not None])
    assert abs(s["energy_kwh"]["balance_error_kwh"]) < 1e-3
