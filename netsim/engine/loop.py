"""The step loop: SUMO traffic, train physics and the power solve, coupled each step.

One step of length dt (docs/architecture.md has the picture)::

    traffic.step()             SUMO moves the trains by the speeds set last step, capped
                               by its signalling; departures and arrivals by id
    read                       positions, speeds, tracks of the running trains: the truth
    head                       sync: they become the trains' state; then, unless a SUMO
                               stop began or ended or a train entered, the signals: each
                               driver sees the first red signal ahead (block occupancy,
                               netsim.traffic.signals); one compiled call (netsim.engine.head)
    stops                      (where one began or ended, or a train entered) a train whose
                               SUMO stop ended aims at its next stop; then the signals
    (red signal changed)       the driver aims at it
    plan_step                  observe + drive: driver requests (held where SUMO holds
                               the train); prepare_efforts: efforts after the lag, the
                               demand at the pantograph (one compiled call,
                               netsim.traffic.step_kernel)
    power solve                voltages, delivered power, accepted regeneration
    move_step                  apply_line_response: traction cut to what was delivered,
                               refused regen burned; advance: motion and the trains'
                               energy ledger (one compiled call, netsim.traffic.step_kernel)
    (fused_step)               where the solve is steady: plan_step, the solve, move_step,
                               the ledger's step and the record's train columns in one
                               compiled call, the same kernels in the same order
                               (netsim.engine.steady_step)
    traffic.set_speed          the speed each train ends the step with
    record                     the step's record (the trains' columns gathered in one
                               compiled call, netsim.engine.gather) to the sinks

Everything runs on arrays over the slots (one per vehicle of the day, see
:mod:`netsim.engine.slots`); the physics kernels work on the running slots only (given
as ``trains=``: a slot not running keeps its values), and only running trains go to the
power solver, with their slots as warm-start keys.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.gather import gather_trains
from netsim.engine.head import STOPS_CHANGED, StepHead
from netsim.engine.interrupts import Deferred
from netsim.engine.model import RunModel
from netsim.engine.profile import LineGeometry, VoltageProfile
from netsim.engine.record import TRAIN_COLUMNS, StepRecord
from netsim.engine.sinks import RunOutcome, Sink
from netsim.engine.slots import TrainSlots
from netsim.engine.steady_step import Answer, FusedStep
from netsim.engine.stops import StopPlan
from netsim.engine.supply import LiveSupply, PowerState
from netsim.engine.tally import Tally
from netsim.engine.warm import warm_up
from netsim.errors import NetsimError
from netsim.power.ledger import EnergyLedger
from netsim.power.limitation import Limitation
from netsim.power.result import PowerResult
from netsim.power.solver import PowerSolver
from netsim.power.storage import StorageStep
from netsim.scenario import format_time
from netsim.traffic.driver import SIGNAL_SLOT, STOP_SLOT, new_driver, set_target
from netsim.traffic.efforts import EffortPlan, StepContext
from netsim.traffic.signals import update_red_signals
from netsim.traffic.state import Commands, new_state, sync_from_sumo
from netsim.traffic.step import HOLD_BRAKE, move_step, plan_step
from netsim.traffic.sumo.adapter import Traffic
from netsim.traffic.sumo.routes import VehicleInfo

__all__ = ["DEADLOCK_S", "Control", "Engine", "LineVoltage", "Sources"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
#: every running train standing still outside a stop this long: a deadlock
DEADLOCK_S = 900.0
_EMPTY = np.zeros(0)
#: the record block's row of the pantograph voltages
_VOLTAGE = TRAIN_COLUMNS.index("pantograph_voltage_v")
#: the deadlock watch looks every this many steps
_WATCH_EVERY = 10


def _follows(info: VehicleInfo, slot_of: Mapping[str, int]) -> int:
    return -1 if info.deferred is None else slot_of.get(info.deferred.follows, -1)


#: a solve's sources' voltages, currents and powers (substations first, then storage)
Sources = tuple[FloatArray, FloatArray, FloatArray]


def _sources(res: PowerResult | None) -> tuple[Sources | None, str, float]:
    """A solve's sources' voltages, currents and powers, its status and load factor (the
    ideal supply's: none, "ideal", 1)."""
    if res is None:
        return None, "ideal", 1.0
    sources = (res.source_voltage_v, res.source_current_a, res.source_power_w)
    return sources, res.status, res.max_load_factor


#: a steady step's solve kept (``Engine._keep``): what makes its result, the trains'
#: conductors and chainages, the node and train voltages
_Answer = tuple[Callable[[], PowerResult], IntArray, FloatArray, FloatArray, FloatArray]

#: ``Engine.last_voltage``: geometry, node voltages, trains' conductors, chainages, voltages
LineVoltage = tuple[LineGeometry, FloatArray, IntArray, FloatArray, FloatArray]

#: between two steps: ``False`` stops the run
Control = Callable[["Engine"], bool]
_STOPPED = "stopped by a control message"


class Engine:
    """One run: ``Engine(model, traffic, vehicles, sinks=...).run()`` (``vehicles``: the
    routes the traffic runs, by id, from ``write_routes``; ``warm``: load the step's compiled
    kernels now, :mod:`netsim.engine.warm`; ``fused``: a steady step in one compiled call,
    :mod:`netsim.engine.steady_step`, ``head``: the step's head in one,
    :mod:`netsim.engine.head`, else each as separate calls: the same results)."""

    def __init__(
        self,
        model: RunModel,
        traffic: Traffic,
        vehicles: Mapping[str, VehicleInfo],
        *,
        sinks: Sequence[Sink] = (),
        profile_every_s: float = 60.0,
        profile_spacing_m: float = 500.0,
        solver_method: str = "auto",
        warm: bool = True,
        fused: bool = True,
        head: bool = True,
    ) -> None:
        self.model = model
        self.traffic = traffic
        self.sinks = list(sinks)
        self.fused = fused
        fleet = model.fleet
        n = fleet.n
        self.n = n
        self.dt = model.step_s
        self.slots = TrainSlots(model.vehicle_ids)
        self.stops = StopPlan(model.vehicle_ids, vehicles)
        if not np.array_equal(self.stops.direction, model.direction):
            raise ValueError("the vehicles' routes and the run model disagree on directions")
        # circulations: the unit of each trip, and the slot of the trip a turned trip follows
        # (its unit's on-board storage carries over; −1: a trip that starts on its own)
        self.unit_of = {v: vehicles[v].unit for v in model.vehicle_ids}
        slot_of = self.slots.slot_of
        self._follows = np.array(
            [_follows(vehicles[v], slot_of) for v in model.vehicle_ids], dtype=np.intp
        )
        # the driver's view of the signals: the red signal each train stops for (NaN: none);
        # a unit turning between two trips occupies no block
        self._red = np.full(n, np.nan)
        self._turning = np.zeros(n, bool)
        self._red_changed = np.zeros(n, np.intp)
        self.state = new_state(
            fleet,
            position_m=self.stops.origin_m.copy(),
            direction=model.direction,
            pantograph_voltage_v=model.nominal_voltage_v,
        )
        self.driver = new_driver(fleet, model.envelope_row)
        self.cmd = Commands.zeros(n)
        # auxiliaries draw only while a train runs: the fleet's column follows the slots (the
        # model keeps the compiled values, so a second engine of the same model starts right)
        self._aux = model.auxiliary_power_w
        fleet.auxiliary_power_w[:] = 0.0
        # read buffers (the first m entries are the running trains)
        self._track = np.zeros(n, np.intp)
        self._chain = np.zeros(n)
        self._speed = np.zeros(n)
        self._stopped = np.zeros(n, bool)
        self.was_stopped = np.zeros(n, bool)
        self._running_version = -1
        self._running_arrays = self._running()
        self.fused_step = FusedStep()  # its arguments, kept while they hold
        self.head = StepHead()
        self.use_head = head
        self.tally = Tally(model, self.stops)
        self.time_s = model.start_s
        self.still_s = 0.0
        self.power = model.power
        self.profile_every = max(1, round(profile_every_s / self.dt)) if profile_every_s else 0
        self._spacing_m = profile_spacing_m
        # the supply now (changed by live control at the start of a step, supply.py)
        self.supply: PowerState | None = None
        self.live: LiveSupply | None = None
        self._soc: dict[str, float] = {}  # by storage id: the last state of charge
        if self.power is not None:
            self.supply = PowerState.first(
                model, method=solver_method, spacing_m=profile_spacing_m, n_trains=n
            )
            self.live = LiveSupply(model)
        self.n_substations = self.solver.n_substations if self.solver is not None else 0
        self.supply_changes = 0
        # the last step's solve (``last_solve``), or what makes it when read (``_keep``)
        self._last_solve: tuple[PowerResult, IntArray, FloatArray] | None = None
        self._last_answer: _Answer | None = None
        self._lim_version = -1
        self._lim: Limitation | None = None
        self._vmax = np.zeros(0)
        self.steps = 0
        self.collapse_steps = 0
        self.nonconverged_steps = 0
        #: a signal that came while the results were written (``run``), held until they were
        self.late_signal: str | None = None
        if warm:  # numba loads the step's kernels now, not in the first steps with a train
            warm_up(self)

    @property
    def last_solve(self) -> tuple[PowerResult, IntArray, FloatArray] | None:
        """The last step's solve: its result, and the conductors and chainages of its
        trains (None before the first solve or with an ideal supply). A steady step keeps
        the kernel's answer; its result is made when this is first read."""
        answer = self._last_answer
        if answer is not None:
            make, cond, chain, _, _ = answer
            self._last_solve, self._last_answer = (make(), cond, chain), None
        return self._last_solve

    @property
    def solver(self) -> PowerSolver | None:
        return self.supply.solver if self.supply is not None else None

    @property
    def ledger(self) -> EnergyLedger | None:
        return self.supply.ledger if self.supply is not None else None

    @property
    def profile(self) -> VoltageProfile | None:
        return self.supply.profile if self.supply is not None else None

    # ---- live changes of the supply (applied at the start of the next step) ------------
    def _live(self) -> LiveSupply:
        if self.live is None:
            raise ValueError("the run has an ideal supply (no power network to change)")
        return self.live

    def set_in_service(self, element_id: str, in_service: bool) -> None:
        """Take a substation or storage unit of the run out of service or back from the
        next step on (``ValueError``: unknown element, last substation; nothing changed)."""
        self._live().set_in_service(element_id, in_service)

    def set_storage_control(self, storage_id: str, set_points: dict[str, object]) -> None:
        """Change a converter storage unit's set points (``power_supply.SET_POINTS``) from the
        next step on (``ValueError`` when not valid; nothing changed)."""
        self._live().set_storage_control(storage_id, set_points)

    def source_accounts(self) -> dict[str, FloatArray]:
        """Every substation's and storage unit's energy accounts so far, by id."""
        if self.supply is None:
            return {}
        return self.supply.accounts()

    def storage_soc(self) -> FloatArray:
        """State of charge of the run's storage units (``model.power.storage_ids`` order;
        one out of service holds its last value)."""
        if self.supply is None or self.power is None:
            return _EMPTY
        ids = self.power.storage_ids
        soc = np.array([self._soc.get(s, np.nan) for s in ids])
        soc[self.supply.storage_pos] = self.supply.solver.storage.soc
        return soc

    def _apply_supply(self) -> None:
        assert self.live is not None and self.supply is not None
        ps = self.supply
        self._soc.update(zip(ps.tables.storage.ids, ps.solver.storage.soc.tolist(), strict=True))
        self.supply = ps.carried(
            self.model,
            self.live.tables(),
            soc=self._soc,
            spacing_m=self._spacing_m,
        )
        self.n_substations = self.supply.solver.n_substations
        self.supply_changes += 1

    def last_voltage(self) -> LineVoltage | None:
        """The last solve's voltages along the line: the network's fixed nodes along each
        track, the node voltages, and the trains' conductors, chainages and voltages
        (``profile.line_points`` of them gives each track's points, between which the line
        is linear); None before the first solve or with an ideal supply. A solve's arrays
        are not changed by the steps after it: they can be read later, in another thread
        or process."""
        if self.profile is None:
            return None
        answer = self._last_answer
        if answer is not None:  # (a steady step's: its result need not be made for this)
            _, cond, chain, node_v, train_v = answer
            return (self.profile.geometry, node_v, cond, chain, train_v)
        if self._last_solve is None:
            return None
        res, cond, chain = self._last_solve
        return (self.profile.geometry, res.node_voltage_v, cond, chain, res.train_voltage_v)

    # ---- trains entering and leaving -------------------------------------------------
    def _enter(self, ids: list[str]) -> None:
        slots = self.slots.enter(ids)
        st, fleet = self.state, self.model.fleet
        fleet.auxiliary_power_w[slots] = self._aux[slots]
        st.speed_m_per_s[slots] = 0.0
        st.acceleration_m_per_s2[slots] = 0.0
        st.efforts_n[:, slots] = 0.0
        st.pantograph_voltage_v[slots] = self.model.nominal_voltage_v
        before = self._follows[slots]
        turned = before >= 0
        if turned.any():  # the unit's on-board storage is as its last trip left it
            st.storage_soc[slots[turned]] = st.storage_soc[before[turned]]
        self._turning[slots] = turned
        self.was_stopped[slots] = False
        # as if held with the brakes until now (the driver's braking hysteresis reads them)
        self.cmd.fractions[0, slots] = 0.0
        self.cmd.fractions[1, slots] = HOLD_BRAKE
        self.tally.entered(slots, self.time_s)

    def _leave(self, ids: list[str]) -> None:
        slots = self.slots.leave(ids)
        self.model.fleet.auxiliary_power_w[slots] = 0.0
        self.tally.left(slots, self.time_s)
        self.driver.target_position_m[STOP_SLOT, slots] = np.nan
        red = slots[~np.isnan(self._red[slots])]
        if red.size:
            self._set_red(red, np.full(red.size, np.nan))

    def _set_red(self, slots: IntArray, position_m: FloatArray) -> None:
        self._red[slots] = position_m
        model = self.model
        set_target(
            self.driver,
            model.fleet,
            self.state,
            model.profile,
            slot=SIGNAL_SLOT,
            trains=slots,
            position_m=position_m,
            speed_m_per_s=np.zeros(slots.size),
        )

    def _stops(self, act: IntArray, stopped: NDArray[np.bool_], new: list[str]) -> None:
        """A new train, or one whose SUMO stop just ended, aims at its next stop; one whose
        stop began has arrived."""
        st = self.state
        was = self.was_stopped[act]
        changed = np.count_nonzero(was != stopped) > 0  # (ndarray.any: a Python wrapper)
        if new or changed:
            ended = was & ~stopped
            fresh = self.slots.slot_of
            todo = act[ended]
            if todo.size:  # (no stop ended, a stop began: nothing to aim again)
                self.stops.departed(todo, self.time_s, st.position_m)
                self._turning[todo] = False
            if new:
                todo = np.union1d(todo, [fresh[i] for i in new]).astype(np.intp)
            if todo.size:
                self._retarget(todo)
        if changed:
            began = ~was & stopped
            if began.any():
                self.tally.arrivals(act[began], st.position_m, self.time_s)
            self.was_stopped[act] = stopped

    def _signal_args(self, act: IntArray, track: IntArray, chain: FloatArray) -> tuple[Any, ...]:
        """``update_red_signals``' arguments for the running trains ``act`` (their track and
        chainage buffers): the changes go to ``_red`` and ``_red_changed``."""
        return (self.model.signals.keys, act, track, chain, self.state.direction,
                self.model.fleet.length_m, self._turning, self.state.speed_m_per_s, self.dt,
                self._red, self._red_changed)  # fmt: skip

    def _signals(self, act: IntArray, track: IntArray, chain: FloatArray) -> None:
        """Each running train's driver sees the first red signal ahead (on change only)."""
        count = update_red_signals(*self._signal_args(act, track, chain))
        if count:
            self._red_changes(act, count)

    def _red_changes(self, act: IntArray, count: int) -> None:
        """The drivers of the ``count`` trains whose red signal ahead changed aim at it."""
        slots = act[self._red_changed[:count]]
        self._set_red(slots, self._red[slots])

    def _retarget(self, slots: FloatArray | NDArray[np.intp]) -> None:
        """Aim ``slots`` at their next scheduled stop ahead (or none)."""
        idx = np.asarray(slots, np.intp)
        target = self.stops.next_target(idx, self.state.position_m[idx])
        set_target(
            self.driver,
            self.model.fleet,
            self.state,
            self.model.profile,
            slot=STOP_SLOT,
            trains=idx,
            position_m=target,
            speed_m_per_s=np.zeros(idx.size),
        )

    # ---- one step ----------------------------------------------------------------------
    def _running(self) -> tuple[IntArray, FloatArray, FloatArray, NDArray[np.bool_], IntArray,
                                FloatArray]:  # fmt: skip
        """The running trains' read buffers (track, chainage, speed, stopped: the first m
        entries of the engine's own), their conductors' and their demand's: the same
        arrays while the same trains run (written in place each step; the steady call is
        prepared once for them, ``PowerSolver.steady_calls``)."""
        version = self.slots.version
        if self._running_version != version:
            m = self.slots.active.size
            views = (self._track[:m], self._chain[:m], self._speed[:m], self._stopped[:m])
            self._running_arrays = (*views, np.zeros(m, np.intp), np.zeros(m))
            self._running_version = version
        return self._running_arrays

    def step(self) -> StepRecord | None:
        if self.live is not None and self.live.pending:
            self._apply_supply()
        ev = self.traffic.step()
        self.time_s = ev.time_s
        if ev.arrived:
            self._leave(ev.arrived)
        new = ev.departed
        if new:
            self._enter(new)
        act = self.slots.active
        m = act.size
        if m == 0:
            self.steps += 1
            return None
        ids = self.slots.active_ids
        running = self._running()
        track, chain, speed, stopped, cond, demand = running
        self.traffic.read(ids, track=track, chainage_m=chain, speed_m_per_s=speed, stopped=stopped)
        # SUMO's speeds and positions become the trains'; then, unless a stop began or ended
        # or a train entered, the red signals ahead (one compiled call, netsim.engine.head;
        # where the fused step's lane holds, in its call, which then makes the step too)
        steady: Answer | None = None
        headed = None
        if self.use_head and self.fused:
            headed = self.fused_step.headed(self, act, running, bool(new))
        if headed is not None:
            count, steady = headed
        elif self.use_head:
            count = self.head(self, act, (track, chain, speed, stopped), bool(new))
        else:  # (the same as separate calls)
            sync_from_sumo(self.model.fleet, self.state, speed_m_per_s=speed, position_m=chain,
                           trains=act)  # fmt: skip
            count = STOPS_CHANGED
        if count == STOPS_CHANGED:
            self._stops(act, stopped, new)
            self._signals(act, track, chain)
        elif count:
            self._red_changes(act, count)

        # the physics works on the running trains only (slots not running keep their values);
        # held with the brakes where SUMO holds them (a stop)
        if steady is None and self.fused:  # (it writes the trains' conductors into cond)
            steady = self.fused_step(self, act, running)
        if steady is None:
            st, fleet, model = self.state, self.model.fleet, self.model
            if self.power is not None:
                cond[:] = self.power.conductor_of_track[track]  # (np.take with out=: 5x this)
            ctx, plan, demand = plan_step(
                fleet, st, model.profile, self.driver, model.envelopes, self.cmd, dt_s=self.dt,
                trains=act, stopped=stopped, hold_brake=HOLD_BRAKE,
            )  # fmt: skip
            res = self._power(act, None if self.power is None else cond, chain, demand=demand)
            steady = self._after_solve(plan, ctx, act, chain, speed, demand, res)
        new_speed, block, sources, status, factor = steady
        self.traffic.set_speed(ids, new_speed)
        rec = self._record(act, track, block, sources, status, factor)
        if self.steps % _WATCH_EVERY == 0:
            self._watch_deadlock(speed, stopped)
        self.steps += 1
        for sink in self.sinks:
            sink.step(rec)
        return rec

    def _after_solve(  # noqa: PLR0917
        self,
        plan: EffortPlan,
        ctx: StepContext,
        act: IntArray,
        chain: FloatArray,
        speed: FloatArray,
        demand: FloatArray,
        res: PowerResult | None,
    ) -> Answer:
        """The general path's step after its solve ``res`` (None: the ideal supply): the
        motion (``move_step``), the record's train block, the tally, and the step's
        answer as the fused step gives it."""
        line = None if res is None else (res.train_voltage_v, res.train_power_w)
        new_speed = move_step(self.model.fleet, self.state, plan, ctx, trains=act, line=line)
        block = self._gather(plan.values, act, chain, speed, demand, res)
        self.tally.step(act, block[_VOLTAGE], self.dt)
        return (new_speed, block, *_sources(res))

    def _limits(self, act: IntArray) -> tuple[Limitation, FloatArray]:
        """The running trains' limitation tables and regeneration limits (on change only)."""
        assert self.power is not None
        if self._lim is None or self._lim_version != self.slots.version:
            self._lim = self.power.limitation.take(act)
            self._vmax = self.power.max_voltage_v[act]
            self._lim_version = self.slots.version
        return self._lim, self._vmax

    def _power(
        self, act: IntArray, cond: IntArray | None, chain: FloatArray, *, demand: FloatArray
    ) -> PowerResult | None:
        """Solve the network for the running trains (``cond``: their conductors; the step's
        storage and energy accounts follow it, :meth:`_account`; ``move_step`` then hands
        the answer to the trains: their efforts become those the line allows); None with an
        ideal supply."""
        if self.power is None or self.solver is None or self.ledger is None or cond is None:
            return None
        lim, vmax = self._limits(act)
        res = self.solver.solve(cond, chain, demand, max_voltage_v=vmax, limitation=lim, keys=act)
        return self._account(res, act, cond, chain)

    def _account(
        self, res: PowerResult, act: IntArray, cond: IntArray, chain: FloatArray
    ) -> PowerResult:
        """The step's solve ``res`` of the running trains counted, kept, and in the storage's
        state and the energy accounts (the rest of :meth:`_power`; alone where the solve was
        made already: the fused step's resumed passes)."""
        assert self.ledger is not None
        if res.status == "voltage_collapse":
            self.collapse_steps += 1
        elif not res.converged:
            self.nonconverged_steps += 1
        self.ledger.add(res, self.dt, self._solved(res, cond, chain), train_index=act)
        return res

    def _solved(self, res: PowerResult, cond: IntArray, chain: FloatArray) -> StorageStep:
        """The step's solve kept (``last_solve``), and the storage's step over it."""
        assert self.solver is not None
        self._last_solve, self._last_answer = (res, cond.copy(), chain.copy()), None
        return self.solver.advance(res, self.dt)

    def _keep(
        self,
        make: Callable[[], PowerResult],
        cond: IntArray,
        chain: FloatArray,
        node_voltage_v: FloatArray,
        train_voltage_v: FloatArray,
    ) -> None:
        """The step's solve kept as what makes its result (``make()``; ``last_solve`` makes
        it when read), the trains' conductors (copied) and chainages, and its node and
        train voltages (``last_voltage`` reads them; arrays never written after)."""
        self._last_answer = (make, cond.copy(), chain, node_voltage_v, train_voltage_v)

    def _gather(  # noqa: PLR0917
        self,
        plan_values: FloatArray,
        act: IntArray,
        chain: FloatArray,
        speed: FloatArray,
        demand: FloatArray,
        res: PowerResult | None,
    ) -> FloatArray:
        """The record's block of the running trains' columns after the motion: the solve's
        answer, or the ideal supply's (``res`` None); the efforts as applied (after the
        line's answer). The fused step's call gathers it itself (``gather.gather_line``)."""
        m = act.size
        if res is None:
            v = np.full(m, self.model.nominal_voltage_v)
            p, current, curtailed = demand, demand / v, np.zeros(m)
        else:
            v, p, current = res.train_voltage_v, res.train_power_w, res.train_current_a
            curtailed = res.train_curtailed_w
        return gather_trains(
            np.empty((len(TRAIN_COLUMNS), m)),  # C-contiguous always: one compiled variant
            act,
            chainage_m=chain,
            speed_m_per_s=speed,
            state_values=self.state.values,
            plan_values=plan_values,
            requested_power_w=demand,
            pantograph_power_w=p,
            pantograph_voltage_v=v,
            current_a=current,
            curtailed_power_w=curtailed,
        )

    def _record(  # noqa: PLR0917
        self,
        act: IntArray,
        track: IntArray,
        block: FloatArray,
        sources: Sources | None,
        status: str,
        factor: float,
    ) -> StepRecord:
        """The step's record: the trains' ``block`` (:meth:`_gather`), the solve's sources'
        voltages, currents and powers (this network's, substations first; None: the ideal
        supply), its status and load factor."""
        supply = self.supply
        if sources is None or supply is None:
            sub_v = sub_i = sub_p = sto_p = sto_soc = _EMPTY
            ledger = None
        else:
            ns = self.n_substations
            src_v, src_i, src_p = sources
            sub_v, sub_i, sub_p, sto_p = src_v[:ns], src_i[:ns], src_p[:ns], src_p[ns:]
            sto_soc = supply.solver.storage.soc
            if not supply.complete:
                sub_v, sub_i, sub_p, sto_p, sto_soc = self._scatter(sub_v, sub_i, sub_p, sto_p)
            ledger = supply.ledger
        # (positional, in the fields' order: a third cheaper than by keyword, every step)
        rec = StepRecord(self.time_s, self.dt, act, track, block, sub_v, sub_i, sub_p, sto_p,
                         sto_soc, status, factor, None, None, ledger)  # fmt: skip
        every = self.profile_every
        if ledger is not None and every and self.steps % every == 0:
            assert supply is not None
            last = self.last_solve
            if last is not None:
                rec.profile_chainage_m = supply.profile.chainage_m
                rec.profile_voltage_v = supply.profile.evaluate(*last)
        return rec

    def _scatter(
        self, sub_v: FloatArray, sub_i: FloatArray, sub_p: FloatArray, sto_p: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The sources' values over the run's elements while some are out of service
        (voltage NaN, current and power 0 for those)."""
        assert self.supply is not None and self.power is not None
        sp, kp = self.supply.substation_pos, self.supply.storage_pos
        ns, nk = len(self.power.substation_ids), len(self.power.storage_ids)
        v, i, p, q = np.full(ns, np.nan), np.zeros(ns), np.zeros(ns), np.zeros(nk)
        v[sp], i[sp], p[sp], q[kp] = sub_v, sub_i, sub_p, sto_p
        return v, i, p, q, self.storage_soc()

    def _watch_deadlock(self, speed: FloatArray, stopped: NDArray[np.bool_]) -> None:
        # (a few dozen values: a list's max and a count are a fraction of ndarray.max/any)
        if max(speed.tolist()) <= 0.0 and not np.count_nonzero(stopped):
            self.still_s += self.dt * _WATCH_EVERY
        else:
            self.still_s = 0.0

    # ---- the run -----------------------------------------------------------------------
    def where(self) -> str:
        """The running trains and their chainages, for a report."""
        ids, pos = self.model.vehicle_ids, self.state.position_m
        return ", ".join(f"{ids[k]} at {pos[k]:.0f} m" for k in self.slots.active) or "no train"

    def run(
        self,
        *,
        progress: object = None,
        control: Control | None = None,
        finish: Callable[[RunOutcome], None] | None = None,
    ) -> RunOutcome:
        """Step until the end of the window (or every vehicle has left); sinks get every
        step; Ctrl-C, a deadlock or a solver failure end the run with the results so far.
        ``control(engine)`` runs before the first step and between steps (pause, pacing,
        live changes: the service); its ``False`` stops the run (outcome "stopped").
        ``finish(outcome)`` runs after the sinks have finished (the run's summary). While
        they and it write the results, a Ctrl-C or SIGTERM is held until they are done
        (``late_signal`` then names it; a second one raises at once)."""
        for sink in self.sinks:
            sink.start(self.model)
        outcome = RunOutcome("finished", "", self.time_s)
        signals = Deferred()
        # what exists now (scenario, model, network, SUMO's bindings) lives for the whole
        # run: out of the cyclic collector's way, a full collection does not walk it (on the
        # metro's live service one took 36 ms in the middle of the run, every query then
        # waiting for it); unfrozen at the end, so that it can be collected after the run
        gc.freeze()
        ended = False  # the stepping ended with an outcome (else an exception goes up)
        try:
            with signals.handling():
                outcome = self._steps(progress, control, signals)
            ended = True
        except KeyboardInterrupt:
            by = "the user (Ctrl-C)" if signals.signal_name in ("", "SIGINT") else "SIGTERM"
            outcome = RunOutcome("interrupted", f"stopped by {by}", self.time_s)
            ended = True
        except NetsimError as exc:
            # e.g. a network the solver cannot solve at all: say where and when, keep results
            message = f"at {format_time(self.time_s)} ({self.where()}): {exc}"
            outcome = RunOutcome("failed", message, self.time_s)
            ended = True
        finally:
            gc.unfreeze()
            late = Deferred()
            with late.holding():
                self.traffic.close()
                for sink in self.sinks:
                    sink.finish(outcome)
                if finish is not None and ended:  # (no summary of a run a bug ended)
                    finish(outcome)
            self.late_signal = late.signal_name if late.pending is not None else None
        return outcome

    def _steps(self, progress: object, control: Control | None, signals: Deferred) -> RunOutcome:
        """The stepping of :meth:`run`; a signal during a step is raised after it."""
        if control is not None and not control(self):
            return RunOutcome("stopped", _STOPPED, self.time_s)
        while self.time_s + 0.5 * self.dt < self.model.end_s:
            with signals.step():
                self.step()
            if progress is not None:
                progress(self)  # type: ignore[operator]
            if self.still_s >= DEADLOCK_S:
                return RunOutcome(
                    "deadlock",
                    f"at {format_time(self.time_s)} no running train had moved for "
                    f"{self.still_s:.0f} s: {self.where()}",
                    self.time_s,
                )
            if self.slots.finished.all():
                break
            if control is not None and not control(self):
                return RunOutcome("stopped", _STOPPED, self.time_s)
        return RunOutcome("finished", "", self.time_s)
