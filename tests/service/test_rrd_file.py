"""A real recording of a real run (SUMO, the power solver, rerun-sdk's file sink), read
back with rerun-sdk's reader and compared with the same run's Parquet results."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq  # type: ignore[import-untyped]
import pytest

from netsim.engine.run import RunOptions, RunResult, recording_sink, run_scenario
from netsim.engine.sinks import ListSink
from tests.service.recordings import tiny_with_storage
from tests.service.rrd import Entity, read_rrd

pytestmark = pytest.mark.sumo
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunResult, Path, Path]:
    """tiny.yaml with a supercapacitor, run once with Parquet results and a recording."""
    tmp = tmp_path_factory.mktemp("rec")
    scenario = tiny_with_storage(tmp)
    out, rrd = tmp / "out", tmp / "tiny.rrd"
    result = run_scenario(scenario, RunOptions(out_dir=out, rrd=rrd, cache_dir=tmp / "cache"))
    assert result.outcome.status == "finished"
    return result, out, rrd


def _table(path: Path) -> dict[str, np.ndarray[Any, Any]]:
    return {k: np.asarray(v) for k, v in pq.read_table(path).to_pydict().items()}


def _at(ent: Entity, times_s: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    t, v = ent.series()
    idx = np.searchsorted(t, times_s)
    assert np.all(idx < t.size) and np.allclose(t[idx], times_s), "a sampled time is missing"
    return v[idx]


def test_recording_matches_the_parquet_results(recorded: tuple[RunResult, Path, Path]) -> None:
    result, out, rrd = recorded
    ents = read_rrd(rrd)
    t0 = result.engine.model.scenario.simulation.start
    trains = _table(out / "trains.parquet")
    ids = sorted(set(trains["train_id"]))
    # every train present, with a row for each of its Parquet rows
    assert sorted(p.rsplit("/", 1)[1] for p in ents if p.startswith("trains/speed_kmh/")) == ids
    rng = np.random.default_rng(7)
    for tid in ids:
        mine = trains["train_id"] == tid
        times = trains["time_s"][mine] - t0
        assert ents[f"trains/speed_kmh/{tid}"].series()[0].size == times.size
        pick = np.sort(rng.choice(times.size, size=min(25, times.size), replace=False))
        at = times[pick]
        speed = trains["speed_m_per_s"][mine][pick] * 3.6
        np.testing.assert_allclose(_at(ents[f"trains/speed_kmh/{tid}"], at), speed, rtol=1e-12)
        volts = trains["pantograph_voltage_v"][mine][pick]
        np.testing.assert_allclose(_at(ents[f"trains/voltage_v/{tid}"], at), volts, rtol=1e-12)
        power = trains["pantograph_power_w"][mine][pick] / 1e6
        np.testing.assert_allclose(_at(ents[f"trains/power_mw/{tid}"], at), power, rtol=1e-12)
    storage = _table(out / "storage.parquet")
    times = storage["time_s"] - t0
    pick = np.linspace(0, times.size - 1, 30).astype(int)
    soc = _at(ents["storage/soc/SC_MID"], times[pick])
    np.testing.assert_allclose(soc, storage["soc"][pick], rtol=1e-12)
    assert np.ptp(storage["soc"]) > 1e-4  # the storage did work: the check could fail
    subs = _table(out / "substations.parquet")
    a = subs["substation_id"] == "SSE_A"
    got = _at(ents["substations/voltage_v/SSE_A"], subs["time_s"][a][::40] - t0)
    np.testing.assert_allclose(got, subs["voltage_v"][a][::40], rtol=1e-12)


def test_map_is_static_and_trains_move(recorded: tuple[RunResult, Path, Path]) -> None:
    result, out, rrd = recorded
    ents = read_rrd(rrd)
    for name in ("tracks", "stations", "substations", "storage", "legend"):
        ent = ents[f"map/{name}"]
        assert ent.static and not ent.times_s, f"map/{name} should be static only"
    assert ents["map/substations"].static["Points2D:labels"] == ["SSE_A", "SSE_B"]
    trains = ents["map/trains"]
    # a row at each step with a train running (the Parquet table has its trains)
    t0 = result.engine.model.scenario.simulation.start
    steps = np.unique(_table(out / "trains.parquet")["time_s"]) - t0
    np.testing.assert_allclose(trains.times_s, steps)
    labels = {lab for row in trains.rows["Points2D:labels"] for lab in row}
    assert labels == set(result.engine.model.vehicle_ids)
    # chainage along x in km: the trains' x spans most of the 10 km line
    xs = [p[0] for row in trains.rows["Points2D:positions"] for p in row]
    assert min(xs) < 1.0 and max(xs) > 9.0
    prof = ents["profile/voltage_v/1"]
    assert prof.times_s and prof.times_s[1] - prof.times_s[0] == pytest.approx(60.0)


def test_energy_ledger_ends_at_the_summary(recorded: tuple[RunResult, Path, Path]) -> None:
    _, out, rrd = recorded
    ents = read_rrd(rrd)
    energy = json.loads((out / "summary.json").read_text())["energy_kwh"]
    for mine, theirs in (
        ("substation_delivered_kwh", "substations_delivered_kwh"),
        ("traction_kwh", "traction_at_pantographs_kwh"),
        ("regen_to_trains_kwh", "regeneration_to_other_trains_kwh"),
        ("storage_charged_kwh", "storage_charged_kwh"),
        ("losses_kwh", "line_losses_kwh"),
    ):
        _, v = ents[f"energy/{mine}"].series()
        # summary.json rounds to 6 decimals
        assert v[-1] == pytest.approx(energy[theirs], rel=1e-9, abs=1e-6)
        assert np.all(np.diff(v) >= -1e-12)  # running totals never fall


def test_ctrl_c_leaves_a_complete_file(tmp_path: Path) -> None:
    """Ctrl-C in the middle of the run: finish() writes the footer, so the file opens as a
    store (which needs the footer), with the steps run until then."""
    from rerun.chunk import RrdReader

    rrd = tmp_path / "stopped.rrd"
    sink, steps = recording_sink(rrd), ListSink()

    def progress(engine: Any) -> None:
        if engine.steps == 200:
            raise KeyboardInterrupt

    options = RunOptions(cache_dir=tmp_path / "cache")
    tiny = REPO / "timetables" / "tiny.yaml"
    res = run_scenario(tiny, options, sinks=[sink, steps], progress=progress)
    assert res.outcome.status == "interrupted"
    RrdReader(rrd).store()  # raises on a file without its footer
    t, _ = read_rrd(rrd)["substations/voltage_v/SSE_A"].series()
    assert t.size == len(steps.records) > 100


_CRASH = """
import os, signal, time
from netsim.engine.run import RunOptions, run_scenario
from netsim.service.recording import RecordingSink
from netsim.service.rerun_recorder import RerunRecorder
sink = RecordingSink(RerunRecorder({rrd!r}), batch_steps=50, batch_wall_s=1e9)
def progress(engine):
    if sink.batches == 4:
        time.sleep(1.0)  # rerun's writer thread empties its queue
        os.kill(os.getpid(), signal.SIGKILL)
run_scenario({scenario!r}, RunOptions(cache_dir={cache!r}), sinks=[sink], progress=progress)
"""


def test_after_a_crash_what_was_logged_is_readable(tmp_path: Path) -> None:
    rrd = tmp_path / "crashed.rrd"
    code = _CRASH.format(
        rrd=str(rrd), scenario=str(REPO / "timetables" / "tiny.yaml"), cache=str(tmp_path)
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], env=env, timeout=300, check=False
    )
    assert proc.returncode == -signal.SIGKILL
    from rerun.error_utils import RerunWarning

    with pytest.warns(RerunWarning, match="no footer"):  # killed: no footer, but readable
        ents = read_rrd(rrd)
    t, _ = ents["substations/voltage_v/SSE_A"].series()
    # the four batches of 50 steps handed over before the kill
    assert t.size == 200
