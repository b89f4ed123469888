"""The formulation of one set of source modes for the steady kernel (:mod:`netsim.power.steady`).

For each mode set the steady kernel solves what the general path's first pass would:
``FastCore.solve`` takes the mode network, else the network with the sources at a power
limit as constant-power terminals, else the Woodbury elimination (left to the general
path here), else every source off its base law compensated on the base network. This
module picks that formulation and gives the kernel its arrays (:class:`ModeSet`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from netsim.power import laws as L
from netsim.power.tables import FloatArray, IntArray
from netsim.power.terminal_newton import compensating_laws

if TYPE_CHECKING:
    from netsim.power.solver import PowerSolver
    from netsim.power.zbus import FastCore

__all__ = ["NONE", "ModeSet", "mode_set"]

#: an empty float array (an absent law or warm start)
NONE = np.zeros(0)
#: mode sets' formulations kept for one set of source parameters, at most
_KEPT = 256


@dataclass(frozen=True, slots=True)
class ModeSet:
    """The first pass's formulation for one set of source modes (``FastCore.solve``)."""

    zf: FloatArray
    v0: FloatArray
    law_a: FloatArray  # the sources' linear law in zf (a + b·u); empty: their Norton law
    law_b: FloatArray
    #: the sources solved as terminals at their busbars, and their laws a + b·u + p/u
    #: (a, b empty: constant power)
    term: tuple[IntArray, FloatArray, FloatArray, FloatArray] = (
        np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0)
    )  # fmt: skip
    #: the compensated formulation (no section need have a conducting source: before each
    #: pass the kernel checks whether the general path would wake one)
    floating: bool = False
    #: its answer must be checked on the full netlist (``solver._verified``)
    verify: bool = False


def mode_set(
    solver: PowerSolver, core: FastCore, sp: L.SourceParams, src_mode: IntArray
) -> ModeSet | None:
    """The formulation of the general path's first pass for ``src_mode`` (``FastCore.solve``:
    the mode network, else the power terminals', else the Woodbury elimination, which is left
    to the general path, else the compensated one); kept on the solver for these source
    parameters (a hand-over's passes go through a few mode sets and back, step after step)."""
    key = src_mode.tobytes()
    kept = solver._steady_modes
    e_v = sp.e_v.tobytes()
    if kept is None or kept[0] is not sp or kept[1] != e_v or len(kept[2]) >= _KEPT:
        kept = solver._steady_modes = (sp, e_v, {})
    sets = kept[2]
    cached: ModeSet | None = sets.get(key)
    if cached is not None:
        return cached
    out: ModeSet | None
    if bool(src_mode.any()):
        if not core.refactor_modes:
            return None  # the Woodbury or compensated formulations: general path
        mode_net = core.mode_network_laws(sp, src_mode)
        terminals = core.power_terminal_network(sp, src_mode) if mode_net is None else None
        if mode_net is not None:
            out = ModeSet(*mode_net[0], *mode_net[1])
        elif terminals is not None and terminals[4].size:
            zf, v0, lin_a, lin_b, pw, p = terminals
            out = ModeSet(zf, v0, lin_a, lin_b, (pw, p, NONE, NONE))
        else:
            out = _compensated(solver, core, sp, src_mode)
            if out is None:
                return None
    else:
        out = ModeSet(core.zf, core.base_voltages(sp), NONE, NONE)
    sets[key] = out
    return out


def _compensated(
    solver: PowerSolver, core: FastCore, sp: L.SourceParams, src_mode: IntArray
) -> ModeSet | None:
    """The compensated formulation of ``src_mode`` (``FastCore._solve_compensated``) where the
    general path's first pass uses it (not the Woodbury elimination); None otherwise."""
    comp = np.flatnonzero(src_mode != L.S_BASE)
    v0 = core.base_voltages(sp)
    if core._eliminate(sp, src_mode, comp, v0) is not None:
        return None  # Woodbury: left to the general path
    law = compensating_laws(sp, src_mode, comp)
    on_limit = L.on_limit(src_mode)
    return ModeSet(core.zf, v0, NONE, NONE, (comp, law.p, law.a, law.b), True, on_limit)
