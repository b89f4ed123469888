"""The step's compiled kernels loaded before the first step.

numba loads each compiled kernel from its cache on the kernel's first call, and the first
call in a process also starts numba itself: 0.2-0.4 s in all on the project's machine
(``docs/performance.md``), with the GIL held. Left to the run, the first steps with a train
pay it: in the run's stepping time, and in the live service as queries waiting for them.
:func:`warm_up` makes those first calls at setup instead, with the argument types of the
step (numba keeps one compiled variant per set of types):

- the step's head (:mod:`netsim.engine.head`: SUMO's state into the trains', the signals),
  the physics kernels (``plan_step`` … ``advance``), the signals', the record's and the
  tally's on the engine's own arrays with no train (``trains`` empty: nothing is read or
  written);
- the power solver's general and steady paths, and the energy ledger's, on a copy of the
  solver and of the ledger with one train for two solves, so that the run's own warm start,
  storage and accounts are untouched; then the fused steady step
  (:mod:`netsim.engine.steady_step`, with and without the step's head, and the rest of a
  step after resumed passes, ``steady_tail``) with that train on those copies and copies
  of the trains' state, driver, commands and tally; where a collapse is searched in the
  kernel (diodes alone, no limitation tables), two collapsing solves on another copy.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from netsim.engine.gather import gather_trains
from netsim.engine.head import StepHead
from netsim.engine.record import TRAIN_COLUMNS
from netsim.engine.steady_step import FusedStep, steady_step, steady_tail
from netsim.power import kernel as power_kernel
from netsim.power import laws, newton, steady, terminal_newton
from netsim.traffic.step import move_step, plan_step

if TYPE_CHECKING:
    from netsim.engine.loop import Engine
    from netsim.power.ledger import EnergyLedger
    from netsim.power.solver import PowerSolver
    from netsim.power.tables import FloatArray, IntArray

__all__ = ["warm_up"]

#: the probe train's demand in the two solves, W (the second one is a steady step)
_PROBE_W = (1.0e5, 1.1e5)
#: a demand no line carries (a voltage collapse), W
_COLLAPSE_W = 1.0e12


def warm_up(engine: Engine) -> None:
    """Call every kernel of ``engine``'s step once, changing nothing of its run."""
    model, fleet, st = engine.model, engine.model.fleet, engine.state
    none = np.zeros(0, np.intp)
    empty = np.zeros(0)
    dt = engine.dt
    StepHead()(engine, none, (none, empty, empty, np.zeros(0, np.bool_)), False)
    ctx, plan, _ = plan_step(
        fleet, st, model.profile, engine.driver, model.envelopes, engine.cmd, dt_s=dt,
        trains=none, stopped=np.zeros(0, np.bool_), hold_brake=1.0,
    )  # fmt: skip
    time_s = st.time_s
    move_step(fleet, st, plan, ctx, trains=none, line=(empty, empty))
    st.time_s = time_s  # (advancing no train still counts the step's time)
    engine._signals(none, none, empty)
    engine.tally.step(none, empty, dt)
    gather_trains(
        np.empty((len(TRAIN_COLUMNS), 0)), none, chainage_m=empty, speed_m_per_s=empty,
        state_values=st.values, plan_values=plan.values, requested_power_w=empty,
        pantograph_power_w=empty, pantograph_voltage_v=empty, current_a=empty,
        curtailed_power_w=empty,
    )  # fmt: skip
    _warm_power(engine)


def _warm_steady_step(  # noqa: PLR0917
    engine: Engine,
    solver: PowerSolver,
    ledger: EnergyLedger,
    slot: IntArray,
    cond: IntArray,
    pos: FloatArray,
) -> None:
    """The fused steady step (``netsim.engine.steady_step.FusedStep``) once, with the probe
    train in slot ``slot``, on a copy of the engine that has its own trains' state, driver,
    commands, tally and fused step and the probe's solver and ledger (warm from its
    solves)."""
    assert engine.supply is not None
    probe = copy.copy(engine)
    probe.state, probe.driver, probe.cmd, probe.tally = copy.deepcopy(
        (engine.state, engine.driver, engine.cmd, engine.tally)
    )
    probe.supply = dataclasses.replace(engine.supply, solver=solver, ledger=ledger)
    probe._lim, probe._lim_version = None, -1
    probe.fused_step = FusedStep()
    assert engine.power is not None
    # (the call writes the trains' conductors from their tracks: a track on that conductor)
    track = np.flatnonzero(engine.power.conductor_of_track == cond[0])[:1].astype(np.intp)
    if track.size:
        # (the head's own: a step head of its own, on copies of what it writes)
        probe.head = StepHead()
        probe._red, probe._red_changed = engine._red.copy(), engine._red_changed.copy()
        probe.was_stopped = engine.was_stopped.copy()
        running = (track, pos, np.zeros(1), np.zeros(1, np.bool_), cond.copy(), np.zeros(1))
        probe.fused_step(probe, slot, running)
        probe.fused_step.headed(probe, slot, running, False)
        # the rest of a step after passes that went on from the call's, called from Python
        # (``FusedStep._answer``): with a step's answer as the call's
        lane = probe.fused_step._lane
        if lane is not None:
            out, _ = steady_step(lane.args)
            if out[0] == 0:
                steady_tail(lane.args, out)


def _warm_power(engine: Engine) -> None:
    """The solver's paths and the ledger's kernel, on copies, with one train fed where the
    network's first fed segment is."""
    power, solver, ledger = engine.power, engine.solver, engine.ledger
    if power is None or solver is None or ledger is None or engine.n == 0:
        return
    net = solver.net
    fed = net.component_fed[net.node_component[net.seg_cat_a]]
    if not fed.any():
        return
    seg = int(np.flatnonzero(fed)[0])
    cond = np.array([np.searchsorted(net.seg_first, seg, side="right") - 1], np.int64)
    pos = np.array([0.5 * (net.seg_x0[seg] + net.seg_x1[seg])])
    slot = np.zeros(1, np.intp)
    lim, vmax = power.limitation.take(slot), power.max_voltage_v[slot]
    probe, accounts = copy.deepcopy(solver), copy.deepcopy(ledger)
    for p in _PROBE_W:
        res = probe.solve(cond, pos, np.array([p]), max_voltage_v=vmax, limitation=lim, keys=slot)
        accounts.add(res, engine.dt, probe.advance(res, engine.dt), train_index=slot)
    if engine.fused:
        _warm_steady_step(engine, probe, accounts, slot, cond, pos)
    sp = solver.storage.source_params(net.tables.substations)
    fast = solver.method == "fast" and solver.use_kernel
    if fast and sp.simple and bool(np.all(lim.fraction == 1.0)):
        # the fast path, diodes alone, no limitation tables: a collapse is searched in the kernel
        # (``steady_search``); a demand no line carries loads it, and the lasting collapse's path
        collapse = copy.deepcopy(solver)
        for _ in range(2):
            collapse.solve(cond, pos, np.array([_COLLAPSE_W]), max_voltage_v=vmax, limitation=lim,
                           keys=slot)  # fmt: skip
    for kernels in (steady, terminal_newton, newton, laws, power_kernel):
        kernels.load_kernels()
