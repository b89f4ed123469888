"""``netsim brake CASE [--json] [--plot FILE.png]``: braking distance and time of a train.

CASE is a YAML braking case (docs/braking.md). Prints a table like Table 2 of Abdullaev,
Huseynov, Elyazov & Abdullaev (2024), or JSON with ``--json``; ``--plot`` draws braking
distance and time against initial speed for the case's rotating-mass factor and any extra
ones. Bad cases exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from netsim.errors import InputError, Problem

if TYPE_CHECKING:
    from netsim.traffic.braking import BrakingCase

__all__ = ["register", "run"]


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "brake",
        help="braking distance and time of a train (interval method of Abdullaev et al. 2024, "
        "or a simulation)",
        description=(
            "Braking distance and time of a train from a YAML case (docs/braking.md): "
            "the interval method of Abdullaev, Huseynov, Elyazov & Abdullaev (2024, EUREKA: "
            "Physics and Engineering) or a time-stepped simulation. Prints a table laid out "
            "like the paper's Table 2, or JSON with --json; --plot draws braking distance and "
            "time against initial speed. Bad cases exit with status 2."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("case", metavar="CASE", help="braking case YAML file")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="draw distance and time vs initial speed")
    p.add_argument(
        "--rotating-mass-factor",
        type=float,
        action="append",
        default=[],
        metavar="1+γ",
        help="extra rotating-mass factor for --plot (repeatable)",
    )
    p.add_argument(
        "--compare",
        action="store_true",
        help="run both methods and print them side by side (with --json: both results)",
    )
    p.add_argument(
        "--method",
        choices=["interval", "simulation"],
        help="override the case's method",
    )
    p.set_defaults(func=run)


def _plot_factors(case_factor: float, extra: list[float], cli: list[float]) -> tuple[float, ...]:
    bad = [f for f in cli if not 1.0 <= f <= 3.0]
    if bad:
        raise InputError.single(
            None, "--rotating-mass-factor", f"must be between 1 and 3 (1+γ), got {bad[0]:g}"
        )
    return tuple(dict.fromkeys([case_factor, *extra, *cli]))


def _check_plot_path(name: str) -> Path:
    path = Path(name)
    if path.suffix.lower() != ".png":
        raise InputError([Problem(None, "--plot", f"expected a .png file name, got '{name}'")])
    if not path.parent.is_dir():
        raise InputError([Problem(None, "--plot", f"directory '{path.parent}' does not exist")])
    return path


def _print_comparison(case: BrakingCase, *, as_json: bool) -> None:
    from netsim.traffic.braking import solve
    from netsim.traffic.braking.report import (
        format_comparison,
        format_comparison_json,
    )

    interval = solve(case.model_copy(update={"method": "interval"}))
    simulated = solve(case.model_copy(update={"method": "simulation"}))
    fmt = format_comparison_json if as_json else format_comparison
    print(fmt(case, interval, simulated))


def run(args: argparse.Namespace) -> int:
    from netsim.traffic.braking import format_json, format_table, load_case, solve

    case = load_case(args.case)
    if args.method:
        case = case.model_copy(update={"method": args.method})
    plot_path = _check_plot_path(args.plot) if args.plot else None
    factors = _plot_factors(
        case.rotating_mass_factor, case.plot.rotating_mass_factors, args.rotating_mass_factor
    )
    if args.compare:
        _print_comparison(case, as_json=args.json)
    else:
        result = solve(case)
        print(format_json(case, result) if args.json else format_table(case, result))
    if plot_path is not None:
        from netsim.traffic.braking.plot import plot_sweep
        from netsim.traffic.braking.sweep import sweep_initial_speed

        title = f"{case.name or args.case} ({case.method} method)"
        sweep = sweep_initial_speed(case, factors)
        plot_sweep(sweep, plot_path, title=title, with_preparation=case.include_preparation)
        print(f"wrote {plot_path}", file=sys.stderr)
    return 0
