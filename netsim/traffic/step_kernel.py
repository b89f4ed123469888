"""A coupled step's train physics in two compiled calls (numba), one on each side of the
power solve.

``plan`` runs, for the running trains, the stages before the solve: ``kernel.observe``
(the start-of-step context), ``driver_kernel.drive`` (the driver's requests), the brakes
held on where SUMO holds a train at a stop, and ``kernel.prepare`` (lagged efforts,
blending, electrical demand), then each train's line demand. ``move`` runs the stages
after it: ``kernel.line_response`` (the line's answer: traction cut to what was delivered,
refused regeneration burned) and ``kernel.advance`` (the motion and the trains' energy
ledger), then each train's new speed for SUMO. They add no rule of their own: each stage
is the kernel its Python function calls (:mod:`netsim.traffic.step` has the sequences,
``tests/traffic/test_step.py`` holds them to the separate calls). Two calls instead of
six: numba unboxes every argument of every call (about 0.1 µs an array) and each Python
wrapper costs its own microseconds, which a step pays for every stage
(docs/performance.md, session 16).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from netsim.jit import njit
from netsim.traffic import driver_kernel, kernel

__all__ = ["move", "move_line", "plan"]

_DRAW, _OFFERED, _SPEED = kernel._DRAW, kernel._OFFERED, kernel._SPEED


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


@njit(cache=True, error_model="numpy")
def move(  # noqa: PLR0917 (numba: positional)
    speed: Any, trains: Any, plan_values: Any, ctx: Any, st: Any, energy: Any, fleet: Any,
    line: bool, voltage: Any, power_w: Any, offsets: Any, eff_table: Any, n_current: int,
    inv_current_step: float, has_const: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """With ``line``, the line's answer to ``trains`` (slots; ``voltage[k]`` and the
    delivered ``power_w[k]``, > 0 drawn, < 0 regeneration accepted, are ``trains[k]``'s),
    as ``apply_line_response`` gives it; then the motion (``advance``); ``speed[k]``, the
    speed ``trains[k]`` ends the step with."""
    m = trains.shape[0]
    if line:
        accepted, delivered, burned = np.empty(m), np.empty(m), np.empty(m)
        for k in range(m):
            # np.maximum(x, 0.0) exactly (a signed zero kept)
            up, down = power_w[k], -power_w[k]
            delivered[k] = up if up >= 0.0 else 0.0
            accepted[k] = down if down >= 0.0 else 0.0
        kernel.line_response(
            burned, trains, plan_values, ctx, st, voltage, accepted, delivered, True, fleet,
            offsets, eff_table, n_current, inv_current_step, has_const, has_storage, dt,
        )  # fmt: skip
    ds = np.zeros(st.shape[1])
    kernel.advance(ds, trains, energy, st, plan_values, ctx, fleet, line, has_storage, dt)
    for k in range(m):
        speed[k] = st[_SPEED, trains[k]]


@njit(cache=True, error_model="numpy")
def move_line(args: Any, voltage: Any, power_w: Any) -> None:
    """``move`` with the line's answer (``voltage``, ``power_w``), its other arguments in
    the tuple ``args`` (``netsim.traffic.step.move_args``)."""
    move(*(*args[:7], True, voltage, power_w, *args[7:]))
