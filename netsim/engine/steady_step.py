"""A steady coupled step in one compiled call: the trains' plan, the power solve, their
motion and the energy ledger.

Most steps of a run are steady: the solve's first pass from the last step's modes is its
answer (:mod:`netsim.power.steady`). For those, :func:`steady_step` runs what the step
would otherwise run as four compiled calls with Python between them: the trains' plan
(``step_kernel.plan``: their demand), the steady kernel's pass on that demand
(``steady._step``), the line's answer to the trains and their motion
(``step_kernel.move_line``), and the energy ledger's step (``ledger_kernel.ledger_step``).
It adds no rule of its own: each stage is the kernel its Python function calls, with the
same arguments, in the same order (the ledger's step and the motion read disjoint arrays),
and a run gives the same results with it or without it (``tests/engine/test_steady_step.py``).
Each of those calls cost its dispatch (numba unboxes every argument, about 0.1 µs an
array) and its Python wrapper's microseconds (docs/performance.md, session 20).

Where the pass is not the step's answer (its status is not 0: a mode changes, a train is
unfed, Newton hands over), the call returns after the plan and the solve's pass: the
engine's step goes on with the general path from the same state (``PowerSolver.solve``,
which runs that pass again, then the motion and the ledger as separate calls).
"""

from __future__ import annotations

from typing import Any

from netsim.jit import njit
from netsim.power import steady
from netsim.power.ledger_kernel import ledger_step
from netsim.power.steady import SRC_CURRENT, SRC_POWER, TR_COMP, TR_CURTAILED, TR_P, TR_U
from netsim.traffic import step_kernel

__all__ = ["steady_step"]


@njit(cache=True, error_model="numpy")
def steady_step(plan: Any, solve: Any, move: Any, ledger: Any, onboard: Any) -> Any:
    """``step_kernel.plan(*plan)``, then ``steady._step(*solve)`` (its demand, ``line_p``,
    is the plan's ``demand``: the same array), and with its status 0 the motion
    (``step_kernel.move_line(move, …)``) and the ledger's step (``ledger_step(…,
    *ledger)``, ``onboard`` the trains' on-board absorption: zeros); the steady kernel's
    answer."""
    step_kernel.plan(*plan)
    out = steady._step(*solve)
    if out[0] != 0:
        return out
    tr_i, tr_f, src_f = out[2], out[3], out[5]
    step_kernel.move_line(move, tr_f[TR_U], tr_f[TR_P])
    ledger_step(
        tr_f[TR_P], solve[steady.LINE_P], tr_f[TR_CURTAILED], onboard, tr_f[TR_U],
        tr_i[TR_COMP], src_f[SRC_POWER], src_f[SRC_CURRENT], *ledger,
    )  # fmt: skip
    return out
