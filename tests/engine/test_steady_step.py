"""The fused steady step (``netsim.engine.steady_step``) and the step's head
(``netsim.engine.head``) are the step's separate calls in one: a run with them gives, bit
for bit, the records, energy accounts and trains' state of the same run made with the
separate calls; and it is the step that ran (most steps), the
general path taking over where the solve is not steady. Its arguments are prepared once
while the same trains run on the same supply (``PowerSolver.steady_calls``, ``FusedStep``):
these runs hold that reuse to the separate calls through trains entering and leaving, mode
changes, storage and a supply changed during the run."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from netsim.engine.loop import Control, Engine
from netsim.engine.model import compile_run
from netsim.engine.run import sumo_traffic
from netsim.engine.sinks import ListSink
from netsim.scenario import Scenario, load_scenario
from tests.engine.conftest import REPO, dense_with_delay, scenario_from

pytestmark = pytest.mark.sumo


def _run(name: str | Scenario, start_s: float | None, end_s: float | None, *, fused: bool,
         cache_dir: Path, work: Path, control: Control | None = None,
         ) -> tuple[Engine, ListSink]:  # fmt: skip
    """A run of ``timetables/<name>`` (or of the scenario), fused (the fused step and the
    head) or as separate calls."""
    sc = load_scenario(REPO / "timetables" / name) if isinstance(name, str) else name
    model = compile_run(sc, start_s=start_s, end_s=end_s)
    work.mkdir()
    traffic, vehicles = sumo_traffic(model, cache_dir=cache_dir, work_dir=work, seed=42)
    sink = ListSink()
    engine = Engine(model, traffic, vehicles, sinks=[sink], fused=fused, head=fused)
    engine.run(control=control)
    return engine, sink


def _same_runs(fused: Engine, rec_f: ListSink, apart: Engine, rec_a: ListSink) -> None:
    assert len(rec_f.records) == len(rec_a.records)
    for a, b in zip(rec_f.records, rec_a.records, strict=True):
        assert (a.time_s, a.status, a.load_factor) == (b.time_s, b.status, b.load_factor)
        np.testing.assert_array_equal(a.slot, b.slot)
        np.testing.assert_array_equal(a.train_values, b.train_values)
        for field in ("substation_voltage_v", "substation_current_a", "substation_power_w",
                      "storage_power_w", "storage_soc", "profile_chainage_m",
                      "profile_voltage_v"):  # fmt: skip
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert fused.ledger is not None and apart.ledger is not None
    assert fused.ledger.summary_kwh() == apart.ledger.summary_kwh()
    np.testing.assert_array_equal(fused.ledger.trains.values, apart.ledger.trains.values)
    np.testing.assert_array_equal(fused.ledger.substations.values, apart.ledger.substations.values)
    np.testing.assert_array_equal(fused.state.values, apart.state.values)
    np.testing.assert_array_equal(fused.state.energy.values, apart.state.energy.values)
    assert fused.state.time_s == apart.state.time_s
    np.testing.assert_array_equal(fused.storage_soc(), apart.storage_soc())
    for x, y in zip(fused.tally.excursions, apart.tally.excursions, strict=True):
        np.testing.assert_array_equal(x, y)
    _same_solves(fused.last_solve, apart.last_solve)


def _same_solves(a: Any, b: Any) -> None:
    """Two ``Engine.last_solve``: their results field by field, conductors, chainages."""
    assert (a is None) == (b is None)
    if a is None:
        return
    for field in dataclasses.fields(a[0]):
        np.testing.assert_array_equal(getattr(a[0], field.name), getattr(b[0], field.name))
    np.testing.assert_array_equal(a[1], b[1])
    np.testing.assert_array_equal(a[2], b[2])


def _solves_seen(seen: list[Any]) -> Control:
    """A control that keeps, every 37th step, the engine's ``last_voltage()`` (which a
    steady step answers without making its result) and then its ``last_solve``."""

    def control(engine: Engine) -> bool:
        if engine.steps % 37 == 0:
            seen.append((engine.last_voltage(), engine.last_solve))
        return True

    return control


def _with_trains(sink: ListSink) -> int:
    return sum(r.slot.size > 0 for r in sink.records)


@pytest.mark.parametrize(
    ("name", "start_s", "end_s", "share"),
    [
        # the line's busiest hours begin: trains entering, meeting, mode changes (hand-overs)
        ("direttissima.yaml", 7 * 3600.0, 7 * 3600.0 + 2400.0, 0.9),
        # storage units (their state of charge, their accounts), regeneration between trains;
        # sources at their limits, whose steps the general path solves (about a fifth)
        ("metro-750v.yaml", 7.5 * 3600.0, 7.5 * 3600.0 + 600.0, 0.6),
    ],
)
def test_the_fused_step_gives_the_separate_calls_results(  # noqa: PLR0917
    name: str, start_s: float, end_s: float, share: float, cache_dir: Path, tmp_path: Path
) -> None:
    seen_f: list[Any] = []
    seen_a: list[Any] = []
    fused, rec_f = _run(name, start_s, end_s, fused=True, cache_dir=cache_dir,
                        work=tmp_path / "fused", control=_solves_seen(seen_f))  # fmt: skip
    apart, rec_a = _run(name, start_s, end_s, fused=False, cache_dir=cache_dir,
                        work=tmp_path / "apart", control=_solves_seen(seen_a))  # fmt: skip
    # the last solve read between steps (its voltages, then its result) is the same
    assert len(seen_f) == len(seen_a) > 10
    for (volt_f, solve_f), (volt_a, solve_a) in zip(seen_f, seen_a, strict=True):
        _same_solves(solve_f, solve_a)
        assert (volt_f is None) == (volt_a is None)
        if volt_f is not None:
            for x, y in zip(volt_f[1:], volt_a[1:], strict=True):
                np.testing.assert_array_equal(x, y)
    # the fused step ran, and handed over where the solve was not steady
    assert apart.fused_step.steps == apart.fused_step.handed_over == 0
    assert fused.fused_step.steps > share * _with_trains(rec_f) > 0
    if name.startswith("direttissima"):
        # most hand-overs are the sources changing modes: the passes go on from the call's
        step = fused.fused_step
        assert step.handed_over >= step.resumed > 0.5 * step.handed_over
        # and a good part of them end with the call made for the new modes in place
        assert fused.solver is not None and apart.solver is not None
        assert fused.solver.steady_calls.switched > 0.2 * step.resumed
        assert apart.solver.steady_calls.switched == 0
    # the head made every step with trains, most of them to the signals, and the stops'
    # part (a stop began or ended, a train entered) as separate calls where it had to
    assert apart.head.steps == 0
    assert fused.head.steps == _with_trains(rec_f)
    assert 0 < fused.head.stops_changed < 0.2 * fused.head.steps
    # most steps' head was made in the fused step's call, with the step, where the call
    # holds from one step to the next (the metro's storage units move the sources'
    # parameters every step: its call is prepared again each step, after the head)
    assert apart.fused_step.with_head == 0
    if name.startswith("direttissima"):
        assert fused.fused_step.with_head > 0.5 * fused.head.steps
    _same_runs(fused, rec_f, apart, rec_a)


def test_the_fused_step_follows_a_supply_changed_during_the_run(
    cache_dir: Path, tmp_path: Path
) -> None:
    """A substation out of service and back (live control: the network recompiled, a new
    solver and ledger) between two steps: the fused step's arguments are prepared again,
    and the run is still the separate calls' run."""
    out_s, back_s = 7 * 3600.0 + 600.0, 7 * 3600.0 + 1200.0

    def control(engine: Engine) -> bool:
        if engine.time_s == out_s:
            engine.set_in_service("SSE03", False)
        elif engine.time_s == back_s:
            engine.set_in_service("SSE03", True)
        return True

    runs = [
        _run("direttissima.yaml", 7 * 3600.0, 7 * 3600.0 + 1800.0, fused=fused,
             cache_dir=cache_dir, work=tmp_path / str(fused), control=control)
        for fused in (True, False)
    ]  # fmt: skip
    (fused, rec_f), (apart, rec_a) = runs
    assert fused.supply_changes == apart.supply_changes == 2
    assert fused.fused_step.steps > 0.9 * _with_trains(rec_f)
    _same_runs(fused, rec_f, apart, rec_a)
    # (the outage showed: SSE03 delivered nothing while it was out)
    out = [r for r in rec_f.records if out_s + 1.0 < r.time_s < back_s]
    assert out and all(r.substation_power_w[2] == 0.0 for r in out)


def test_the_head_follows_red_signals_as_the_separate_calls(
    cache_dir: Path, tmp_path: Path
) -> None:
    """Followers behind a held train (the dense timetable of ``test_coupled``): their red
    signals ahead change in steps where no stop begins or ends, the head's own; the run is
    still the separate calls' run."""
    sc = scenario_from(dense_with_delay(), tmp_path, "dense")
    runs = [_run(sc, None, None, fused=fused, cache_dir=cache_dir, work=tmp_path / str(fused))
            for fused in (True, False)]  # fmt: skip
    (fused, rec_f), (apart, rec_a) = runs
    assert fused.head.signals_changed > 0
    _same_runs(fused, rec_f, apart, rec_a)
