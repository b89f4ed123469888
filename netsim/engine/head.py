"""The head of a step in one compiled call: SUMO's state into the trains', and the red
signals ahead.

After SUMO's step and the read of the running trains, every step (``Engine.step``) makes
three things before the plan: SUMO's speeds and positions become the trains' (the
physics kernel's ``sync``, as ``sync_from_sumo``), a train whose SUMO stop began or ended
changes its target (Python: the stops' bookkeeping and the driver's targets), and each
driver sees the first red signal ahead (``update_red_signals``; where one changes, the
driver's target, Python). :func:`step_head` makes the compiled parts in one call, in that
order, with the same kernels: the sync; then, if no train's stop began or ended (and no
train entered: ``HeadArgs``' ``entered``), the signals. Otherwise it returns before the
signals, and the engine makes the stops' part and the signals as separate calls, as
before. Its arguments are one object (``netsim.jit.call_arguments``), made again when the
running trains change (:class:`StepHead`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from netsim.jit import call_arguments, njit
from netsim.traffic import kernel
from netsim.traffic.signals import update_red_signals

if TYPE_CHECKING:
    from netsim.engine.loop import Engine

__all__ = ["STOPS_CHANGED", "HeadArgs", "StepHead", "head_args", "step_head"]

#: :func:`step_head`'s answer where a train's stop began or ended, or a train entered: the
#: signals are not looked at yet
STOPS_CHANGED = -1

#: the running trains' read buffers: track, chainage, speed, stopped (``Engine._running``)
Buffers = tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]

#: the head's arguments: the sync's and the signals' tuples, the stopped flags of the last
#: step (by slot) and of this one (by running train), the running slots, and ``entered``
#: (one entry: nonzero when trains entered this step)
HeadArgsType, HeadArgs = call_arguments(
    __name__, "HeadArgs", ["sync", "signals", "was_stopped", "stopped", "act", "entered"]
)


@njit(cache=True)
def head_args(sync: Any, signals: Any, was: Any, stopped: Any, act: Any, entered: Any) -> Any:  # noqa: PLR0917
    """A ``HeadArgs`` of these."""
    return HeadArgs(sync, signals, was, stopped, act, entered)


@njit(cache=True, error_model="numpy")
def step_head(args: Any) -> int:
    """With ``args`` a ``HeadArgs``: ``kernel.sync(*args.sync)``; then
    :data:`STOPS_CHANGED` if a train entered or the stopped flag of a running train is
    not the last step's, else ``update_red_signals(*args.signals)`` (how many trains'
    red signal changed: their positions in ``act`` are in its ``changed``)."""
    kernel.sync(*args.sync)
    was, stopped, act = args.was_stopped, args.stopped, args.act
    if args.entered[0] != 0:
        return STOPS_CHANGED
    for k in range(act.shape[0]):
        if was[act[k]] != stopped[k]:
            return STOPS_CHANGED
    return update_red_signals(*args.signals)


class StepHead:
    """The engine's side of :func:`step_head`: its arguments, kept while the same trains
    run (every array in them is written in place and never replaced)."""

    def __init__(self) -> None:
        self.steps = 0  #: calls
        self.stops_changed = 0  #: of them, returned before the signals
        self.signals_changed = 0  #: of them, with a red signal ahead changed
        self._version = -1
        self._args: Any = None  # (a HeadArgs)
        self.entered = np.zeros(1, np.int64)

    def __call__(
        self,
        engine: Engine,
        act: NDArray[np.intp],
        buffers: Buffers,
        entered: bool,
    ) -> int:
        """:func:`step_head` for ``engine``'s running trains ``act`` (``buffers``: their
        read buffers; ``entered``: trains entered this step)."""
        args = self.arguments(engine, act, buffers)
        self.entered[0] = entered
        count = int(step_head(args))
        self.counted(count)
        return count

    def arguments(self, engine: Engine, act: NDArray[np.intp], buffers: Buffers) -> Any:
        """The ``HeadArgs`` of ``engine``'s running trains ``act`` (made again when they
        change; ``buffers``: their read buffers), whose ``entered`` is :attr:`entered`."""
        version = engine.slots.version
        if self._version != version:
            track, chain, speed, stopped = buffers
            st, fleet = engine.state, engine.model.fleet
            sync = (st.energy.values, st.values, act, speed, chain, fleet.per_train)
            self._args = head_args(sync, engine._signal_args(act, track, chain),
                                   engine.was_stopped, stopped, act, self.entered)  # fmt: skip
            self._version = version
        return self._args

    def counted(self, count: int) -> None:
        """A step's head made (by :meth:`__call__`, or with the fused step,
        ``FusedStep.headed``) with this answer."""
        self.steps += 1
        if count == STOPS_CHANGED:
            self.stops_changed += 1
        elif count:
            self.signals_changed += 1
