"""What a Rerun recording (``netsim run --rrd``) costs: the same run with and without it.

    python benchmarks/bench_recording.py                 # direttissima day + metro window
    python benchmarks/bench_recording.py --quick         # 07:00-08:00 of both
    python benchmarks/bench_recording.py --case NAME     # one case, prints its JSON

Every run is its own process (libsumo holds one simulation per process); the parent runs
the cases one after the other and prints them side by side. Cases:

* ``direttissima``      the day, with Parquet results (as ``netsim run`` writes them)
* ``direttissima-rrd``  the same plus ``--rrd``
* ``metro``, ``metro-rrd``  metro-750v.yaml, 07:00-09:00 (the morning peak)

Reported: the stepping's wall time (``RunResult.wall_time_s``, setup excluded), the
process CPU time (the recorder's encoding threads included), the time spent inside the
recording sink's own calls, and the file's size.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SCENARIOS = {
    "direttissima": (ROOT / "timetables" / "direttissima.yaml", None),
    "metro": (ROOT / "timetables" / "metro-750v.yaml", (7 * 3600.0, 9 * 3600.0)),
}
QUICK = (7 * 3600.0, 8 * 3600.0)


def _timed(obj: Any, name: str, total: list[float]) -> None:
    fn = getattr(obj, name)

    def wrapper(*a: Any, **k: Any) -> Any:
        t = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            total[0] += time.perf_counter() - t

    setattr(obj, name, wrapper)


def run_case(case: str, quick: bool) -> dict[str, Any]:
    from netsim.engine.run import RunOptions, recording_sink, run_scenario

    name, rrd = case.removesuffix("-rrd"), case.endswith("-rrd")
    path, window = SCENARIOS[name]
    if quick:
        window = QUICK
    with tempfile.TemporaryDirectory(prefix="bench-rec-") as tmp:
        out = Path(tmp)
        sinks = []
        inside = [0.0]
        if rrd:
            sink = recording_sink(out / "run.rrd")
            for method in ("start", "step", "finish"):
                _timed(sink, method, inside)
            sinks.append(sink)
        start, end = window if window else (None, None)
        options = RunOptions(start_s=start, end_s=end, out_dir=out / "results")
        cpu0 = time.process_time()
        t0 = time.perf_counter()
        result = run_scenario(path, options, sinks=sinks)
        total = time.perf_counter() - t0
        cpu = time.process_time() - cpu0
        size = (out / "run.rrd").stat().st_size if rrd else 0
    return {
        "case": case,
        "status": result.outcome.status,
        "steps": result.engine.steps,
        "stepping_s": round(result.wall_time_s, 2),
        "total_s": round(total, 2),
        "cpu_s": round(cpu, 2),
        "recorder_calls_s": round(inside[0], 2),
        "rrd_mb": round(size / 1e6, 1),
        "max_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0),
        "loadavg": [round(x, 2) for x in os.getloadavg()],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", help="run one case in this process and print its JSON")
    ap.add_argument("--quick", action="store_true", help="07:00-08:00 instead of the day")
    ap.add_argument("--only", choices=sorted(SCENARIOS), help="one scenario's pair of cases")
    args = ap.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case, args.quick)))
        return
    names = [args.only] if args.only else list(SCENARIOS)
    rows = []
    for name in names:
        for case in (name, f"{name}-rrd"):
            cmd = [sys.executable, __file__, "--case", case] + (["--quick"] if args.quick else [])
            proc = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT)
            row = json.loads(proc.stdout.strip().splitlines()[-1])
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
    print(
        f"{'case':18} {'steps':>7} {'stepping s':>11} {'cpu s':>8} {'recorder s':>11} {'rrd MB':>7}"
    )
    for r in rows:
        print(
            f"{r['case']:18} {r['steps']:7d} {r['stepping_s']:11.1f} {r['cpu_s']:8.1f} "
            f"{r['recorder_calls_s']:11.2f} {r['rrd_mb']:7.1f}"
        )
    by = {r["case"]: r for r in rows}
    for name in names:
        a, b = by[name], by[f"{name}-rrd"]
        extra = b["stepping_s"] / a["stepping_s"] - 1.0
        print(
            f"{name}: recording adds {100 * extra:+.1f} % to the stepping "
            f"(sink's own calls {100 * b['recorder_calls_s'] / a['stepping_s']:.1f} %), "
            f"file {b['rrd_mb']:.1f} MB"
        )


if __name__ == "__main__":
    main()
