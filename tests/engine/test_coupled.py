"""The coupling works: real SUMO, real networks from netconvert, the power solver each step.

Each test compares runs of one scenario that differ in one thing and checks the physics
points the way it must (and by how much where a closed form gives it)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest

from tests.engine.conftest import Runner, dense_with_delay, scenario_from, tiny_data

pytestmark = pytest.mark.sumo


def _only(data: dict[str, Any], service: str) -> dict[str, Any]:
    out = copy.deepcopy(data)
    out["timetable"]["services"] = [s for s in out["timetable"]["services"] if s["id"] == service]
    return out


def _exchange_data() -> dict[str, Any]:
    """T202 runs down into ALPHA and brakes there while T101 starts away from ALPHA."""
    data = tiny_data()
    up, down = data["timetable"]["services"]
    up["departure"] = "08:04:15"
    up["stops"] = [
        {"station": "ALPHA", "departure": "08:04:15"},
        {"station": "BETA", "arrival": "08:12"},
    ]
    down["departure"] = "08:00"
    down["stops"] = [
        {"station": "BETA", "departure": "08:00"},
        {"station": "ALPHA", "arrival": "08:07"},
    ]
    return data


def test_braking_train_feeds_the_accelerating_one(run_sumo: Runner, tmp_path: Path) -> None:
    data = _exchange_data()
    both = run_sumo(scenario_from(data, tmp_path, "both")).summary["energy_kwh"]
    up = run_sumo(scenario_from(_only(data, "T101"), tmp_path, "up")).summary["energy_kwh"]
    down = run_sumo(scenario_from(_only(data, "T202"), tmp_path, "down")).summary["energy_kwh"]
    assert both["regeneration_to_other_trains_kwh"] > 1.0
    alone = up["substations_delivered_kwh"] + down["substations_delivered_kwh"]
    # what the substations save is what one train's regeneration fed the other
    saved = alone - both["substations_delivered_kwh"]
    assert saved > 0.5 * both["regeneration_to_other_trains_kwh"]
    refused_alone = (
        up["regeneration_refused_by_line_kwh"] + down["regeneration_refused_by_line_kwh"]
    )
    assert both["regeneration_refused_by_line_kwh"] < refused_alone
    for e in (both, up, down):
        assert abs(e["balance_error_kwh"]) < 1e-6


def _weak(data: dict[str, Any]) -> dict[str, Any]:
    """Only SSE_A feeds (SSE_B out of service), over a thinner catenary."""
    out = copy.deepcopy(data)
    for c in out["power_supply"]["conductors"]:
        c["catenary_resistance_ohm_per_km"] = 0.12
    out["power_supply"]["substations"][1]["in_service"] = False
    return out


def test_weak_supply_slows_the_trains(run_sumo: Runner, tmp_path: Path) -> None:
    """T202 starts at BETA, 10 km from the only substation left in service."""
    from netsim.engine.sinks import ListSink

    data = _only(tiny_data(), "T202")
    strong = run_sumo(scenario_from(data, tmp_path, "strong")).summary
    sink = ListSink()
    weak = run_sumo(scenario_from(_weak(data), tmp_path, "weak"), sinks=[sink]).summary
    # the records hold the efforts as applied after the line's answer: their work over the
    # steps is the trains' ledger's traction work (the cut traction, not the requested)
    work = sum(
        float(r.traction_n[0]) * (float(r.speed_m_per_s[0]) + 0.5 * float(
            r.acceleration_m_per_s2[0]) * r.step_s) * r.step_s
        for r in sink.records
    )  # fmt: skip
    ledger = weak["per_train"]["T202"]["traction_at_wheel_kwh"] * 3.6e6
    assert abs(work - ledger) < 0.01 * ledger
    assert weak["out_of_service"] == ["SSE_B"]
    assert weak["voltage"]["min_pantograph_voltage_v"] < 2000.0  # in the limitation ramp
    assert strong["voltage"]["min_pantograph_voltage_v"] > 3000.0
    assert weak["energy_kwh"]["unserved_traction_kwh"] > 1.0
    t_strong = strong["punctuality"]["arrivals"][0]["delay_s"]
    t_weak = weak["punctuality"]["arrivals"][0]["delay_s"]
    assert t_weak > t_strong + 5.0  # traction limited by the voltage: the trip takes longer
    assert (
        weak["voltage"]["mean_useful_voltage_line_v"]
        < strong["voltage"]["mean_useful_voltage_line_v"]
    )


def _with_resistor(data: dict[str, Any], max_regen_v: float) -> dict[str, Any]:
    out = copy.deepcopy(data)
    rs = out["rolling_stock"]["emu"]
    rs["braking"]["electric"]["rheostat_max_power_w"] = 4.0e6
    rs["max_regen_voltage_v"] = max_regen_v
    return out


def _supercap(data: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(data)
    out["power_supply"]["storage"] = [
        {
            "id": "SC_B",
            "chainage_m": 10000,
            "tracks": ["1", "2"],
            "technology": "supercapacitor",
            "capacity_kwh": 60,
            "rated_voltage_v": 3900,
            "series_resistance_ohm": 0.05,
            "max_power_w": 4.0e6,
            "soc_initial": 0.3,
            "control": {"mode": "converter", "charge_above_v": 3700, "discharge_below_v": 3500},
        }
    ]
    return out


def _reversible_far(data: dict[str, Any]) -> dict[str, Any]:
    """SSE_A (10 km from where T101 brakes) inverts above 3800 V."""
    out = copy.deepcopy(data)
    sse_a = out["power_supply"]["substations"][0]
    sse_a["type"] = "reversible"
    sse_a["inverter_voltage_v"] = 3800
    return out


def test_low_receptivity_burns_regeneration_on_board(run_sumo: Runner, tmp_path: Path) -> None:
    """Diode substations and no other train: a braking train's regeneration has nowhere to go
    and is burned on board. A reversible substation far away takes more of it the higher the
    regeneration limit (its return current grows with the voltage the train may raise);
    storage beside the braking point takes most of it."""
    alone = _only(tiny_data(), "T101")
    solo = run_sumo(scenario_from(_with_resistor(alone, 3900.0), tmp_path, "a")).summary
    e = solo["energy_kwh"]
    assert e["onboard_resistors_kwh"] > 5.0
    assert e["regeneration_at_pantographs_kwh"] < 0.01 * e["onboard_resistors_kwh"]
    assert solo["voltage"]["max_pantograph_voltage_v"] <= 3900.0 + 1e-6
    far = _reversible_far(alone)
    low = run_sumo(scenario_from(_with_resistor(far, 3900.0), tmp_path, "l")).summary
    high = run_sumo(scenario_from(_with_resistor(far, 4300.0), tmp_path, "h")).summary
    burned = [x["energy_kwh"]["onboard_resistors_kwh"] for x in (solo, low, high)]
    assert burned[0] > burned[1] > burned[2]
    assert (
        high["energy_kwh"]["regeneration_to_grid_kwh"]
        > low["energy_kwh"]["regeneration_to_grid_kwh"]
        > 0.0
    )
    assert 3900.0 < high["voltage"]["max_pantograph_voltage_v"] <= 4300.0 + 1e-6
    stored = run_sumo(scenario_from(_supercap(_with_resistor(alone, 3900.0)), tmp_path, "s"))
    s = stored.summary
    assert s["energy_kwh"]["onboard_resistors_kwh"] < 0.5 * burned[0]
    assert s["energy_kwh"]["regeneration_to_storage_kwh"] > 1.0
    soc = s["per_storage"]["SC_B"]["final_soc"]
    assert 0.3 < soc <= 0.95  # charged by the braking, within its limits


def test_cli_run_writes_summary_and_parquet(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import json

    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    outs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        res = run_cli("run", "timetables/tiny.yaml", "--out", str(out), "--quiet", timeout=300)
        assert res.code == 0, res.err
        assert "energy (kWh)" in res.out and "Traceback" not in res.err
        outs.append(json.loads((out / "summary.json").read_text()))
    trains = pq.read_table(tmp_path / "run0" / "trains.parquet")
    assert set(trains.column_names) >= {
        "time_s", "train_id", "track", "chainage_m", "speed_m_per_s", "acceleration_m_per_s2",
        "traction_n", "electric_brake_n", "pneumatic_brake_n", "pantograph_power_w",
        "pantograph_voltage_v", "current_a", "curtailed_power_w",
    }  # fmt: skip
    assert set(trains.column("train_id").to_pylist()) == {"T101", "T202"}
    for name in ("substations", "voltage_profile"):
        assert pq.read_table(tmp_path / "run0" / f"{name}.parquet").num_rows > 0
    s = outs[0]
    assert s["safety"] == {"collisions": 0, "emergency_braking": 0, "teleports": 0}
    assert s["scenario"]["name"] == "tiny" and len(s["scenario"]["sha256"]) == 64
    # determinism: the same inputs give the same summary, apart from the clocks
    for d in outs:
        for key in ("wall_time_s", "realtime_factor", "setup_s"):
            d.pop(key)
    assert outs[0] == outs[1]


def test_half_second_step_changes_little(run_sumo: Runner) -> None:
    tiny = Path(__file__).resolve().parents[2] / "timetables" / "tiny.yaml"
    one = run_sumo(tiny, step_s=1.0).summary
    half = run_sumo(tiny, step_s=0.5).summary
    for key in ("substations_delivered_kwh", "traction_at_pantographs_kwh"):
        a, b = one["energy_kwh"][key], half["energy_kwh"][key]
        assert abs(a - b) <= 0.02 * b, (key, a, b)
    for a, b in zip(one["punctuality"]["arrivals"], half["punctuality"]["arrivals"], strict=True):
        assert abs(a["delay_s"] - b["delay_s"]) <= 3.0


@pytest.mark.slow
def test_followers_wait_at_signals_behind_a_delayed_train(run_sumo: Runner, tmp_path: Path) -> None:
    from netsim.engine.sinks import ListSink

    sink = ListSink()
    res = run_sumo(scenario_from(dense_with_delay(), tmp_path, "dense"), sinks=[sink])
    s = res.summary
    assert res.outcome.status == "finished"
    assert s["safety"] == {"collisions": 0, "emergency_braking": 0, "teleports": 0}
    assert s["punctuality"]["not_reached"] == 0
    ids = res.engine.model.vehicle_ids
    length = 105.0
    block = 2000.0
    waited_at_signal = False
    for rec in sink.records:
        pos = {ids[k]: x for k, x in zip(rec.slot, rec.chainage_m, strict=True)}
        speed = {ids[k]: v for k, v in zip(rec.slot, rec.speed_m_per_s, strict=True)}
        for lead, follow in (("T101", "T103"), ("T103", "T105")):
            if lead in pos and follow in pos:
                tail = pos[lead] - length
                assert pos[follow] < tail  # order kept, never overlapping
                # never two trains in one block: the follower's head is in an earlier block
                assert int(pos[follow] // block) < int(tail // block) or tail % block == 0
                if speed[follow] == 0.0 and 3000.0 < pos[follow] < 4000.0:
                    waited_at_signal = True
    assert waited_at_signal  # T103 stood before the 4 km signal while T101 dwelt at GAMMA
    arr = {(a["train"], a["station"]): a["delay_s"] for a in s["punctuality"]["arrivals"]}
    assert arr[("T103", "BETA")] > 60.0  # the follower was delayed by the held train
    # the drivers see the red signals and brake for them themselves: what SUMO still takes
    # away (its stop approach, car following) is a small part of the braking (with drivers
    # blind to signals SUMO braked them and took 216 kWh, more than all the braking booked)
    e = s["energy_kwh"]
    braking = e["pneumatic_brake_heat_kwh"] + e["regeneration_at_pantographs_kwh"]
    assert -e["sumo_speed_correction_kwh"] < 0.1 * braking


@pytest.mark.slow
def test_ctrl_c_writes_the_results_so_far(tmp_path: Path) -> None:
    """SIGINT during a long run: exit 130, summary and Parquet files of the steps so far."""
    import json
    import os
    import select
    import signal
    import subprocess
    import sys
    import time

    repo = Path(__file__).resolve().parents[2]
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(repo))
    proc = subprocess.Popen(
        # a window far longer than the test's 2 s of stepping (06:00-10:00 had become short
        # enough that the signal came while the results were written)
        [sys.executable, "-m", "netsim", "run", "timetables/direttissima.yaml",
         "--from", "06:00", "--until", "22:00", "--out", str(out)],
        cwd=repo, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    assert proc.stderr is not None
    # the progress bar (on stderr) shows the real-time factor once stepping: interrupt then
    seen = b""
    deadline = time.monotonic() + 180.0
    while b"real time" not in seen and time.monotonic() < deadline and proc.poll() is None:
        ready, _, _ = select.select([proc.stderr], [], [], 1.0)
        if ready:
            seen += os.read(proc.stderr.fileno(), 4096)
    assert b"real time" in seen, seen.decode(errors="replace")
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _stdout, rest = proc.communicate(timeout=120)
    stderr = (seen + rest).decode(errors="replace")
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"]["status"] == "interrupted"
    assert summary["steps"] > 0
