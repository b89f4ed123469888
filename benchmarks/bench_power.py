"""Power solver benchmark: steady stepping throughput and cost versus network size.

Run from the repository root::

    python benchmarks/bench_power.py            # full run (a few minutes)
    python benchmarks/bench_power.py --quick    # smaller counts, for a smoke test

Part 1, the 250 km double-track line (15 substations, 15 paralleling posts, 30 trains):
solves per second in the steady stepping path (every step the trains move 20 m, turning
back at the line ends, and their powers change a little; warm start, topology reused), for
the fast impedance-matrix path, the sparse nodal path and a naive dense solve
(numpy.linalg.solve on the dense nodal matrix per Newton iteration), all in the same run.

Part 2, networks of increasing size (extra section points on the same line, 30 trains): one
warm-started solve in milliseconds for the sparse path, the fast path (up to its node limit)
and the naive dense solve (up to 4,000 nodes: beyond it takes seconds per solve).

Part 3, a 750 V metro line with storage (examples/power/metro_750v_storage.yaml: nine
current-limited substations, one with an inverter threshold, a converter supercapacitor
and a passive battery, SOC integrated every step), 20 trains: solves per second of the
fast and sparse paths and the share of steps the compiled steady kernel took.

Times are process CPU time (time.process_time), which is less disturbed by other programs on
a shared machine than wall time; wall time is printed beside it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout, not an install

from netsim.power import PowerSolver, compile_network, kernel
from netsim.power.snapshot import load_snapshot, snapshot_tables
from netsim.power.synthetic import multi_track_line

LIMITS = {"max_voltage_v": 3900.0, "min_voltage_v": 2000.0, "zero_power_voltage_v": 1000.0}
LENGTH = 250_000.0


def trains(n: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    cond = rng.integers(0, 2, n)
    pos = rng.uniform(0.0, LENGTH, n)
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    direction = np.where(cond == 0, 1.0, -1.0)
    return cond, pos, phase, direction


def movements(
    pos: np.ndarray, direction: np.ndarray, phase: np.ndarray, *, steps: int, length: float,
    step_m: float, power_w: float, rate: float,
) -> list[tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """The trains' positions and powers of every step, computed before a timed loop (they are
    not the solver's work): ``step_m`` a step, turning back at the line ends, powers
    ``power_w * sin(phase + rate * k)``."""
    direction = direction.copy()
    out = []
    for k in range(steps):
        pos = pos + step_m * direction
        turn = (pos < 0.0) | (pos > length)
        direction[turn] *= -1.0
        pos = np.clip(pos, 0.0, length)
        out.append((pos, power_w * np.sin(phase + rate * k)))
    return out


def stepping(
    method: str, steps: int, n_trains: int = 30, extra: int = 0
) -> tuple[float, float, int, int]:
    """(cpu seconds per solve, wall seconds per solve, nodes, failures) over ``steps`` steps."""
    net = compile_network(multi_track_line(length_m=LENGTH, extra_points_per_track=extra))
    solver = PowerSolver(net, method=method)
    cond, pos, phase, direction = trains(n_trains)
    solver.solve(cond, pos, 4e6 * np.sin(phase), **LIMITS)  # first solve: cold
    inputs = movements(pos, direction, phase, steps=steps, length=LENGTH, step_m=20.0,
                       power_w=4e6, rate=0.01)  # fmt: skip
    failures = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for pos_k, p_k in inputs:
        res = solver.solve(cond, pos_k, p_k, **LIMITS)
        failures += not res.converged
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    return cpu / steps, wall / steps, net.n_nodes, failures


def part1(steps: int) -> None:
    print("250 km double track, 15 substations, 15 paralleling posts, 30 trains; steady stepping")
    print(
        f"{'path':<8} {'solves/s (cpu)':>15} {'solves/s (wall)':>16} "
        f"{'us/solve':>9} {'not conv.':>9}"
    )
    for method, n in (
        ("fast", steps),
        ("sparse", max(steps // 20, 20)),
        ("dense", max(steps // 20, 20)),
    ):
        cpu, wall, nodes, fail = stepping(method, n)
        print(f"{method:<8} {1 / cpu:>15.0f} {1 / wall:>16.0f} {cpu * 1e6:>9.1f} {fail:>9d}")
    print(f"(compiled network: {nodes} nodes before the trains are inserted)")


def part2(sizes: list[int], steps: int) -> None:
    print("\nnetwork size scaling (30 trains, warm start): ms per solve (cpu)")
    print(f"{'extra pts':>9} {'nodes':>7} {'sparse':>9} {'fast':>9} {'dense':>9}")
    for extra in sizes:
        sp_cpu, _, nodes, _ = stepping("sparse", steps, extra=extra)
        fast = stepping("fast", steps, extra=extra)[0] if nodes <= 3000 else float("nan")
        dense = (
            stepping("dense", max(2, steps // 10), extra=extra)[0]
            if nodes <= 4100
            else float("nan")
        )
        print(
            f"{extra:>9d} {nodes:>7d} {sp_cpu * 1e3:>9.2f} {fast * 1e3:>9.2f} {dense * 1e3:>9.2f}"
        )


METRO = Path(__file__).resolve().parents[1] / "examples" / "power" / "metro_750v_storage.yaml"
METRO_LIMITS = {"max_voltage_v": 1000.0, "min_voltage_v": 500.0, "zero_power_voltage_v": 400.0}


def metro(method: str, steps: int, n_trains: int = 20) -> tuple[float, float, float]:
    """(cpu s per solve, wall s per solve, share of steps in the steady kernel)."""
    net = compile_network(snapshot_tables(load_snapshot(METRO)))
    solver = PowerSolver(net, method=method)
    rng = np.random.default_rng(2)
    length = 20_500.0
    cond = np.arange(n_trains) % 2
    pos = rng.uniform(0.0, length, n_trains)
    phase = rng.uniform(0.0, 2.0 * np.pi, n_trains)
    direction = np.where(cond == 0, 1.0, -1.0)
    solver.solve(cond, pos, 2e6 * np.sin(phase), **METRO_LIMITS)  # cold
    inputs = movements(pos, direction, phase, steps=steps, length=length, step_m=15.0,
                       power_w=2e6, rate=0.02)  # fmt: skip
    before = kernel.STATS["steady"]
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for pos_k, p_k in inputs:
        res = solver.solve(cond, pos_k, p_k, **METRO_LIMITS)
        solver.advance(res, 1.0)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    return cpu / steps, wall / steps, (kernel.STATS["steady"] - before) / steps


def part3(steps: int) -> None:
    print("\n750 V metro, 9 substations, converter supercapacitor + battery, 20 trains, SOC")
    print(f"{'path':<8} {'solves/s (cpu)':>15} {'solves/s (wall)':>16} {'steady kernel':>14}")
    for method, n in (("fast", steps), ("sparse", max(steps // 10, 20))):
        cpu, wall, share = metro(method, n)
        print(f"{method:<8} {1 / cpu:>15.0f} {1 / wall:>16.0f} {share:>13.1%}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and sizes")
    args = parser.parse_args()
    # the first solves of a process compile (or load) the numba kernels: not steady stepping
    t0 = time.perf_counter()
    stepping("fast", 200)
    metro("fast", 200)
    print(
        f"(kernels compiled or loaded and warmed up in {time.perf_counter() - t0:.1f} s, not timed)"
    )
    part1(300 if args.quick else 3000)
    sizes = [0, 250, 1000] if args.quick else [0, 250, 500, 1000, 1500, 2000, 2500]
    part2(sizes, 5 if args.quick else 20)
    part3(300 if args.quick else 3000)


if __name__ == "__main__":
    main()
