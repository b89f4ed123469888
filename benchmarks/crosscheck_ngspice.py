"""Cross-check netsim's power solver against ngspice on random (or given) networks.

    python benchmarks/crosscheck_ngspice.py --seed 12345 --count 200
    python benchmarks/crosscheck_ngspice.py --load-scale 4 --count 100     # low-voltage regime
    python benchmarks/crosscheck_ngspice.py --current-limits --count 200   # substation limits
    python benchmarks/crosscheck_ngspice.py --storage-variety --count 200  # storage models
    python benchmarks/crosscheck_ngspice.py my_snapshot.yaml other.json    # your own networks

Every network is solved twice, by ``netsim.power.snapshot.solve_snapshot_data`` and by the
independent SPICE export (``netsim.power.spice``); the script prints the largest deviation
of every compared column with the seed where it occurred, how many cases exercised each
regime (blocking diode, curtailed regeneration, low-voltage limitation) and the timings.
Exit status 1 when any deviation exceeds the tolerance or the two disagree on whether a
network has a solution. See docs/power-crosscheck.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from netsim.errors import NetsimError, SolverError
from netsim.loading import read_document
from netsim.power.snapshot import solve_snapshot_data
from netsim.power.spice import max_deviations, random_snapshot, solve_with_ngspice

VOLT_TOL_REL = 1e-7  # of the nominal voltage
CURRENT_TOL_A = 1e-4
POWER_TOL_REL = 1e-7  # of the largest train power in the case
TOLERANCE_TEXT = {"V": f"{VOLT_TOL_REL:g} x nominal", "A": f"{CURRENT_TOL_A:g} A",
                  "W": f"{POWER_TOL_REL:g} x max |P|"}  # fmt: skip


def tolerance(column: str, data: dict[str, Any]) -> float:
    if column.endswith("voltage_v"):
        return VOLT_TOL_REL * float(data["nominal_voltage_v"])
    if column.endswith("current_a"):
        return CURRENT_TOL_A
    return POWER_TOL_REL * max((abs(float(t["power_w"])) for t in data["trains"]), default=1.0)


def regimes(res: dict[str, Any]) -> set[str]:
    out = set()
    if any(not s["conducting"] for s in res["substations"]):
        out.add("diode blocking")
    if any(t["binding"] == "max_voltage" for t in res["trains"]):
        out.add("regen curtailed")
    if any(t["limited"] for t in res["trains"]):
        out.add("low-voltage limited")
    if any(t["unfed"] for t in res["trains"]):
        out.add("unfed train")
    if any(s["binding"].endswith("current_limit") for s in res["substations"]):
        out.add("current limit")
    return out


def check(name: str, data: dict[str, Any], worst: dict[str, tuple[float, str]],
          tally: Counter[str], timing: Counter[str]) -> bool:  # fmt: skip
    """Solve one case both ways; True when they agree."""
    t0 = time.perf_counter()
    try:
        spice: dict[str, Any] | None = solve_with_ngspice(data)
    except SolverError as exc:
        spice, why = None, str(exc).splitlines()[0]
    else:
        why = ""
    if spice is None and "not modelled" in why:
        raise SolverError(why)  # a feature the export refuses: skipped, not a verdict
    t1 = time.perf_counter()
    try:
        ours = solve_snapshot_data(data, file=name)
    except NetsimError as exc:  # the solver raised instead of reporting: no solution
        ours = {"converged": False, "status": "raised", "message": str(exc).splitlines()[0]}
    timing["ngspice"] += t1 - t0
    timing["netsim"] += time.perf_counter() - t1
    if spice is None or not ours["converged"]:
        tally["no solution (both)" if spice is None and not ours["converged"] else "DISAGREE"] += 1
        if spice is None and not ours["converged"]:
            print(f"{name}: no solution in either: ngspice {why}; netsim {ours['status']}",
                  file=sys.stderr)  # fmt: skip
        elif spice is None and ours["converged"]:
            print(f"{name}: ngspice found no solution ({why}) but netsim did", file=sys.stderr)
        elif spice is not None:
            print(f"{name}: netsim {ours['status']}: {ours['message']}", file=sys.stderr)
        return spice is None and not ours["converged"]
    tally["compared"] += 1
    for r in regimes(spice):
        tally[r] += 1
    ok = True
    for column, dev in max_deviations(spice, ours).items():
        if dev >= worst.get(column, (-1.0, ""))[0]:
            worst[column] = (dev, name)
        if dev > tolerance(column, data):
            print(f"{name}: {column} differs by {dev:.3g}", file=sys.stderr)
            ok = False
    tally["agree" if ok else "DISAGREE"] += 1
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("snapshots", nargs="*", type=Path, help="snapshot files (instead of random)")
    ap.add_argument("--seed", type=int, default=0, help="first seed of the random networks")
    ap.add_argument("--count", type=int, default=100, help="number of random networks")
    ap.add_argument("--load-scale", type=float, default=1.0, help="scale of the train powers")
    ap.add_argument("--current-limits", action="store_true", help="substation current limits")
    ap.add_argument("--storage-variety", action="store_true", help="storage models and limits")
    ap.add_argument("--limitation-tables", action="store_true", help="per-train limitation tables")
    ap.add_argument(
        "--inverter-thresholds", action="store_true", help="reversible substations' inverters"
    )
    args = ap.parse_args(argv)
    cases: list[tuple[str, dict[str, Any]]]
    if args.snapshots:
        cases = [(str(p), read_document(p).data) for p in args.snapshots]
    else:
        seeds = range(args.seed, args.seed + args.count)
        opts = {"load_scale": args.load_scale, "current_limits": args.current_limits,
                "storage_variety": args.storage_variety,
                "limitation_tables": args.limitation_tables,
                "inverter_thresholds": args.inverter_thresholds}  # fmt: skip
        cases = [(f"seed {s}", random_snapshot(np.random.default_rng(s), **opts))
                 for s in seeds]  # fmt: skip
    worst: dict[str, tuple[float, str]] = {}
    tally: Counter[str] = Counter()
    timing: Counter[str] = Counter()
    failures = 0
    for name, data in cases:
        try:
            failures += not check(name, data, worst, tally, timing)
        except NetsimError as exc:  # a feature the SPICE export does not model
            print(f"{name}: skipped: {exc}", file=sys.stderr)
            tally["skipped"] += 1
    print(f"{len(cases)} networks: " + ", ".join(f"{k} {v}" for k, v in sorted(tally.items())))
    print(f"{'column':24} {'max deviation':>14}  {'tolerance':22} where")
    for column, (dev, name) in sorted(worst.items()):
        unit = column.rsplit("_", 1)[1].upper()
        print(f"{column:24} {dev:12.3e} {unit}  {TOLERANCE_TEXT[unit]:22} {name}")
    n = max(len(cases), 1)
    print(f"time per network: ngspice {1e3 * timing['ngspice'] / n:.1f} ms, "
          f"netsim {1e3 * timing['netsim'] / n:.2f} ms")  # fmt: skip
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
