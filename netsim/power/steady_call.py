"""The steady kernel's pass prepared for a compiled step outside the solver, and kept.

The engine's fused steady step (:mod:`netsim.engine.steady_step`) plans the trains' demand
and solves the network in one compiled call: it calls the steady kernel's first pass
(``steady._step``) itself, with the arguments :func:`prepare` builds, on the demand it has
just planned, and hands the answer to :func:`finish`, which leaves the solver's state as
``steady_solve`` would have, and to :func:`result`, which makes the result it would have
made (when it is asked for: the engine keeps the answer and makes the result when read).
The arguments are ``steady_solve``'s own (the same helpers build them), so the result
never depends on which of the two made the pass.

:class:`SteadyCalls` keeps the last call prepared and gives it again while it still holds:
the same arrays come in (the engine's buffers of the running trains, written in place each
step), and the solver's warm start, source modes and source parameters are the ones the
call holds. The compiled step writes the next warm start into the call's own arrays, so a
steady run prepares its call again only when one of these changes (a train enters or
leaves, a general-path solve, a storage unit's voltage moves), not every step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from netsim.power import laws as L
from netsim.power.limitation import Limitation
from netsim.power.result import PowerResult
from netsim.power.steady import (
    ARG_COND,
    ARG_POS,
    ARG_SEEN,
    ARG_TR_MODE,
    ARG_WARM,
    LINE_P,
    Packed,
    Static,
    _passes,
    _power_result,
    _seen,
    _start,
    _static,
    _step_args,
    _take,
)
from netsim.power.steady_modes import NONE, ModeSet, mode_set
from netsim.power.tables import FloatArray, IntArray

if TYPE_CHECKING:
    from netsim.power.solver import PowerSolver

__all__ = ["SteadyCall", "SteadyCalls", "finish", "prepare", "result"]


class SteadyCall(NamedTuple):
    """The steady kernel's first pass of one instant, ready to be called (:func:`prepare`):
    ``steady._step``'s arguments, the source modes it starts from, the sources'
    parameters, and the instant's inputs and the trains' limits they were built from
    (``steady._static``, the solver's ``_limits``)."""

    args: tuple[Any, ...]
    src_mode: IntArray
    sp: L.SourceParams
    static: Static
    lim: Any
    #: the source modes' formulation in the arguments, where the call owns its arrays
    #: (:meth:`SteadyCalls.switch` writes another mode set's into them); else None
    ms: ModeSet | None = None


def prepare(
    solver: PowerSolver,
    conductor: IntArray,
    position_m: FloatArray,
    line_p: FloatArray,
    lim: Any,
    *,
    own: bool = False,
) -> SteadyCall | None:
    """``steady_solve``'s first pass as a call of ``steady._step`` that another compiled
    step makes (``netsim.engine.steady_step``), which hands its answer to :func:`finish`;
    None where ``steady_solve`` would hand over before that pass, or would need Python
    after it (a formulation whose answer is verified on the full netlist). ``line_p`` may
    be written until the call (the trains' demand, planned in the same compiled step). A
    status other than 0 is the general path's step (``solver.solve`` from the same
    state). ``own``: the call's formulation arrays are copies of its own (the mode set's
    are the solver's caches'), so that :meth:`SteadyCalls.switch` can write into them."""
    start = _start(solver, conductor)
    if start is None:
        return None
    sp, src_mode, prev_mode, warm = start
    assert solver._fast is not None
    ms = mode_set(solver, solver._fast, sp, src_mode)
    if ms is None or ms.verify:
        return None
    owned = _owned(ms) if own else None
    static = _static(solver, sp, conductor, position_m, line_p, lim)
    seen = _seen(src_mode, prev_mode)
    args = _step_args(solver, sp, static, owned or ms, src_mode, prev_mode, warm, NONE, seen)
    return SteadyCall(args, src_mode, sp, static, lim, owned)


def _owned(ms: ModeSet) -> ModeSet:
    """A copy of ``ms`` in arrays of its own."""
    sources, p, a, b = ms.term
    term = (sources.copy(), p.copy(), a.copy(), b.copy())
    return ModeSet(ms.zf.copy(), ms.v0.copy(), ms.law_a.copy(), ms.law_b.copy(), term,
                   ms.floating, ms.verify)  # fmt: skip


def finish(solver: PowerSolver, call: SteadyCall, out: Any, src_mode: IntArray) -> None:
    """The solver's state after a :func:`prepare`d call's step, solved (status 0) at
    ``src_mode`` (the call's own, or the modes the passes going on from it ended in,
    :meth:`SteadyCalls.resume`), as ``steady_solve`` leaves it (its result:
    :func:`result`). The solver's warm start is the call's own warm-start arrays
    (``ARG_TR_MODE``, ``ARG_WARM``: the solver's, which nothing else holds), into which the
    compiled step wrote the answer's modes and voltages (``steady_step``), so that the same
    call can be made again at the next instant (:class:`SteadyCalls`)."""
    assert out[0] == 0
    into = (call.args[ARG_TR_MODE], call.args[ARG_WARM])
    _take(solver, out[2], out[3], out[6], src_mode, into)


def result(
    out: Any, src_mode: IntArray, *, power_w: FloatArray, onboard: FloatArray
) -> PowerResult:
    """The result of a step a :func:`prepare`d call solved (status 0) at ``src_mode``, as
    ``steady_solve`` gives it. It may be made later (after other calls): ``out``'s arrays
    are the answer's, never written after it."""
    return _power_result(Packed(*out[2:]), power_w=power_w, onboard=onboard, src_mode=src_mode,
                         iters=out[1])  # fmt: skip


class SteadyCalls:
    """A solver's steady calls for a compiled step (``PowerSolver.steady_calls``): the last
    one prepared, given again while it holds."""

    def __init__(self, solver: PowerSolver) -> None:
        self.solver = solver
        self.switched = 0  #: calls made for new source modes in place (:meth:`switch`)
        #: the last call prepared, and what it was prepared with (keys, limits, conductors,
        #: positions, demand: the arrays themselves)
        self._kept: tuple[SteadyCall, tuple[Any, ...]] | None = None

    def call(
        self,
        conductor: IntArray,
        position_m: FloatArray,
        line_p: FloatArray,
        *,
        max_voltage_v: FloatArray,
        limitation: Limitation,
        keys: IntArray,
    ) -> SteadyCall | None:
        """The steady kernel's first pass of this instant, for a compiled step to make, as
        ``PowerSolver.solve`` with these arguments (no on-board storage, warm) would make
        it; ``line_p`` is the demand, which may be written until the call. None: ``solve``
        takes the step. The call's answer goes to :func:`finish` and :func:`result` if its
        status is 0, to :meth:`resume` if it is 6, else the step to ``solve`` (from the same
        state: the call changed none of it). The same
        call is given again while the same arrays come in and it holds the solver's state
        (:meth:`holds`); the compiled step that makes it empties its record of mode sets
        tried (``ARG_SEEN``'s count) first, each instant."""
        solver = self.solver
        if solver._fast is None or not solver.use_kernel:
            return None
        kept = self._kept
        if kept is not None:
            call, (k, vm, lt, cd, ps, lp) = kept
            if (
                k is keys and vm is max_voltage_v and lt is limitation and cd is conductor
                and ps is position_m and lp is line_p and self.holds(call)
            ):  # fmt: skip
                return call
            self._kept = None
        given = (keys, max_voltage_v, limitation, conductor, position_m, line_p)
        conductor = np.asarray(conductor, np.int64)
        solver._follow_keys(np.asarray(keys, np.int64))
        if solver._tr_mode is not None and solver._tr_u is not None:
            # the warm start in arrays of the call's own (the compiled step writes the next
            # one into them; a result's arrays are never written after it)
            solver._tr_mode, solver._tr_u = solver._tr_mode.copy(), solver._tr_u.copy()
        lim = solver._limits(conductor.size, max_voltage_v, 0.0, 0.0, limitation)
        # (a call that can last several instants owns its formulation: without storage
        # units the sources' parameters do not move; with them a call lasts one instant)
        own = not solver.storage.table.ids
        prepared = prepare(solver, conductor, position_m, line_p, lim, own=own)
        if prepared is None or prepared.args[LINE_P] is not line_p:
            return None  # (a demand copied on the way would not be the one planned)
        # (the call reads the given arrays themselves, or views of them: in place is seen)
        if np.shares_memory(prepared.args[ARG_COND], given[3]) and np.shares_memory(
            prepared.args[ARG_POS], given[4]
        ):
            self._kept = (prepared, given)
        return prepared

    def resume(self, call: SteadyCall, out: Any) -> tuple[ModeSet, IntArray, Any] | None:
        """Where a :meth:`call`'s status is 6 (the sources change modes), the steady passes
        ``PowerSolver.solve`` would make with the same arguments, the first being the call's
        (``out``: not made again): the source modes they end in, their formulation, and
        their answer (as the call's, status 0; to :func:`finish` and :func:`result`, and
        the modes to :meth:`switch`). None where ``solve`` must
        take the step: another status, or passes that end in the general path's case
        (nothing of the solver's state was changed: ``solve`` makes the step from the same
        state)."""
        if out[0] != 6:
            return None
        a = call.args
        got = _passes(self.solver, call.sp, call.static, call.lim, call.src_mode,
                      a[ARG_TR_MODE], a[ARG_WARM], first=(out, a[ARG_SEEN]))  # fmt: skip
        if got is None:
            return None
        ms, src_mode, iters, pk = got
        return ms, src_mode, (0, iters, *pk)

    def switch(self, call: SteadyCall, src_mode: IntArray, ms: ModeSet) -> bool:
        """After :meth:`resume` ended in other source modes ``src_mode`` (their formulation
        ``ms``), the call made for them in place, as :func:`prepare` would make it at the
        next instant: its source modes and formulation written into its own arrays (its
        warm start is written by the compiled step). Where it owns them, the new
        formulation has the same kind and shapes (the base modes' has no linear laws, the
        others' have), and ``steady_solve`` would start from those modes. True: done (the
        call holds the solver's state once :func:`finish` is given ``call.src_mode``);
        False: the call is as it was (the next instant's is prepared anew)."""
        own = call.ms
        if own is None or ms.verify or ms.floating != own.floating:
            return False
        if not call.sp.simple and L.on_delivery_limit(src_mode):
            return False  # (``_start``: the general path's low starts apply)
        pairs = ((own.zf, ms.zf), (own.v0, ms.v0), (own.law_a, ms.law_a),
                 (own.law_b, ms.law_b), *zip(own.term, ms.term, strict=True))  # fmt: skip
        if any(a.shape != b.shape or a.dtype != b.dtype for a, b in pairs):
            return False
        for a, b in pairs:
            a[...] = b
        call.src_mode[:] = src_mode
        self.switched += 1
        return True

    def holds(self, call: SteadyCall) -> bool:
        """Whether ``call`` holds the solver's state now."""
        solver, a = self.solver, call.args
        # (a call that owns its formulation is one without storage units, whose sources'
        # parameters do not move: ``call``'s ``own``)
        return (
            a[ARG_TR_MODE] is solver._tr_mode
            and a[ARG_WARM] is solver._tr_u
            and call.src_mode is solver._src_mode
            and (
                call.ms is not None
                or call.sp is solver.storage.source_params(solver.net.tables.substations)
            )
        )
