"""The recording sink's own logic against the in-memory twin of the recorder: batching,
trains entering and leaving, units, state colours, the static map, the energy ledger."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from netsim.engine.sinks import RunOutcome
from netsim.power.ledger import EnergyLedger
from netsim.power.solver import compile_network
from netsim.service.line_map import OUT_OF_SERVICE_COLOR, STATE_COLORS, STATE_NAMES, LineMap
from netsim.service.recorder import MemoryRecorder
from netsim.service.recording import (
    COASTING,
    CURTAILED,
    ELECTRIC,
    PNEUMATIC,
    STANDING,
    TRACTION,
    RecordingSink,
    entity_part,
    train_state,
)
from tests.service.recordings import record, tiny_model

DONE = RunOutcome("finished", "", 0.0)


def test_entity_part_escapes_as_rerun_does() -> None:
    rr = pytest.importorskip("rerun")
    for name in ("FR9501", "T1:2", "a+b", "x.y", "a-b_c", "Ü", "a b", "1/2"):
        assert entity_part(name) == rr.escape_entity_path_part(name)


def test_train_state_names_each_case() -> None:
    #              standing coasting traction electric curtailed pneumatic
    speed = np.array([0.0, 20.0, 20.0, 20.0, 20.0, 20.0])
    traction = np.array([0.0, 0.0, 5e4, 0.0, 0.0, 0.0])
    electric = np.array([0.0, 0.0, 0.0, 5e4, 5e4, 1e3])
    pneumatic = np.array([3e4, 0.0, 0.0, 1e3, 0.0, 5e4])
    curtailed = np.array([0.0, 0.0, 0.0, 0.0, 2e5, 0.0])
    got = train_state(speed, traction, electric, pneumatic, curtailed)
    assert list(got) == [STANDING, COASTING, TRACTION, ELECTRIC, CURTAILED, PNEUMATIC]
    assert len(STATE_NAMES) == len(STATE_COLORS) == 6


def test_batches_are_columns_and_trains_keep_their_own_rows(tmp_path: Path) -> None:
    model = tiny_model(tmp_path)
    t0 = model.scenario.simulation.start
    rec = MemoryRecorder()
    sink = RecordingSink(rec, batch_steps=4)
    sink.start(model)
    # slot 0 runs in steps 0..6, slot 1 enters at step 3 and runs to the end (9)
    for i in range(10):
        slots = [s for s, (a, b) in enumerate([(0, 6), (3, 9)]) if a <= i <= b]
        sink.step(record(model, t0 + 100.0 + i, slots))
    assert sink.batches == 2  # after steps 4 and 8; the rest waits for finish
    sink.finish(DONE)
    assert rec.closed and sink.batches == 3
    ids = model.vehicle_ids
    t, v = rec.series_of(f"trains/speed_kmh/{ids[0]}")
    np.testing.assert_allclose(t, 100.0 + np.arange(7))  # sim_time: since the scenario start
    np.testing.assert_allclose(v, 10.0 * 3.6)
    t, v = rec.series_of(f"trains/speed_kmh/{ids[1]}")
    np.testing.assert_allclose(t, 100.0 + np.arange(3, 10))
    np.testing.assert_allclose(v, 11.0 * 3.6)
    _, p = rec.series_of(f"trains/power_mw/{ids[1]}")
    np.testing.assert_allclose(p, 2.0)
    _, u = rec.series_of(f"trains/voltage_v/{ids[1]}")
    np.testing.assert_allclose(u, 3001.0)
    assert set(rec.series) >= {f"trains/{q}/{ids[0]}" for q in ("current_a", "traction_kn")}
    # the map: one row per step, as many points as trains ran, labelled by id
    moving = rec.moving["map/trains"]
    lengths = np.concatenate([c.lengths for c in moving])
    assert list(lengths) == [1, 1, 1, 2, 2, 2, 2, 1, 1, 1]
    labels = [lab for c in moving for lab in c.labels]
    assert labels.count(ids[0]) == 7 and labels.count(ids[1]) == 7
    clock = [lab for c in rec.moving["map/clock"] for lab in c.labels]
    assert clock[0] == "08:01:40" and len(clock) == 10


def test_calls_do_not_grow_with_the_values(tmp_path: Path) -> None:
    """One call per entity group and batch: 10 or 500 steps of one batch, same calls."""
    model = tiny_model(tmp_path)
    t0 = model.scenario.simulation.start
    calls = []
    for n in (10, 500):
        rec = MemoryRecorder()
        sink = RecordingSink(rec, batch_steps=1000)
        sink.start(model)
        for i in range(n):
            sink.step(record(model, t0 + i, [0, 1]))
        sink.finish(DONE)
        calls.append(rec.calls)
        _, soc = rec.series_of(f"storage/soc/{model.power.storage_ids[0]}")  # type: ignore[union-attr]
        assert soc.size == n
    assert calls[0] == calls[1]


def test_sources_profile_and_states(tmp_path: Path) -> None:
    model = tiny_model(tmp_path)
    t0 = model.scenario.simulation.start
    rec = MemoryRecorder()
    sink = RecordingSink(rec, batch_steps=3)
    sink.start(model)
    sink.step(record(model, t0 + 60.0, [0, 1], traction_n=1e5, profile=True))
    sink.step(record(model, t0 + 61.0, [0, 1], speed=0.0))
    sink.finish(DONE)
    assert model.power is not None
    sub = model.power.substation_ids
    _, v = rec.series_of(f"substations/voltage_v/{sub[1]}")
    np.testing.assert_allclose(v, 3501.0)
    _, p = rec.series_of(f"substations/power_mw/{sub[0]}")
    np.testing.assert_allclose(p, 0.35)
    _, q = rec.series_of(f"storage/power_mw/{model.power.storage_ids[0]}")
    np.testing.assert_allclose(q, -0.2)
    colors = rec.moving["map/trains"][0].colors
    assert [tuple(c) for c in colors[:2]] == [STATE_COLORS[TRACTION]] * 2
    # the second step: the train of slot 0 stands (0 m/s), slot 1 coasts at 1 m/s
    assert [tuple(c) for c in colors[2:]] == [STATE_COLORS[STANDING], STATE_COLORS[COASTING]]
    # the profile: once (only the first step had one), x in km, volts scaled upwards
    lm = LineMap(model)
    strips = rec.lines[f"profile/voltage_v/{model.track_ids[1]}"][0]
    assert strips.times_s.tolist() == [60.0]
    xy = strips.strips[0]
    np.testing.assert_allclose(xy[:, 0], np.linspace(0.0, 10.0, 21))
    np.testing.assert_allclose(xy[:, 1] / -lm.volt_scale, 3600.0 - xy[:, 0] * 20.0)
    dots = rec.moving["profile/trains"][0]
    np.testing.assert_allclose(dots.positions[:, 1] / -lm.volt_scale, [3000.0, 3001.0])


def test_static_map_and_out_of_service(tmp_path: Path) -> None:
    model = tiny_model(tmp_path, out_of_service="SSE_B")
    rec = MemoryRecorder()
    sink = RecordingSink(rec)
    sink.start(model)
    assert rec.begun
    tracks = rec.statics["map/tracks"]
    assert tracks.strips is not None and len(tracks.strips) == len(model.track_ids)
    subs = rec.statics["map/substations"]
    assert subs.labels == ("SSE_A", "SSE_B (out of service)")
    assert subs.colors[1] == OUT_OF_SERVICE_COLOR
    assert rec.statics["map/storage"].labels == ("SC_MID",)
    np.testing.assert_allclose(rec.statics["map/storage"].positions[:, 0], [5.0])
    names = [s.name for s in model.scenario.line.stations]
    assert rec.statics["map/stations"].labels == tuple(names)
    limits = rec.statics["profile/limits"]
    assert any("Umax2 3900 V" in lab for lab in limits.labels)
    assert any("Umin1 2000 V" in lab for lab in limits.labels)
    sink.finish(DONE)
    sink.finish(DONE)  # a second finish does nothing
    assert rec.closed


def test_energy_ledger_sampled_and_final(tmp_path: Path) -> None:
    model = tiny_model(tmp_path)
    assert model.power is not None
    ledger = EnergyLedger.for_network(compile_network(model.power.tables))
    t0 = model.scenario.simulation.start
    rec = MemoryRecorder()
    sink = RecordingSink(rec, batch_steps=50, energy_every_s=30.0)
    sink.start(model)
    for i in range(95):
        ledger.traction_j = 3.6e6 * i  # i kWh after step i
        r = record(model, t0 + i, [0])
        r.ledger = ledger
        sink.step(r)
    sink.finish(DONE)
    t, kwh = rec.series_of("energy/traction_kwh")
    # every 30 s, and the totals at the last step
    np.testing.assert_allclose(t, [0.0, 30.0, 60.0, 90.0, 94.0])
    np.testing.assert_allclose(kwh, [0.0, 30.0, 60.0, 90.0, 94.0])
    assert set(ledger.summary_kwh()) == {
        p.removeprefix("energy/") for p in rec.series if p.startswith("energy/")
    }
