"""``netsim run SCENARIO``: the main job — SUMO traffic, train physics and the DC power
network coupled every step; a summary table, ``summary.json`` and Parquet results."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from netsim.cli.options import add_include_option
from netsim.errors import InputError, Problem

if TYPE_CHECKING:
    from netsim.engine.run import RunOptions
    from netsim.scenario import Scenario


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "run", help="run a scenario: SUMO traffic + train physics + DC power network"
    )
    add_run_arguments(p)
    p.set_defaults(func=run)


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """The scenario and the options ``netsim run`` and ``netsim serve`` share."""
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file")
    p.add_argument("--from", dest="start", metavar="HH:MM", help="start (default: scenario)")
    p.add_argument("--until", dest="end", metavar="HH:MM", help="end (default: scenario)")
    p.add_argument("--step", type=float, metavar="S", help="step length, s (default: scenario)")
    p.add_argument(
        "--out", type=Path, metavar="DIR", help="results folder (default: out/<scenario name>)"
    )
    p.add_argument(
        "--no-power",
        action="store_true",
        help="ideal supply at nominal voltage (the baseline to compare against)",
    )
    p.add_argument(
        "--rrd", type=Path, metavar="FILE", help="also record the run for the Rerun viewer"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_include_option(p)


def _time(value: str | None, flag: str, file: str) -> float | None:
    from netsim.scenario import parse_time

    if value is None:
        return None
    try:
        return parse_time(value)
    except ValueError as exc:
        raise InputError.single(file, flag, str(exc)) from None


def _rrd(path: Path | None, file: str) -> Path | None:
    """The recording's path, its folder made; an error before the run if it cannot be."""
    if path is None:
        return None
    if path.suffix != ".rrd":
        raise InputError.single(file, "--rrd", f"a recording is a .rrd file, not '{path}'")
    if path.is_dir():
        raise InputError.single(file, "--rrd", f"'{path}' is a folder")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError.single(
            file, "--rrd", f"cannot make the folder '{path.parent}': {exc.strerror}"
        ) from None
    return path


def load_run_scenario(args: argparse.Namespace) -> Scenario:
    """The scenario of ``netsim run``/``serve``; its warnings printed (they do not stop it)."""
    from netsim.scenario import load_scenario

    warnings: list[Problem] = []
    scenario = load_scenario(args.scenario, warnings=warnings, allow_outside=args.allow_outside)
    for warning in warnings:
        print(warning, file=sys.stderr)
    return scenario


def run_options(args: argparse.Namespace, scenario: Scenario) -> RunOptions:
    """``RunOptions`` from the shared arguments (``InputError`` naming a bad option)."""
    from netsim.engine.run import RunOptions

    if args.step is not None and not 0.0 < args.step <= 10.0:
        raise InputError.single(args.scenario, "--step", f"must be in (0, 10] s, not {args.step}")
    out = args.out if args.out is not None else Path("out") / scenario.name
    start = _time(args.start, "--from", args.scenario)
    end = _time(args.end, "--until", args.scenario)
    t0 = scenario.simulation.start if start is None else start
    t1 = scenario.simulation.end if end is None else end
    if not t1 > t0:
        flag = "--until" if end is not None else "--from"
        raise InputError.single(
            args.scenario, flag, f"the run must end after it starts ({args.start}..{args.end})"
        )
    return RunOptions(
        start_s=start,
        end_s=end,
        step_s=args.step,
        power=not args.no_power,
        out_dir=out,
        rrd=_rrd(args.rrd, args.scenario),
    )


def run(args: argparse.Namespace) -> int:
    from netsim.engine.report import format_summary, progress_bar
    from netsim.engine.run import run_scenario

    scenario = load_run_scenario(args)
    options = run_options(args, scenario)
    out = options.out_dir
    bar = None if args.quiet else progress_bar(scenario, options)
    try:
        result = run_scenario(scenario, options, progress=bar, source=args.scenario)
    finally:
        if bar is not None:
            bar.close()
    print(format_summary(result.summary))
    print(f"results: {out}/summary.json, {out}/trains.parquet, ...")
    if options.rrd is not None:
        print(f"recording: {options.rrd} (netsim view {options.rrd})")
    status = result.outcome.status
    if status == "interrupted":
        print(f"netsim run: {result.outcome.message}; results up to then written", file=sys.stderr)
        return 130
    if result.late_signal is not None:
        print(f"netsim run: {result.late_signal} while the results were written: they are "
              "complete", file=sys.stderr)  # fmt: skip
        return 130
    if status != "finished":
        print(f"netsim run: {status}: {result.outcome.message}", file=sys.stderr)
        return 1
    return 0
