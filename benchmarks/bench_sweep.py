"""``netsim sweep`` on Dask: a 16-run sweep of tiny.yaml on 1 and on 2 local workers.

    python benchmarks/bench_sweep.py          # 16 runs, 1 then 2 workers

Prints, per worker count: the sweep's wall time (cluster start, the runs, the tables),
the sum of the runs' own wall times (measured inside the workers), the speed-up of 2
workers over 1, and the overhead per run — wall time × workers − the runs' own time,
divided by the runs: what Dask, the cluster's start and the client cost each run.
Results in docs/performance.md ("Sweeps on Dask").
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

SWEEP = f"""\
name: bench-sweep
scenario: {REPO / "timetables" / "tiny.yaml"}
parameters:
  - path: rolling_stock.emu.braking.electric.max_power_w
    values: [1.0e6, 2.0e6, 3.0e6, 3.6e6]
  - path: power_supply.substations.SSE_A.no_load_voltage_v
    values: [3400, 3500, 3600, 3700]
"""


def measure(workers: int, plan: object, tmp: Path) -> dict[str, float]:
    from netsim.service.batch import run_sweep

    t0 = time.perf_counter()
    result = run_sweep(plan, tmp / f"w{workers}", workers=workers, progress=False)  # type: ignore[arg-type]
    wall = time.perf_counter() - t0
    own = sum(float(r["run_wall_time_s"]) for r in result.rows)
    n = len(result.rows)
    assert not result.failed, result.failed
    return {
        "workers": workers,
        "runs": n,
        "wall_s": round(wall, 2),
        "runs_own_s": round(own, 2),
        "overhead_per_run_s": round((wall * workers - own) / n, 3),
    }


def main() -> None:
    os.environ.setdefault("PYTHONPATH", str(REPO))
    from netsim.service.sweep_plan import load_sweep

    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        (tmp / "sweep.yaml").write_text(SWEEP)
        plan = load_sweep(tmp / "sweep.yaml")
        one = measure(1, plan, tmp)
        two = measure(2, plan, tmp)
    print(json.dumps({"one": one, "two": two, "speedup": round(one["wall_s"] / two["wall_s"], 2)}))
    print(f"cpus: {os.cpu_count()}")


if __name__ == "__main__":
    main()
