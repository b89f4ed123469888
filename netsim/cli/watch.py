"""``netsim watch [--connect ENDPOINT] [--config ZENOH.json5] [RUN]``: a live terminal
view of a served run (client mode): its status, the trains, the substations and the
energy so far."""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from pathlib import Path
from typing import Any

_DEFAULT = "tcp/127.0.0.1:7447"
_ENDED = {"finished", "interrupted", "stopped", "deadlock", "failed"}


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "watch", help="live terminal view of a run served by netsim serve (Zenoh client)"
    )
    p.add_argument("run", nargs="?", default="*", metavar="RUN", help="run id (default: any)")
    p.add_argument(
        "--connect",
        default=_DEFAULT,
        metavar="ENDPOINT",
        help=f"the service or a router (default {_DEFAULT})",
    )
    p.add_argument(
        "--config",
        type=Path,
        metavar="ZENOH.json5",
        help="a Zenoh configuration to start from (e.g. a login for a service with access "
        "control, TLS); mode, endpoint and scouting are set over it",
    )
    p.add_argument("--interval", type=float, default=0.5, metavar="S", help="redraw every S s")
    p.add_argument("--once", action="store_true", help="print one view and exit")
    p.set_defaults(func=watch)  # fmt: skip


def render(latest: dict[str, dict[str, Any]]) -> str:
    """The view of the latest messages by key suffix (status, trains, substations, energy)."""
    st, tr = latest.get("status", {}), latest.get("trains", {})
    lines = [
        f"run {st.get('run', '?')}  {st.get('time', '--:--:--')}  {st.get('state', 'waiting')}"
        f"  x{(st.get('measured_realtime_factor') or 0):.1f} real time"
    ]
    lines.append(f"{'train':<10}{'track':>6}{'km':>9}{'km/h':>8}{'kW':>9}{'V':>8}")
    for k, tid in enumerate(tr.get("train_id", [])):
        lines.append(
            f"{tid:<10}{tr['track'][k]:>6}{tr['chainage_m'][k] / 1000:>9.3f}"
            f"{tr['speed_m_per_s'][k] * 3.6:>8.1f}{tr['pantograph_power_w'][k] / 1000:>9.0f}"
            f"{tr['pantograph_voltage_v'][k]:>8.0f}"
        )
    subs = latest.get("substations", {})
    for k, sid in enumerate(subs.get("substation_id", [])):
        v = subs["voltage_v"][k]
        vtext = "out" if v is None else f"{v:.0f} V"
        lines.append(f"  {sid:<12}{vtext:>9}{subs['power_w'][k] / 1000:>9.0f} kW")
    en = latest.get("energy")
    if en:
        lines.append(
            f"energy: substations {en['substations_delivered_kwh']:.1f} kWh, traction "
            f"{en['traction_at_pantographs_kwh']:.1f} kWh, losses {en['line_losses_kwh']:.1f} kWh"
        )
    return "\n".join(lines)


def watch(args: argparse.Namespace) -> int:
    import zenoh

    from netsim.service.zenoh_bus import client_config

    latest: dict[str, dict[str, Any]] = {}
    lock = threading.Lock()

    def on_sample(sample: zenoh.Sample) -> None:
        name = str(sample.key_expr).split("/", 2)[2]
        with lock:
            latest[name] = json.loads(sample.payload.to_bytes())

    conf = client_config(args.connect, timeout_ms=-1, config_file=args.config)  # or exit 2
    try:
        session = zenoh.open(conf)
    except zenoh.ZError as exc:
        print(f"netsim watch: cannot connect to {args.connect}: {exc}", file=sys.stderr)
        return 2
    try:
        subs = [session.declare_subscriber(f"netsim/{args.run}/{k}", on_sample)
                for k in ("status", "trains", "substations", "energy")]  # fmt: skip
        for reply in session.get(f"netsim/{args.run}/state", timeout=2.0):
            if reply.ok is not None:  # the line now, until the next step is published
                state = json.loads(reply.ok.payload.to_bytes())
                with lock:
                    latest.setdefault("status", state["status"])
                    for name in ("trains", "substations", "energy"):
                        if state.get(name):
                            latest.setdefault(name, state[name])
        while True:
            time.sleep(args.interval)
            with lock:
                view = render(latest)
            if not args.once:
                print("\x1b[2J\x1b[H", end="")
            print(view, flush=True)
            if args.once or latest.get("status", {}).get("state") in _ENDED:
                break
        for s in subs:
            s.undeclare()  # type: ignore[no-untyped-call]
    except KeyboardInterrupt:
        pass
    finally:
        session.close()  # type: ignore[no-untyped-call]
    return 0
