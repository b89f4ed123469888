"""``netsim power solve SNAPSHOT [--json]``: static DC load flow of one instant."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from netsim.cli.options import add_include_option
from netsim.errors import Problem


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser("power", help="DC traction power tools")
    psub = p.add_subparsers(dest="power_command", metavar="POWER_COMMAND")
    s = psub.add_parser(
        "solve", help="solve one snapshot (static load flow, e.g. a worst-case check)"
    )
    s.add_argument("snapshot", metavar="SNAPSHOT", help="snapshot YAML or JSON file")
    s.add_argument("--json", action="store_true", help="print the result as JSON")
    s.add_argument(
        "--method",
        choices=("auto", "sparse", "fast"),
        default="auto",
        help="numeric path: auto (default: impedance-matrix fast path up to 3000 nodes, with "
        "the sparse path as fallback), sparse (full nodal system only) or fast",
    )
    add_include_option(s)
    s.set_defaults(func=run)

    def usage(_: argparse.Namespace) -> int:
        p.print_help()
        return 2

    p.set_defaults(func=usage)


def run(args: argparse.Namespace) -> int:
    from netsim.power.report import format_table
    from netsim.power.snapshot import load_snapshot, result_dict, solve_snapshot

    warnings: list[Problem] = []
    snap = load_snapshot(args.snapshot, warnings=warnings, allow_outside=args.allow_outside)
    for warning in warnings:
        print(warning, file=sys.stderr)
    solver, res = solve_snapshot(snap, method=args.method)
    out = result_dict(snap, solver, res)
    if args.json:
        print(json.dumps(out, indent=2, allow_nan=False))  # a NaN here is a bug: fail loudly
    else:
        print(format_table(out))
    return 0 if out["converged"] else 1
