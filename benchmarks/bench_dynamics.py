"""Benchmark: driver + train physics for N trains, one step (no SUMO, no power solver).

    python benchmarks/bench_dynamics.py [--trains 100] [--steps 2000]

Prints µs per step for each stage and in total, for an ideal line and with
``apply_line_response`` (a line that accepts half of the regeneration).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import drive, new_driver, set_target
from netsim.traffic.efforts import observe, prepare_efforts
from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
from netsim.traffic.fleet import compile_fleet
from netsim.traffic.line_coupling import apply_line_response
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.motion import advance
from netsim.traffic.state import Commands, new_state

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trains", type=int, default=100)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    n = args.trains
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
    rows = envelopes.row_offset(np.zeros(n, dtype=np.intp))
    for with_line in (False, True):
        state = new_state(fleet, position_m=np.linspace(0.0, 20_000.0, n))
        driver = new_driver(fleet, rows)
        set_target(
            driver,
            fleet,
            state,
            profile,
            slot=0,
            trains=np.arange(n),
            position_m=np.full(n, length),
            speed_m_per_s=np.zeros(n),
        )
        cmd = Commands.zeros(n)
        stages = np.zeros(5)
        half = np.full(n, 0.5)
        voltage = np.full(n, 3000.0)
        for _ in range(args.steps):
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
                )
            t4 = time.perf_counter()
            advance(fleet, state, plan, ctx)
            t5 = time.perf_counter()
            stages += np.diff([t0, t1, t2, t3, t4, t5])
        us = stages / args.steps * 1e6
        label = "with apply_line_response" if with_line else "ideal line"
        print(
            f"{n} trains, {label}: observe {us[0]:.1f} µs, drive {us[1]:.1f} µs, "
            f"prepare {us[2]:.1f} µs, line {us[3]:.1f} µs, advance {us[4]:.1f} µs, "
            f"total {us.sum():.1f} µs/step"
        )


if __name__ == "__main__":
    main()
