"""The first half of a coupled step's train physics as one compiled call (numba).

``plan`` runs, for the running trains, the stages the engine calls in turn before the
power solve: ``kernel.observe`` (the start-of-step context), ``driver_kernel.drive`` (the
driver's requests), the brakes held on where SUMO holds a train at a stop, and
``kernel.prepare`` (lagged efforts, blending, electrical demand), then each train's line
demand. It adds no rule of its own: each stage is the kernel its Python function calls
(:func:`netsim.traffic.step.plan_step` is their sequence, ``tests/traffic/test_step.py``
holds it to the separate calls). One call instead of four: numba unboxes every argument
of every call (about 0.1 µs an array) and each Python wrapper costs its own microseconds,
which a step pays for every stage (docs/performance.md, session 16).
"""

from __future__ import annotations

from typing import Any

from netsim.jit import njit
from netsim.traffic import driver_kernel, kernel

__all__ = ["plan"]

_DRAW, _OFFERED = kernel._DRAW, kernel._OFFERED


@njit(cache=True, error_model="numpy")
def plan(  # noqa: PLR0917 (numba: positional)
    ctx: Any, plan_values: Any, demand: Any, trains: Any, st: Any, dt: float, fleet: Any,
    tables: Any, offsets: Any, n_speed: int, inv_speed_step: float, elevation: Any,
    curve: Any, curves: bool, fractions: Any, emergency: Any, mode: Any, envelope_row: Any,
    dv: Any, slots: int, env: Any, inv_env_step: float, env_shift: float, n_nodes: int,
    lag: Any, stopped: Any, hold_brake: float, eff_table: Any, n_current: int,
    inv_current_step: float, has_const: bool, has_storage: bool,
) -> None:  # fmt: skip
    """observe → drive → hold the ``stopped`` trains (``stopped[k]`` is ``trains[k]``'s: no
    traction, the brake request ``hold_brake``) → prepare, for ``trains`` (slots); then
    ``demand[k]``, the line demand of ``trains[k]`` (W, > 0 drawing, < 0 offering)."""
    kernel.observe(
        ctx, trains, st, dt, fleet, tables, offsets, n_speed, inv_speed_step, elevation,
        curve, curves,
    )  # fmt: skip
    driver_kernel.drive(
        fractions, emergency, trains, ctx, st, mode, envelope_row, dv, slots, env,
        inv_env_step, env_shift, n_nodes, fleet, lag, dt,
    )  # fmt: skip
    for k in range(trains.shape[0]):
        if stopped[k]:
            fractions[0, trains[k]] = 0.0
            fractions[1, trains[k]] = hold_brake
    kernel.prepare(
        plan_values, trains, ctx, fractions, emergency, st, fleet, lag, eff_table, offsets,
        n_current, inv_current_step, has_const, has_storage, dt,
    )  # fmt: skip
    for k in range(trains.shape[0]):
        i = trains[k]
        demand[k] = plan_values[_DRAW, i] - plan_values[_OFFERED, i]
