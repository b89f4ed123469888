"""Benchmark: driver + train physics for N trains, one step (no SUMO, no power solver).

    python benchmarks/bench_dynamics.py [--trains 10 100 500] [--steps 300] [--repeats 20]

Prints µs per step (observe + drive + prepare_efforts [+ apply_line_response] + advance)
for an ideal line and, as the coupled engine runs it, with ``apply_line_response`` (a
line that accepts half of the regeneration and delivers the power asked for) and
``sync_from_sumo``: the best block (least disturbed by other processes) and the median.
The compiled kernels are warmed up (compiled or loaded from numba's cache) before timing.
"""

from __future__ import annotations

import argparse
import sys
import time
import timeit
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import STOP_SLOT, drive, driver_actions, new_driver, set_target
from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.simulate import step
from netsim.traffic.state import Commands, new_state, sync_from_sumo

STOCK = {
    "tare_mass_t": 454.0,
    "load_mass_t": 47.0,
    "length_m": 202.0,
    "rotating_mass_factor": 1.04,
    "max_speed_kmh": 300.0,
    "davis": {"a_n": 3808.0, "b_n_per_m_per_s": 137.1, "c_n_per_m_per_s2": 7.14},
    "traction": {
        "effort": {"speed_kmh": [0.0, 300.0], "force_kn": [370.0, 370.0]},
        "max_power_w": 6.9e6,
        "motored_weight_share": 0.5,
    },
    "braking": {
        "electric": {
            "effort": {"speed_kmh": [0.0, 300.0], "force_kn": [300.0, 300.0]},
            "max_power_w": 5.0e6,
        },
        "pneumatic": {"service_deceleration_m_per_s2": 0.9, "emergency_deceleration_m_per_s2": 1.2},
    },
    "adhesion": {"model": "muller", "mu0": 0.3, "k_per_kmh": 0.008},
    "auxiliary_power_w": 200_000.0,
}


def _setup(n: int) -> tuple[Any, ...]:
    rs = RollingStock.model_validate(STOCK, strict=False)
    fleet = compile_fleet([rs] * n)
    length = 100_000.0
    profile = LineProfile.from_ranges(
        start_m=0.0,
        end_m=length + 20_000.0,
        gradients=[(10_000.0, 30_000.0, 8.0), (50_000.0, 70_000.0, -8.0)],
        curves=[(20_000.0, 22_000.0, 3000.0)],
        speed_limits=[(0.0, 120_000.0, 300.0), (40_000.0, 45_000.0, 200.0)],
    )
    specs = [EnvelopeSpec(1.0, rs.length_m, rs.max_speed_kmh / 3.6, 0.6, 1.04)]
    envelopes = build_envelopes(profile, specs)
    state = new_state(fleet, position_m=np.linspace(0.0, 20_000.0, n))
    driver = new_driver(fleet, envelopes.row_offset(np.zeros(n, dtype=np.intp)))
    set_target(
        driver,
        fleet,
        state,
        profile,
        slot=STOP_SLOT,
        trains=np.arange(n),
        position_m=np.full(n, length),
        speed_m_per_s=np.zeros(n),
    )
    return fleet, profile, envelopes, state, driver


def _block(n: int, steps: int, *, with_line: bool) -> np.ndarray:
    """µs per step of each stage over ``steps`` steps (trains accelerating, cruising,
    braking: a fresh start each block so every block sees the same mix)."""
    fleet, profile, envelopes, state, driver = _setup(n)
    cmd = Commands.zeros(n)
    stages = np.zeros(6)
    half = np.full(n, 0.5)
    voltage = np.full(n, 3000.0)
    speed, position = np.empty(n), np.empty(n)
    for _ in range(steps):
        np.copyto(speed, state.speed_m_per_s)  # what SUMO would report
        np.copyto(position, state.position_m)
        t_sync = time.perf_counter()
        if with_line:
            sync_from_sumo(fleet, state, speed_m_per_s=speed, position_m=position)
        t0 = time.perf_counter()
        ctx = observe(fleet, state, profile, dt_s=1.0)
        t1 = time.perf_counter()
        drive(fleet, state, ctx, driver, envelopes, dt_s=1.0, out=cmd)
        t2 = time.perf_counter()
        plan = prepare_efforts(fleet, state, ctx, cmd, dt_s=1.0)
        t3 = time.perf_counter()
        if with_line:
            apply_line_response(
                fleet,
                state,
                plan,
                ctx,
                pantograph_voltage_v=voltage,
                accepted_regen_w=plan.electrical.regen_offered_w * half,
                delivered_power_w=plan.electrical.line_draw_w,
            )
        t4 = time.perf_counter()
        advance(fleet, state, plan, ctx)
        t5 = time.perf_counter()
        stages += np.diff([t_sync, t0, t1, t2, t3, t4, t5])
    return stages / steps * 1e6


def _block_step(n: int, steps: int) -> float:
    """µs per call of ``netsim.traffic.simulate.step`` (driver + physics, ideal line),
    timed as a whole: what an engine loop pays."""
    fleet, profile, envelopes, state, driver = _setup(n)
    cmd = Commands.zeros(n)
    t0 = time.perf_counter()
    for _ in range(steps):
        step(fleet, state, profile, dt_s=1.0, commands=cmd, driver=driver, envelopes=envelopes)
    return (time.perf_counter() - t0) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trains", type=int, nargs="+", default=[10, 100, 500])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    t0 = time.perf_counter()
    _block(2, 2, with_line=True)  # compile (or load from numba's cache) every kernel
    _block_step(2, 2)
    print(f"warm-up (kernels compiled or loaded from cache): {time.perf_counter() - t0:.2f} s")
    print(f"best and median of {args.repeats} blocks of {args.steps} steps (dt = 1 s)")
    for n in args.trains:
        whole = np.array([_block_step(n, args.steps) for _ in range(args.repeats)])
        print(
            f"{n:4d} trains, simulate.step (driver + physics) best {whole.min():7.1f} µs/step, "
            f"median {np.median(whole):7.1f}"
        )
        cmd = Commands.zeros(n)
        cmd.fractions[0] = np.linspace(0.0, 1.0, n)
        cost = min(timeit.repeat(partial(driver_actions, cmd), number=2000, repeat=5)) / 2000
        print(f"{n:4d} trains, driver_actions (on demand)          {cost * 1e6:7.1f} µs")
        for with_line in (False, True):
            blocks = np.array(
                [_block(n, args.steps, with_line=with_line) for _ in range(args.repeats)]
            )
            totals = blocks.sum(axis=1)
            best = blocks[np.argmin(totals)]
            label = "with line response + sync" if with_line else "ideal line"
            print(
                f"{n:4d} trains, {label:25s} total best {totals.min():7.1f} µs/step, "
                f"median {np.median(totals):7.1f}  (best: sync {best[0]:.1f}, "
                f"observe {best[1]:.1f}, drive {best[2]:.1f}, prepare {best[3]:.1f}, "
                f"line {best[4]:.1f}, advance {best[5]:.1f})"
            )


if __name__ == "__main__":
    main()
