"""Ctrl-C and SIGTERM end a run between steps (netsim.engine.interrupts), and wait for
its results to be written."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from netsim.engine.interrupts import Deferred
from netsim.engine.sinks import RunOutcome


def _signal_self(signum: int) -> None:
    os.kill(os.getpid(), signum)
    time.sleep(0.05)  # Python runs the handler at its next bytecode boundary


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_a_step_is_raised_when_the_step_ends(signum: int) -> None:
    d = Deferred()
    finished = False
    with d.handling(), pytest.raises(KeyboardInterrupt), d.step():
        _signal_self(signum)
        finished = True  # the rest of the step still runs (e.g. inside a kernel)
    assert finished
    assert d.signal_name == signal.Signals(signum).name


def test_between_steps_a_signal_raises_at_once_and_handlers_are_restored() -> None:
    before = signal.getsignal(signal.SIGINT)
    d = Deferred()
    with d.handling(), pytest.raises(KeyboardInterrupt):
        _signal_self(signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is before


def test_a_second_signal_in_the_same_step_raises_at_once() -> None:
    d = Deferred()
    reached = False
    with d.handling(), pytest.raises(KeyboardInterrupt), d.step():
        _signal_self(signal.SIGINT)
        _signal_self(signal.SIGINT)
        reached = True
    assert not reached


def test_outside_the_main_thread_no_handler_is_installed() -> None:
    before = signal.getsignal(signal.SIGINT)
    seen: list[object] = []

    def worker() -> None:  # e.g. a Dask worker thread running a sweep's run
        with Deferred().handling():
            seen.append(signal.getsignal(signal.SIGINT))

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert seen == [before]


def test_holding_keeps_the_first_signal_for_the_end_and_raises_a_second() -> None:
    before = signal.getsignal(signal.SIGINT)
    d = Deferred()
    done = False
    with d.holding():
        _signal_self(signal.SIGTERM)
        done = True  # the work goes on
    assert done and d.pending == signal.SIGTERM and d.signal_name == "SIGTERM"
    assert signal.getsignal(signal.SIGINT) is before
    with pytest.raises(KeyboardInterrupt), Deferred().holding():
        _signal_self(signal.SIGINT)
        _signal_self(signal.SIGINT)


def test_a_signal_while_the_results_are_written_waits_for_them(
    tmp_path: Path, cache_dir: Path
) -> None:
    """Ctrl-C after the last step, while the sinks finish (a long Parquet write): the
    results and summary.json are written all the same, and the run says so."""
    from netsim.engine.run import RunOptions, run_scenario
    from netsim.engine.sinks import ListSink
    from tests.engine.conftest import fake_traffic
    from tests.engine.test_loop import TINY

    class SlowToFinish(ListSink):
        def finish(self, outcome: RunOutcome) -> None:
            _signal_self(signal.SIGINT)
            super().finish(outcome)
            self.finished = True

    sink = SlowToFinish()
    out = tmp_path / "out"
    res = run_scenario(
        TINY, RunOptions(cache_dir=cache_dir, out_dir=out), sinks=[sink],
        traffic_factory=fake_traffic,
    )  # fmt: skip
    assert sink.finished and res.outcome.status == "finished"
    assert res.late_signal == "SIGINT"
    assert json.loads((out / "summary.json").read_text())["outcome"]["status"] == "finished"
    assert (out / "trains.parquet").is_file()
