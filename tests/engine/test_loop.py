"""The step loop's own logic, with the in-memory traffic twin (real network and routes)."""

from __future__ import annotations

import gc
import math
from pathlib import Path

import numpy as np
import pytest

from netsim.engine.loop import Engine
from netsim.engine.model import compile_run
from netsim.engine.record import StepRecord
from netsim.engine.run import RunOptions, run_scenario
from netsim.engine.sinks import ListSink
from netsim.scenario import load_scenario
from tests.engine.conftest import REPO, Runner, fake_traffic

TINY = REPO / "timetables" / "tiny.yaml"
# the twin replaces libsumo, but the routes come from a real network built by netconvert
pytestmark = pytest.mark.sumo


def test_tiny_runs_both_trains_to_their_last_stop(run_fake: Runner) -> None:
    res = run_fake(TINY)
    s = res.summary
    assert res.outcome.status == "finished"
    assert s["trains"] == 2
    p = s["punctuality"]
    assert p["not_reached"] == 0 and p["stops"] == 2
    e = s["energy_kwh"]
    # the line balances: substations = traction − accepted regeneration + losses
    throughput = e["substations_delivered_kwh"] + e["regeneration_at_pantographs_kwh"]
    assert abs(e["balance_error_kwh"]) <= 1e-9 * throughput
    sub_in = e["substations_delivered_kwh"] - e["substations_returned_kwh"]
    net_trains = e["traction_at_pantographs_kwh"] - e["regeneration_at_pantographs_kwh"]
    assert math.isclose(sub_in, net_trains + e["line_losses_kwh"], rel_tol=1e-9)
    # trains' and power ledgers meet at the pantographs: the demand is reckoned at the
    # step's mean speed, so the power solved × dt is the work the train then does
    assert abs(e["traffic_vs_power_pantograph_kwh"]) < 1e-4 * e["traction_at_pantographs_kwh"]
    v = s["voltage"]
    assert 2000.0 < v["min_pantograph_voltage_v"] < 3600.0
    assert v["max_pantograph_voltage_v"] <= 3900.0 + 1e-6


def test_ideal_supply_accepts_every_regeneration(run_fake: Runner) -> None:
    s = run_fake(TINY, power=False).summary
    e = s["energy_kwh"]
    assert e["onboard_resistors_kwh"] == 0.0
    assert e["regeneration_at_pantographs_kwh"] > 0.0
    assert s["voltage"] == {"supply": "ideal"}


def test_warm_start_keys_are_the_running_trains_slots(cache_dir: Path, tmp_path: Path) -> None:
    """Trains enter, run side by side on two tracks and leave: every solve is keyed by the
    slots of exactly the running trains, so none warm-starts from another's state."""
    model = compile_run(load_scenario(TINY))
    traffic, vehicles = fake_traffic(model, cache_dir=cache_dir, work_dir=tmp_path, seed=1)
    engine = Engine(model, traffic, vehicles)
    assert engine.solver is not None
    counts = set()
    while engine.time_s < model.end_s and not engine.slots.finished.all():
        rec = engine.step()
        if rec is None:
            continue
        keys = engine.solver._tr_keys
        assert keys is not None
        np.testing.assert_array_equal(keys, engine.slots.active)
        counts.add(rec.slot.size)
    assert counts == {1, 2}  # alone, side by side, alone again
    traffic.close()


def test_records_follow_trains_by_id(cache_dir: Path) -> None:
    sink = ListSink()
    res = run_scenario(
        TINY, RunOptions(cache_dir=cache_dir), sinks=[sink], traffic_factory=fake_traffic
    )
    ids = res.engine.model.vehicle_ids
    seen: dict[str, list[float]] = {}
    for rec in sink.records:
        assert np.all(np.diff(rec.slot) > 0)  # slot order, no duplicates
        assert np.all(np.isfinite(rec.pantograph_voltage_v))
        for k, x in zip(rec.slot, rec.chainage_m, strict=True):
            seen.setdefault(ids[k], []).append(float(x))
    # T101 runs up (chainage increasing), T202 down; each trace belongs to one train
    assert np.all(np.diff(seen["T101"]) >= -1e-9)
    assert np.all(np.diff(seen["T202"]) <= 1e-9)
    assert seen["T101"][-1] > 9000 and seen["T202"][-1] < 1000


def test_a_model_runs_twice_the_same(cache_dir: Path, tmp_path: Path) -> None:
    """Two engines of one compiled model give the same energy (the first one's masking of
    the fleet's auxiliaries does not leak into the second)."""
    model = compile_run(load_scenario(TINY))
    totals = []
    for _ in range(2):
        traffic, vehicles = fake_traffic(model, cache_dir=cache_dir, work_dir=tmp_path, seed=1)
        engine = Engine(model, traffic, vehicles)
        engine.run()
        totals.append(engine.state.energy.auxiliaries_j.sum())
    assert totals[0] > 0.0
    assert totals[1] == totals[0]


def test_the_setup_is_out_of_the_collectors_way_only_while_the_run_steps(
    run_fake: Runner,
) -> None:
    frozen: list[int] = []

    class FreezeSink(ListSink):
        def step(self, record: StepRecord) -> None:
            frozen.append(gc.get_freeze_count())

    assert gc.get_freeze_count() == 0
    run_fake(TINY, sinks=[FreezeSink()])
    # every step ran with the objects of the setup frozen (a full collection does not walk
    # them: tens of ms in the middle of a live run), and the run gave them back after
    assert frozen and min(frozen) > 1000
    assert gc.get_freeze_count() == 0
