"""``netsim sweep SWEEP``: many runs of one scenario (or braking case) on Dask.

SWEEP is a YAML sweep file (docs/sweeps.md). Every run is validated before the first one
starts (bad files exit 2); a run that fails is reported and the others go on (exit 1 if
any failed); ``--resume`` keeps the runs already finished in ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from netsim.cli.options import add_include_option
from netsim.errors import InputError

__all__ = ["register", "run"]


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "sweep", help="batch runs and parameter sweeps on Dask (local cluster or a scheduler)"
    )
    p.add_argument("sweep", metavar="SWEEP", help="sweep YAML file")
    p.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (tcp://HOST:8786)"
    )
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default 2)")
    p.add_argument("--out", type=Path, metavar="DIR", help="results (default out/<sweep name>)")
    p.add_argument("--resume", action="store_true", help="skip the runs already done in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_include_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from netsim.service.batch import run_sweep
    from netsim.service.sweep_plan import load_sweep

    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError.single(None, "--workers", f"must be 1..256, got {args.workers}")
    if args.workers is not None and args.scheduler is not None:
        raise InputError.single(None, "--workers", "the workers are the scheduler's (--scheduler)")
    plan = load_sweep(args.sweep, allow_outside=args.allow_outside)
    out = args.out if args.out is not None else Path("out") / plan.sweep.name
    where = args.scheduler or f"a local cluster of {args.workers or 2} worker processes"
    print(f"{plan.sweep.name}: {len(plan.tasks)} run(s) on {where}", file=sys.stderr)
    result = run_sweep(
        plan,
        out,
        scheduler=args.scheduler,
        workers=args.workers,
        resume=args.resume,
        report=lambda line: print(line, file=sys.stderr),
        progress=not args.quiet,
    )
    ok = len(result.rows) - len(result.failed)
    print(
        f"{ok} of {len(result.rows)} run(s) ok, {len(result.failed)} failed, "
        f"{len(result.executed)} run now, in {result.wall_time_s:.1f} s"
    )
    print(f"results: {result.parquet}, {result.csv}")
    return 1 if result.failed else 0
