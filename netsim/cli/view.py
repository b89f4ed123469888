"""``netsim view FILE``: the Rerun viewer on a recording, with its default layout.

``--web`` serves the web viewer instead of opening a window; ``--screenshot PNG``
renders the layout headless at ``--at`` (a clock time of the run) and lists what each
view reported. The viewer always binds 127.0.0.1."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from netsim.errors import InputError


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "view", help="open a recording (netsim run --rrd) in the Rerun viewer"
    )
    p.add_argument("recording", metavar="FILE", type=Path, help=".rrd file")
    p.add_argument("--web", action="store_true", help="serve the web viewer on 127.0.0.1")
    p.add_argument("--port", type=int, metavar="N", help="the viewer's port (default 9876)")
    p.add_argument(
        "--web-port",
        type=int,
        metavar="N",
        help="with --web: the port of the web viewer's HTTP page (default 9090; 0: any free)",
    )
    p.add_argument(
        "--screenshot", type=Path, metavar="PNG", help="render headless into PNG and quit"
    )
    p.add_argument(
        "--at", metavar="HH:MM[:SS]", help="with --screenshot: the time shown (default: end)"
    )
    p.set_defaults(func=run)


def _check(path: Path) -> None:
    from netsim.service.viewer import is_recording

    if not path.is_file():
        raise InputError.single(str(path), "", "file not found")
    try:
        ok = is_recording(path)
    except OSError as exc:
        raise InputError.single(str(path), "", f"cannot read: {exc.strerror}") from None
    if not ok:
        raise InputError.single(str(path), "", "not a Rerun recording (.rrd)")


def _at(path: Path, at: str | None) -> float | None:
    """``--at`` as seconds on the recording's ``sim_time`` timeline."""
    from netsim.scenario import parse_time
    from netsim.service.viewer import recording_info

    if at is None:
        return None
    try:
        clock = parse_time(at)
    except ValueError as exc:
        raise InputError.single(str(path), "--at", str(exc)) from None
    info = recording_info(path)
    if "scenario_start_s" not in info:
        raise InputError.single(str(path), "--at", "the recording does not say when it starts")
    return clock - float(info["scenario_start_s"])


def run(args: argparse.Namespace) -> int:
    from netsim.service.viewer import open_viewer, render

    path: Path = args.recording
    _check(path)
    if args.screenshot is None:
        if args.at is not None:
            raise InputError.single(str(path), "--at", "needs --screenshot")
        if args.web_port is not None and not args.web:
            raise InputError.single(str(path), "--web-port", "needs --web")
        return open_viewer(path, web=args.web, port=args.port, web_port=args.web_port)
    reports = render(path, args.screenshot, at_s=_at(path, args.at))
    bad = 0
    for view in reports:
        for severity, summary in view.reports:
            bad += severity == "error"
            print(f"{view.name}: {severity}: {summary}", file=sys.stderr)
    print(f"screenshot: {args.screenshot} ({len(reports)} views, {bad} with errors)")
    return 1 if bad else 0
