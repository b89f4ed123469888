"""``netsim validate FILE...``: check scenario files, report every problem."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from netsim.cli.options import add_include_option
from netsim.errors import InputError, Problem


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "validate",
        help="check scenario files and report every problem (exit 2 if any error; warnings "
        "are printed and leave the exit status 0)",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario YAML files")
    p.add_argument("-q", "--quiet", action="store_true", help="print only problems")
    add_include_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from netsim.scenario import load_scenario, summary

    failed = False
    for name in args.files:
        warnings: list[Problem] = []
        try:
            scenario = load_scenario(name, warnings=warnings, allow_outside=args.allow_outside)
        except InputError as exc:
            failed = True
            print(exc, file=sys.stderr)
            continue
        for warning in warnings:  # the scenario runs: warnings do not change the exit status
            print(warning, file=sys.stderr)
        if not args.quiet:
            more = f"; {len(warnings)} warning(s)" if warnings else ""
            print(f"{name}: valid ({summary(scenario)}{more})")
    return 2 if failed else 0
