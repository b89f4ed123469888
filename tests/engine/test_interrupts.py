"""Ctrl-C and SIGTERM end a run between steps (netsim.engine.interrupts)."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from netsim.engine.interrupts import Deferred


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
