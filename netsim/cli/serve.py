"""``netsim serve SCENARIO``: run a scenario as ``netsim run`` does (the same results),
and serve the line live over Zenoh while it runs: published state, queries, what-if
control (docs/service.md)."""

from __future__ import annotations

import argparse
import json
import re
import signal
import sys
import time
from pathlib import Path
from types import FrameType
from typing import Any

from netsim.cli.run import add_run_arguments, load_run_scenario, run_options
from netsim.errors import InputError

_DEFAULT = "tcp/127.0.0.1:7447"


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "serve", help="run a scenario and serve the line live over Zenoh (state, queries, control)"
    )
    add_run_arguments(p)
    p.add_argument(
        "--realtime",
        type=float,
        default=0.0,
        metavar="FACTOR",
        help="pace at FACTOR x real time (default 0: as fast as it can)",
    )
    p.add_argument(
        "--every",
        type=int,
        default=1,
        metavar="N",
        help="publish every N-th step (default 1: every step)",
    )
    p.add_argument(
        "--config",
        type=Path,
        metavar="FILE",
        help="Zenoh configuration file (json5); default: a loopback-only peer",
    )
    p.add_argument(
        "--listen",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help=f"listen on ENDPOINT (repeatable; default {_DEFAULT})",
    )
    p.add_argument(
        "--connect",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help="connect to a Zenoh router or peer at ENDPOINT (repeatable)",
    )
    p.add_argument("--run-id", metavar="ID", help="the run's key chunk (default: scenario name)")
    p.add_argument(
        "--paused",
        action="store_true",
        help="start paused: the run begins on a resume control message",
    )
    p.add_argument(
        "--linger",
        type=float,
        default=0.0,
        metavar="S",
        help="keep answering queries (summary, state) S seconds after the end",
    )
    p.set_defaults(func=serve)  # fmt: skip


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt  # the engine ends the run as on Ctrl-C, results written


def _check(args: argparse.Namespace, default_id: str) -> str:
    from netsim.service.control import MAX_REALTIME
    from netsim.service.payload import check_run_id

    file = args.scenario
    if not 0.0 <= args.realtime <= MAX_REALTIME:
        raise InputError.single(file, "--realtime", f"expected 0..{MAX_REALTIME:g}")
    if args.every < 1:
        raise InputError.single(file, "--every", f"expected a step count >= 1, not {args.every}")
    if args.linger < 0:
        raise InputError.single(file, "--linger", f"expected seconds >= 0, not {args.linger}")
    if args.config is not None and not args.config.is_file():
        raise InputError.single(str(args.config), "--config", "no such file")
    run_id = args.run_id or re.sub(r"[^A-Za-z0-9_.-]", "-", default_id) or "run"
    try:
        return check_run_id(run_id)
    except ValueError as exc:
        raise InputError.single(file, "--run-id", str(exc)) from None


def serve(args: argparse.Namespace) -> int:
    from netsim.engine.interrupts import Deferred
    from netsim.engine.report import format_summary, progress_bar
    from netsim.engine.run import run_scenario
    from netsim.service.service import ServeOptions, Service
    from netsim.service.zenoh_bus import SessionOptions, session_config

    scenario = load_run_scenario(args)
    options = run_options(args, scenario)
    run_id = _check(args, scenario.name)
    session = SessionOptions(args.config, tuple(args.listen), tuple(args.connect))
    session_config(session)  # a --config that does not load: exit 2 here, before anything starts
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    service = Service.in_line_process(
        session,
        ServeOptions(
            run_id,
            every=args.every,
            realtime=args.realtime,
            paused=args.paused,
            out_dir=options.out_dir,
        ),
    )
    bar = None if args.quiet else progress_bar(scenario, options)
    try:
        print(f"netsim serve: run {run_id!r} on netsim/{run_id}/** "
              f"({', '.join(args.connect or args.listen or [_DEFAULT])})",
              file=sys.stderr, flush=True)  # fmt: skip
        try:
            result = run_scenario(
                scenario, options, progress=bar, source=args.scenario, attach=service.attach
            )
        finally:
            if bar is not None:
                bar.close()
        late = Deferred()
        with late.holding():  # a signal now waits until the summary is written
            service.finish(result.engine, result.outcome, result.summary)
            out = options.out_dir
            assert out is not None
            text = json.dumps(result.summary, indent=2, allow_nan=False) + "\n"
            (out / "summary.json").write_text(text)
        if late.pending is not None and result.late_signal is None:
            result.late_signal = late.signal_name
        print(format_summary(result.summary))
        print(f"results: {out}/summary.json, {out}/control.jsonl, {out}/trains.parquet, ...")
        _linger(args.linger)
    finally:
        service.close()
        signal.signal(signal.SIGTERM, previous)
    status = result.outcome.status
    if status == "interrupted":
        print(f"netsim serve: {result.outcome.message}; results up to then written",
              file=sys.stderr)  # fmt: skip
        return 130
    if result.late_signal is not None:
        print(f"netsim serve: {result.late_signal} while the results were written: they are "
              "complete", file=sys.stderr)  # fmt: skip
        return 130
    if status not in ("finished", "stopped"):
        print(f"netsim serve: {status}: {result.outcome.message}", file=sys.stderr)
        return 1
    return 0


def _linger(seconds: float) -> None:
    end = time.monotonic() + seconds
    try:
        while time.monotonic() < end:
            time.sleep(min(0.05, max(end - time.monotonic(), 0.0)))
    except KeyboardInterrupt:
        pass
