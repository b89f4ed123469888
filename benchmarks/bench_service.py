"""Cost of serving a run live over Zenoh (docs/performance.md, "Live service").

    python benchmarks/bench_service.py                 # metro-750v 08:00-08:10, 2 rounds
    python benchmarks/bench_service.py --rounds 3 --from 07:30 --until 07:45

Side by side, in alternating processes (libsumo holds one simulation per process):

* ``plain``   ``netsim run``'s path: the run with its Parquet results, no service
* ``served``  the same run with the service attached, publishing every step (BLOCK) on a
              loopback peer, a separate client process subscribed to the trains
* ``queried`` as ``served``, and the client also queries ``state`` and ``voltage`` back
              to back while the run goes at full speed: the query round-trip times are
              that client's (its load is on the same 2 cores as the run)

The stepping time is the engine's run (setup excluded); the ratio served / plain is
per round, both measured under the same load.
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
METRO = ROOT / "timetables" / "metro-750v.yaml"


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def run_case(case: str, start: str, until: str) -> dict[str, Any]:
    from netsim.engine.run import RunOptions, run_scenario
    from netsim.scenario import parse_time

    with tempfile.TemporaryDirectory() as tmp:
        opts = RunOptions(start_s=parse_time(start), end_s=parse_time(until), out_dir=Path(tmp))
        if case == "plain":
            res = run_scenario(METRO, opts)
            return {"case": case, "run_s": res.wall_time_s, "steps": res.engine.steps}
        from netsim.service.service import ServeOptions, Service
        from netsim.service.zenoh_bus import SessionOptions, ZenohBus

        endpoint = f"tcp/127.0.0.1:{_port()}"
        bus = ZenohBus.open(SessionOptions(listen=(endpoint,)))
        service = Service(bus, ServeOptions("bench", every=1))
        out = Path(tmp) / "client.json"
        cmd = [sys.executable, __file__, "--case", "client", "--endpoint", endpoint,
               "--result", str(out)]  # fmt: skip
        if case == "served":
            cmd.append("--no-queries")
        client = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
        assert client.stdout is not None
        assert client.stdout.readline().strip() == "ready"
        client.stdout.close()
        try:
            res = run_scenario(METRO, opts, attach=service.attach)
            service.finish(res.engine, res.outcome, res.summary)
            client.wait(timeout=60)
        finally:
            service.close()
        got = json.loads(out.read_text())
        pub = service.publisher.published if service.publisher else 0
        return {"case": case, "run_s": res.wall_time_s, "steps": res.engine.steps,
                "published": pub, **got}  # fmt: skip


def client(endpoint: str, result: Path, *, queries: bool) -> None:
    """Subscribe to the trains, query state and voltage in a loop until the run ends."""
    import threading

    import zenoh

    from netsim.service.zenoh_bus import client_config

    received = [0]
    ended = threading.Event()

    def on_trains(sample: zenoh.Sample) -> None:
        received[0] += 1

    def on_status(sample: zenoh.Sample) -> None:
        if json.loads(sample.payload.to_bytes())["state"] not in ("running", "paused"):
            ended.set()

    lat: list[float] = []
    errors = 0
    with zenoh.open(client_config(endpoint)) as s:
        subs = [s.declare_subscriber("netsim/bench/trains", on_trains),
                s.declare_subscriber("netsim/bench/status", on_status)]  # fmt: skip
        print("ready", flush=True)
        selectors = ["netsim/bench/state", "netsim/bench/voltage?track=1;chainage_m=5000"]
        i = 0
        while not queries and not ended.wait(0.1):
            pass
        while not ended.is_set():
            t0 = time.perf_counter()
            replies = list(s.get(selectors[i % 2], timeout=5.0))
            dt = time.perf_counter() - t0
            i += 1
            if replies and replies[0].ok is not None:
                lat.append(dt)
            elif replies:
                errors += 1  # before the first step: "no step yet"
                time.sleep(0.01)
            else:
                time.sleep(0.01)  # the queryables are not declared yet
        for sub in subs:
            sub.undeclare()
    q = sorted(lat)
    result.write_text(json.dumps({
        "received": received[0], "queries": len(q), "query_errors": errors,
        "p50_ms": 1e3 * q[len(q) // 2] if q else None,
        "p99_ms": 1e3 * q[min(len(q) - 1, int(0.99 * len(q)))] if q else None,
        "max_ms": 1e3 * q[-1] if q else None,
    }))  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=("plain", "served", "queried", "client"))
    ap.add_argument("--no-queries", action="store_true")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--from", dest="start", default="08:00")
    ap.add_argument("--until", default="08:10")
    ap.add_argument("--endpoint")
    ap.add_argument("--result", type=Path)
    a = ap.parse_args()
    if a.case == "client":
        client(a.endpoint, a.result, queries=not a.no_queries)
        return
    if a.case:
        print(json.dumps(run_case(a.case, a.start, a.until)))
        return
    rows: list[dict[str, Any]] = []
    for r in range(a.rounds):
        for case in ("plain", "served", "queried"):
            cmd = [sys.executable, __file__, "--case", case, "--from", a.start, "--until", a.until]
            line = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            row = json.loads(line.strip().splitlines()[-1])
            row["round"] = r
            rows.append(row)
            print(json.dumps(row), flush=True)
    print(f"\nmetro-750v {a.start}-{a.until}, publishing every step, a client querying:")
    ratios, rq = [], []
    for r in range(a.rounds):
        p, s, q = (x for x in rows if x["round"] == r)
        ratios.append(s["run_s"] / p["run_s"])
        rq.append(q["run_s"] / p["run_s"])
        print(
            f"  round {r}: plain {p['run_s']:.2f} s, published {s['run_s']:.2f} s "
            f"({s['received']} of {s['published']} messages received): ratio {ratios[-1]:.3f};"
            f" queried {q['run_s']:.2f} s (ratio {rq[-1]:.3f}), {q['queries']} queries "
            f"p50 {q['p50_ms']:.2f} ms p99 {q['p99_ms']:.2f} ms max {q['max_ms']:.1f} ms"
        )
    print(f"  median ratio published/plain {statistics.median(ratios):.3f}, "
          f"queried/plain {statistics.median(rq):.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
