"""The warm-up before the first step: every kernel of the step loaded, the run unchanged."""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from netsim import jit
from netsim.engine.loop import Engine
from netsim.engine.model import compile_run
from netsim.engine.sinks import ListSink
from netsim.power import steady
from netsim.scenario import load_scenario
from tests.engine.conftest import REPO, fake_traffic

TINY = REPO / "timetables" / "tiny.yaml"
pytestmark = pytest.mark.sumo  # (the routes come from a real network built by netconvert)

#: every module with compiled kernels (``netsim.jit``)
_KERNEL_MODULES = tuple(
    importlib.import_module("netsim." + rel.removesuffix(".py").replace("/", "."))
    for rel in jit.KERNEL_MODULES
)


def _variants() -> dict[str, int]:
    """How many compiled variants each kernel of the step has loaded in this process."""
    return {
        f"{m.__name__}.{name}": len(obj.overloads)
        for m in _KERNEL_MODULES
        for name, obj in vars(m).items()
        if isinstance(obj, CPUDispatcher)
    }


def test_no_kernel_is_loaded_in_the_run_after_the_warm_up(cache_dir: Path, tmp_path: Path) -> None:
    """Every kernel the steps call, with the types they call it with, was loaded before the
    first step (else numba loads it in the middle of the run: a stall of milliseconds to a
    quarter of a second, the GIL held)."""
    model = compile_run(load_scenario(TINY))
    traffic, vehicles = fake_traffic(model, cache_dir=cache_dir, work_dir=tmp_path, seed=1)
    engine = Engine(model, traffic, vehicles)
    before = _variants()
    assert before[f"{steady.__name__}._step"] >= 1  # the warm-up ran the steady solve
    engine.run()
    assert engine.steps > 100
    after = _variants()
    assert {k: (before[k], v) for k, v in after.items() if v != before[k]} == {}


def test_the_warm_up_changes_nothing_of_the_run(cache_dir: Path, tmp_path: Path) -> None:
    """A run warmed up gives the records and energy accounts of one that is not."""
    model = compile_run(load_scenario(TINY))
    runs = []
    for warm in (True, False):
        traffic, vehicles = fake_traffic(model, cache_dir=cache_dir, work_dir=tmp_path, seed=1)
        sink = ListSink()
        engine = Engine(model, traffic, vehicles, sinks=[sink], warm=warm)
        engine.run()
        assert engine.ledger is not None
        tally = [a.copy() for a in engine.tally.excursions]
        runs.append((sink.records, engine.ledger.summary_kwh(), engine.state.values.copy(), tally))
    (rec_a, kwh_a, st_a, tally_a), (rec_b, kwh_b, st_b, tally_b) = runs
    assert len(rec_a) == len(rec_b) > 100
    for a, b in zip(rec_a, rec_b, strict=True):
        np.testing.assert_array_equal(a.train_values, b.train_values)
        np.testing.assert_array_equal(a.substation_power_w, b.substation_power_w)
    assert kwh_a == kwh_b
    np.testing.assert_array_equal(st_a, st_b)
    for x, y in zip(tally_a, tally_b, strict=True):
        np.testing.assert_array_equal(x, y)
