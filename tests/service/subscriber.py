"""A subscriber process for the service tests: connects as a Zenoh client, optionally
asks for the state first (a late joiner), writes every ``trains`` message it receives
as a line of JSON to OUT, and ends when the run's status says it has ended.

    python tests/service/subscriber.py ENDPOINT RUN OUT [--state-first]
"""

from __future__ import annotations

import json
import sys
import threading
from pathlib import Path

import zenoh

from netsim.service.zenoh_bus import client_config

ENDED = {"finished", "interrupted", "stopped", "deadlock", "failed"}


def main() -> int:
    endpoint, run, out = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    done = threading.Event()
    lines: list[str] = []

    def on_trains(sample: zenoh.Sample) -> None:
        lines.append(sample.payload.to_bytes().decode())

    def on_status(sample: zenoh.Sample) -> None:
        if json.loads(sample.payload.to_bytes())["state"] in ENDED:
            done.set()

    with zenoh.open(client_config(endpoint)) as s:
        subs = [
            s.declare_subscriber(f"netsim/{run}/trains", on_trains),
            s.declare_subscriber(f"netsim/{run}/status", on_status),
        ]
        if "--state-first" in sys.argv:
            for r in s.get(f"netsim/{run}/state", timeout=5.0):
                if r.ok is not None:
                    (out.parent / (out.name + ".state")).write_bytes(r.ok.payload.to_bytes())
        print("ready", flush=True)
        ok = done.wait(timeout=60.0)
        for sub in subs:
            sub.undeclare()
    out.write_text("\n".join(lines) + ("\n" if lines else ""))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
