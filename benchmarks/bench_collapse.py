"""Cost of a reported voltage collapse: random 3 kV networks overloaded until they collapse.

    python benchmarks/bench_collapse.py                 # seeds 100000-100011, fast path
    python benchmarks/bench_collapse.py --count 40 --method sparse

Each network is ``random_snapshot`` with every option (current limits, storage variety,
tables, inverter thresholds) at load x 3, then stripped of its low-voltage limitation so
that the demand can exceed what the line delivers. Prints, per collapsing network, the
feasible factor and the time of one cold solve (bisection, continuation and the mode
search included), then the total. See docs/performance.md ("Collapse path").
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from netsim.power.snapshot import solve_snapshot_data
from netsim.power.spice import random_snapshot


def overloaded(seed: int) -> dict[str, Any]:
    data = random_snapshot(np.random.default_rng(seed), load_scale=3.0, current_limits=True,
                           storage_variety=True, limitation_tables=True,
                           inverter_thresholds=True)  # fmt: skip
    data["power_supply"]["low_voltage_limitation"] = False
    for t in data["trains"]:
        t.pop("traction_current_limitation", None)
    return data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=100000)
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--method", choices=("fast", "sparse", "auto"), default="fast")
    args = ap.parse_args()
    solve_snapshot_data(overloaded(args.seed), method=args.method)  # compile / load kernels
    total, n = 0.0, 0
    for seed in range(args.seed, args.seed + args.count):
        data = overloaded(seed)
        t0 = time.process_time()
        res = solve_snapshot_data(data, method=args.method)
        dt = time.process_time() - t0
        if res["status"] == "ok":
            continue
        total, n = total + dt, n + 1
        print(f"seed {seed}: {res['status']} at {res['max_load_factor']:.4f}, {dt * 1e3:8.0f} ms")
    each = total / max(n, 1)
    print(f"{n} of {args.count} networks collapse; {total:.2f} s in all, {each:.2f} s each")


if __name__ == "__main__":
    main()
