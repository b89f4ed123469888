"""A steady coupled step in one compiled call: the trains' plan, the power solve, their
motion, the energy ledger, the record's train columns and the voltage excursions' tally.

Most steps of a run are steady: the solve's first pass from the last step's modes is its
answer (:mod:`netsim.power.steady`). For those, :func:`steady_step` runs what the step
would otherwise run as five compiled calls with Python between them: the trains' plan
(``step_kernel.plan``: their demand), the steady kernel's pass on that demand
(``steady._step``), the line's answer to the trains and their motion
(``step_kernel.move_line``), the energy ledger's step (``ledger_kernel.ledger_step``),
the record's train block (``gather.gather_line``) and the tally's step
(``tally.tally_step``). It adds no rule of its own: each stage
is the kernel its Python function calls, with the same arguments, in the same order (the
ledger's step and the motion read disjoint arrays), and a run gives the same results with
it or without it (``tests/engine/test_steady_step.py``). What it saves is Python: the
calls' wrappers, and, since :class:`FusedStep` keeps the arguments while they hold (the
solve's kept by ``PowerSolver.steady_calls``), building them every step. They are held in
one compiled object (``StepArgs``, ``netsim.jit.call_arguments``): numba unboxed the
about 110 arrays of the call every time, 8 µs (docs/performance.md, sessions 20 and 21).

Where the pass is not the step's answer (its status is not 0: a mode changes, a train is
unfed, Newton hands over), the call returns after the plan and the solve's pass. Where the
sources change modes, the solver's steady passes go on from it (``SteadyCalls.resume``)
and the rest of the step is :func:`steady_tail`, the same tail in one compiled call;
otherwise the engine's step goes on with the general path from the same state
(``PowerSolver.solve``, which runs that pass again, then the motion and the ledger as
separate calls). Where the fused step's arguments hold from the last step (its lane), the
step's head is made in the same call (:func:`headed_step`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from netsim.engine.gather import gather_args, gather_line
from netsim.engine.head import step_head
from netsim.engine.record import TRAIN_COLUMNS
from netsim.engine.tally import tally_step
from netsim.jit import call_arguments, njit
from netsim.power import steady
from netsim.power.ledger import EnergyLedger
from netsim.power.ledger_kernel import ledger_step
from netsim.power.steady import (
    ARG_SEEN,
    ARG_TR_MODE,
    ARG_WARM,
    LINE_P,
    SRC_CURRENT,
    SRC_POWER,
    SRC_U,
    TR_COMP,
    TR_CURTAILED,
    TR_I,
    TR_MODE,
    TR_P,
    TR_U,
)
from netsim.power.steady_call import SteadyCall, finish, result
from netsim.power.tables import FloatArray, IntArray
from netsim.traffic import step_kernel
from netsim.traffic.efforts import EffortPlan, ElectricalSplit, StepContext
from netsim.traffic.kernel import CTX_ROWS, PLAN_ROWS
from netsim.traffic.step import HOLD_BRAKE, move_args, plan_args

if TYPE_CHECKING:
    from netsim.engine.loop import Engine, Sources
    from netsim.engine.supply import PowerState

__all__ = ["FusedStep", "StepArgs", "steady_step", "step_args"]

#: the fused step's answer: the trains' new speeds, the record's block of the trains, the
#: solve's sources' voltages, currents and powers, its status and load factor (as the
#: engine's general path gives them)
Answer = tuple[FloatArray, FloatArray, "Sources | None", str, float]
#: the running trains' read buffers (track, chainage, speed, stopped), their conductors and
#: their demand (``Engine._running``)
Running = tuple[IntArray, FloatArray, FloatArray, NDArray[np.bool_], IntArray, FloatArray]
#: the record block's rows of the trains' chainages and demands
_CHAINAGE = TRAIN_COLUMNS.index("chainage_m")
_REQUESTED = TRAIN_COLUMNS.index("requested_power_w")


#: the fused step's arguments in one compiled object (``netsim.jit.call_arguments``): the
#: plan's, the solve's, the motion's, the ledger's and the record's tuples, the on-board
#: absorption; :func:`step_args` makes one
StepArgsType, StepArgs = call_arguments(
    __name__,
    "StepArgs",
    ["plan", "solve", "move", "ledger", "onboard", "gather", "tracks", "tally", "head"],
)


@njit(cache=True)
def step_args(plan: Any, solve: Any, move: Any, ledger: Any, onboard: Any, gather: Any,  # noqa: PLR0917
              tracks: Any, tally: Any, head: Any) -> Any:  # fmt: skip
    """A ``StepArgs`` of these."""
    return StepArgs(plan, solve, move, ledger, onboard, gather, tracks, tally, head)


@njit(cache=True, error_model="numpy")
def steady_step(args: Any) -> Any:
    """With ``args`` a ``StepArgs``: the running trains' conductors (``args.tracks``: the
    conductor of each track, the trains' tracks, their conductors: the solve's), the
    solve's record of mode sets emptied (a new instant), ``step_kernel.plan(*args.plan)``
    on zeroed columns of the context and plan blocks, then ``steady._step(*args.solve)``
    (its demand, ``line_p``, is the plan's ``demand``: the same array), and with its
    status 0 the motion (``step_kernel.move_line(args.move, …)``), the ledger's step
    (``ledger_step(…, *args.ledger)``, ``args.onboard`` the trains' on-board absorption:
    zeros), the solver's next warm start written into the solve's own (``finish`` takes it
    from there), the record's block (``gather_line(args.gather, …)``) and the tally's step
    (``tally_step(…, *args.tally)``). The steady kernel's answer, and the record's block
    (none, 0 × 0, where the status is not 0)."""
    plan, solve = args.plan, args.solve
    of_track, track, cond = args.tracks
    for k in range(track.shape[0]):
        cond[k] = of_track[track[k]]
    solve[ARG_SEEN][0, 0] = 0  # no mode set tried yet at this instant
    # the running trains' columns of the context and plan blocks start from zeros (as in
    # plan_step's new blocks; the kernels read and write no other column)
    ctx, values, act = plan[0], plan[1], plan[3]
    for k in range(act.shape[0]):
        ctx[:, act[k]] = 0.0
        values[:, act[k]] = 0.0
    step_kernel.plan(*plan)
    out = steady._step(*solve)
    if out[0] != 0:
        return out, np.empty((0, 0))
    return out, steady_tail(args, out)


@njit(cache=True, error_model="numpy")
def steady_tail(args: Any, out: Any) -> Any:
    """The rest of a steady step after its solve, from the steady kernel's answer ``out``
    (status 0: :func:`steady_step`'s pass, or the passes that went on from it,
    ``SteadyCalls.resume``): the motion, the ledger's step, the solver's next warm start
    written into the solve's own, the record's block (returned) and the tally's step."""
    solve, act = args.solve, args.plan[3]
    tr_i, tr_f, src_f, cat_loss, rail_loss = out[2], out[3], out[5], out[7], out[8]
    u, p = tr_f[TR_U], tr_f[TR_P]
    step_kernel.move_line(args.move, u, p)
    ledger_step(
        p, solve[LINE_P], tr_f[TR_CURTAILED], args.onboard, u, tr_i[TR_COMP],
        src_f[SRC_POWER], src_f[SRC_CURRENT], cat_loss, rail_loss, *args.ledger,
    )  # fmt: skip
    solve[ARG_TR_MODE][:] = tr_i[TR_MODE]
    solve[ARG_WARM][:] = u
    block = gather_line(args.gather, solve[LINE_P], p, u, tr_f[TR_I], tr_f[TR_CURTAILED])
    tally_step(act, u, *args.tally)
    return block


@njit(cache=True, error_model="numpy")
def headed_step(args: Any) -> Any:
    """With ``args`` a ``StepArgs``: the step's head (``head.step_head(args.head)``), then,
    where its count is 0 (nothing for Python between the head and the plan), the step
    (:func:`steady_step`). The head's count, and the step's answer (where the count is not
    0, none: a status 9 answer of no trains, and a 0 × 0 block)."""
    count = step_head(args.head)
    if count != 0:
        return count, steady._fail(9), np.empty((0, 0))
    out, block = steady_step(args)
    return 0, out, block


class _Lane(NamedTuple):
    """What a fused step of the same trains on the same supply and solver state reuses
    (:meth:`FusedStep._lane_for`): the keys it holds for, the solve's call, and the call's
    arguments (a ``StepArgs``) with the plan's blocks and the motion's speeds in them."""

    version: int  # the slots' (the running trains')
    active: int  # the driver's target slots
    supply: PowerState
    storage: bool  # the supply has storage units (their step follows the solve's)
    onboard: FloatArray  # the trains' on-board absorption (the ledger's, the results'): 0
    call: SteadyCall
    args: Any
    ctx: FloatArray
    values: FloatArray
    speed: FloatArray


class FusedStep:
    """The engine's side of the fused steady step (``Engine.step`` calls it with itself):
    its arguments, the call, and the general path where the solve is not steady.

    The solve's arguments come prepared from the solver (``PowerSolver.steady_calls``); the
    plan's, the motion's and the ledger's are built once while the same trains run on the
    same supply with the same driver's target slots, since every array in them is written
    in place and never replaced (``Engine._running``'s buffers among them). While those
    and the solver's state (its warm start, source modes and parameters: what the call
    was prepared from) stay the same, a step checks them and makes the call (the lane)."""

    def __init__(self) -> None:
        self.steps = 0  #: steps made by the fused call
        self.handed_over = 0  #: steps it handed to the general path after the plan
        self.resumed = 0  #: of them, solved by the steady passes going on from the call's
        self.prepared = 0  #: lanes made (the call's arguments built, the solve's prepared)
        self.with_head = 0  #: steps whose head the call made too (:meth:`headed`)
        self._key: tuple[int, EnergyLedger, int] | None = None
        self._args: tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...], FloatArray,
                          tuple[Any, ...]]  # fmt: skip
        self._lane: _Lane | None = None
        #: the lane's source modes now, in an array never written (the call's own are
        #: written where it is made for new modes; a result keeps these)
        self._modes = np.zeros(0, np.int64)

    def __call__(self, engine: Engine, act: IntArray, running: Running) -> Answer | None:
        """``plan_step``, the solve, ``move_step``, the ledger's step, the record's block
        and the tally's step of ``engine``'s running trains ``act`` in one compiled call
        where the solve is steady. None where the solver cannot take the step so (the plan
        is then not made: the engine makes the step as separate calls). Where the solve
        turns out not steady, the plan made, the rest of the step is made as separate
        calls from it. ``running``: the running trains' read, conductor and demand buffers
        (``Engine._running``; the call writes the conductors of their tracks, the results
        get a copy of the demand)."""
        lane = self._valid(engine)
        if lane is None:
            lane = self._lane = self._lane_for(engine, act, running)
            if lane is None:
                return None
        out, block = steady_step(lane.args)
        return self._answer(engine, lane, act, running, out, block)

    def headed(
        self, engine: Engine, act: IntArray, running: Running, entered: bool
    ) -> tuple[int, Answer | None] | None:
        """The step's head (``head.step_head``; ``entered``: trains entered this step) and,
        where it hands nothing to Python (no stop began or ended, no train entered, no red
        signal ahead changed: its count 0), this call's step, in one compiled call
        (:func:`headed_step`) while the lane holds: the head's count, and the answer (None
        where the count is not 0: the engine makes the stops' and the signals' part, then
        calls this again). None where the lane does not hold (nothing was made: the engine
        makes the head as a separate call)."""
        lane = self._valid(engine)
        if lane is None:
            return None
        head = engine.head
        head.entered[0] = entered
        count, out, block = headed_step(lane.args)
        head.counted(count)
        if count != 0:
            return count, None
        self.with_head += 1
        return 0, self._answer(engine, lane, act, running, out, block)

    def _valid(self, engine: Engine) -> _Lane | None:
        """The lane, where it holds for this step: the same running trains, driver's target
        slots, supply, and the solver's state the call was prepared from."""
        lane, supply = self._lane, engine.supply
        if (
            lane is None
            or supply is None
            or lane.version != engine.slots.version
            or lane.active != engine.driver.active_slots
            or lane.supply is not supply
            or not supply.solver.steady_calls.holds(lane.call)
        ):
            return None
        return lane

    def _answer(  # noqa: PLR0917
        self, engine: Engine, lane: _Lane, act: IntArray, running: Running, out: Any, block: Any
    ) -> Answer:
        """The step's answer from the call's: where its status is 0, or the sources change
        modes and the steady passes going on from it solve the step
        (``SteadyCalls.resume``: then the rest of the step in one compiled call,
        :func:`steady_tail`), the solver's state and the ledger's rest from it (its result
        made when read, ``Engine.last_solve``); else the general path from the plan (from
        the same state)."""
        supply, dt = lane.supply, engine.dt
        solver = supply.solver
        src_mode = self._modes
        if out[0] != 0:  # not steady
            self.handed_over += 1
            resumed = solver.steady_calls.resume(lane.call, out)
            if resumed is None:
                return self._general(engine, lane, act, running)
            self.resumed += 1
            ms, src_mode, out = resumed
            block = steady_tail(lane.args, out)
            # the call made for the new modes in place: the lane holds at the next step
            held = src_mode
            if solver.steady_calls.switch(lane.call, src_mode, ms):
                held, self._modes = lane.call.src_mode, src_mode
        else:
            self.steps += 1
            held = lane.call.src_mode
        engine.state.time_s += dt  # (as ``move_step``)
        finish(solver, lane.call, out, held)
        src_f = out[5]
        src_v, src_i = src_f[SRC_U], src_f[SRC_CURRENT]
        storage = solver.advance_sources(src_v, src_i, dt) if lane.storage else None
        supply.ledger.added(dt, storage)
        # the result is made when read (``Engine.last_solve``); the demand and chainages
        # are the record's own rows (the same values, never written after)
        power_w, onboard = block[_REQUESTED], lane.onboard
        engine._keep(lambda: result(out, src_mode, power_w=power_w, onboard=onboard),
                     running[4], block[_CHAINAGE], out[6], out[3][TR_U])  # fmt: skip
        return lane.speed, block, (src_v, src_i, src_f[SRC_POWER]), "ok", 1.0

    def _general(self, engine: Engine, lane: _Lane, act: IntArray, running: Running) -> Answer:
        """The step by the general path from the call's plan (from the same state: the call
        changed nothing else), the motion and the rest as separate calls."""
        _, chain, speed, _, cond, buffer = running
        dt, values = engine.dt, lane.values
        demand = buffer.copy()  # (a result's arrays are never written after it)
        effort = EffortPlan(dt_s=dt, values=values, electrical=ElectricalSplit(values))
        res = engine._power(act, cond, chain, demand=demand)
        assert res is not None
        return engine._after_solve(effort, StepContext(lane.ctx), act, chain, speed, demand, res)

    def _lane_for(self, engine: Engine, act: IntArray, running: Running) -> _Lane | None:
        """The lane of this step (the solve's call prepared, ``SteadyCalls.call``, and the
        call's arguments, the head's among them), or None where the solver cannot take
        the step so."""
        supply = engine.supply
        if supply is None:
            return None
        assert engine.power is not None
        track, chain, speed, stopped, cond, demand = running
        of_track = engine.power.conductor_of_track
        cond[:] = of_track[track]
        lim, vmax = engine._limits(act)
        call = supply.solver.steady_calls.call(
            cond, chain, demand, max_voltage_v=vmax, limitation=lim, keys=act
        )
        if call is None:
            return None
        self.prepared += 1
        buffers = (chain, speed, stopped, demand)
        plan, move, accounts, onboard, gather = self._arguments(engine, act, buffers)
        tally = (engine.dt, *engine.tally.excursions)
        head = engine.head.arguments(engine, act, (track, chain, speed, stopped))
        args = step_args(plan, call.args, move, accounts, onboard, gather, (of_track, track, cond),
                         tally, head)  # fmt: skip
        storage = bool(supply.solver.storage.table.ids)
        self._modes = call.src_mode.copy()
        return _Lane(engine.slots.version, engine.driver.active_slots, supply, storage,
                     onboard, call, args, plan[0], plan[1], move[0])  # fmt: skip

    def _arguments(
        self,
        engine: Engine,
        act: IntArray,
        buffers: tuple[FloatArray, FloatArray, NDArray[np.bool_], FloatArray],
    ) -> tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...], FloatArray, tuple[Any, ...]]:
        """The call's arguments but the solve's (``plan_args``, ``move_args``,
        ``EnergyLedger.step_arrays``, the trains' on-board absorption: none, and
        ``gather_args``), made again only when the running trains, the ledger or the
        driver's target slots change. ``buffers``: the running trains' chainages, speeds,
        stopped flags, demand."""
        version, active, ledger = engine.slots.version, engine.driver.active_slots, engine.ledger
        assert ledger is not None
        key = self._key
        if key is None or key[0] != version or key[1] is not ledger or key[2] != active:
            fleet, st, model = engine.model.fleet, engine.state, engine.model
            n, m = engine.n, act.size
            chain, speed, stopped, demand = buffers
            ctx, values = np.zeros((len(CTX_ROWS), n)), np.zeros((len(PLAN_ROWS), n))
            plan = plan_args(fleet, st, model.profile, engine.driver, model.envelopes,
                             engine.cmd, dt_s=engine.dt, trains=act, stopped=stopped,
                             hold_brake=HOLD_BRAKE, ctx=ctx, plan=values,
                             demand=demand)  # fmt: skip
            move = move_args(fleet, st, values, ctx, trains=act, speed=np.empty(m),
                             dt_s=engine.dt)  # fmt: skip
            gather = gather_args(act, chainage_m=chain, speed_m_per_s=speed,
                                 state_values=st.values, plan_values=values)  # fmt: skip
            self._args = (plan, move, ledger.step_arrays(m, engine.dt, act), np.zeros(m), gather)
            self._key = (version, ledger, active)
        return self._args
