"""Follow a run served by ``netsim serve`` — copy this and change what you print.

    netsim serve timetables/tiny.yaml --paused        # in one terminal
    python examples/subscribe.py                      # in another (resumes the run)

Connects in client mode to the service (or a router) on loopback, asks for the state,
subscribes to the trains and the status, resumes a paused run, and prints each step.
Payloads are JSON with the unit in every field name (docs/service.md).
"""

from __future__ import annotations

import contextlib
import json
import sys
import threading

import zenoh

ENDPOINT = sys.argv[1] if len(sys.argv) > 1 else "tcp/127.0.0.1:7447"
RUN = sys.argv[2] if len(sys.argv) > 2 else "tiny"


def main() -> None:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([ENDPOINT]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    ended = threading.Event()

    def on_trains(sample: zenoh.Sample) -> None:
        m = json.loads(sample.payload.to_bytes())
        for k, tid in enumerate(m["train_id"]):
            print(
                f"{m['time_s']:8.0f} s  {tid:<8} {m['chainage_m'][k]:8.0f} m "
                f"{m['speed_m_per_s'][k] * 3.6:6.1f} km/h {m['pantograph_voltage_v'][k]:6.0f} V"
            )

    def on_status(sample: zenoh.Sample) -> None:
        if json.loads(sample.payload.to_bytes())["state"] not in ("running", "paused"):
            ended.set()

    with zenoh.open(conf) as session:  # closing the session lets the process exit
        session.declare_subscriber(f"netsim/{RUN}/trains", on_trains)
        session.declare_subscriber(f"netsim/{RUN}/status", on_status)
        for reply in session.get(f"netsim/{RUN}/state", timeout=5.0):
            if reply.ok is not None:
                state = json.loads(reply.ok.payload.to_bytes())
                print("now:", state["time"], state["status"]["state"])
        for reply in session.get(
            f"netsim/{RUN}/control", payload=json.dumps({"command": "resume"}), timeout=5.0
        ):
            print("resume:", (reply.ok or reply.err).payload.to_bytes().decode())
        with contextlib.suppress(KeyboardInterrupt):
            ended.wait()


if __name__ == "__main__":
    main()
