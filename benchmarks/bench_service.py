"""Cost of serving a run live over Zenoh (docs/performance.md, "Live service").

    python benchmarks/bench_service.py                 # metro-750v 08:00-08:20, 2 rounds
    python benchmarks/bench_service.py --rounds 3 --from 07:30 --until 07:45

Side by side, in alternating processes (libsumo holds one simulation per process):

* ``plain``     ``netsim run``'s path: the run with its Parquet results, no service
* ``unsubscribed`` the same run with the service attached, publishing every step on a
                loopback peer that nobody subscribes to (the service's and Zenoh's own
                cost, without a subscriber's)
* ``published`` the same run with the service attached, publishing every step (BLOCK) on
                a loopback peer, a separate client process subscribed to the trains
* ``queried``   as ``published``, and the client also queries ``state`` and ``voltage``
                back to back while the run goes at full speed: the query round-trip times
                are that client's (its load is on the same 2 cores as the run)
* ``paced``     as ``queried`` at a dashboard's rate (``--rate``, 50 queries/s): the
                latency a client sees without loading the machine itself

Every served case runs once per entry of ``--switches``: ``line`` is ``netsim serve``'s
service, its Zenoh session in a line process of its own (``Service.in_line_process``,
since session 19); a number is the service on the engine's own thread in the engine's
process (``Service.on_bus``, as ``netsim serve`` ran before session 19) with that GIL
switch interval (s; ``netsim.service.line.SWITCH_INTERVAL_S`` is 0.1 ms). By default
``line,0.0001``: the two side by side.

``python benchmarks/bench_service.py --alternate 10`` runs ``plain`` and ``published``
(``--switch``, default ``line``) one after the other ten times and prints the medians and
their ratio.

``python benchmarks/bench_service.py --bare`` measures the floor instead: a bare Zenoh
queryable (a callback replying 8 kB) in an idle process, asked by a client at ``--rate``
queries a second, the same client configuration. ``--bare --sizes 100,3000,3100
--queries 30``: the replies grow through those sizes, 30 queries each, and the slow
queries are listed (the first reply above about 3 kB on a new link is slow, once).

The stepping time is the engine's run (setup excluded); the ratio served / plain is
per round, both measured under the same load.
"""

from __future__ import annotations

import argparse
import json
import os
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


#: served cases: (name, client's query rate: None none, 0 back to back, else per second)
CASES = {"unsubscribed": None, "published": None, "queried": 0.0, "paced": -1.0}
#: compared by default: the line process (``line``) and the engine's thread at the GIL
#: switch interval of 0.1 ms (s); e.g. ``--switches line,0.001,0.0001`` for more
SWITCHES = "line,0.0001"


def run_case(case: str, start: str, until: str, *, switch: str, rate: float) -> dict[str, Any]:
    from netsim.engine.run import RunOptions, run_scenario
    from netsim.scenario import parse_time

    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        opts = RunOptions(start_s=parse_time(start), end_s=parse_time(until), out_dir=Path(tmp))
        if case == "plain":
            c0 = time.process_time()
            res = run_scenario(METRO, opts)
            return {"case": case, "run_s": res.wall_time_s, "steps": res.engine.steps,
                    "load": load, "cpu_s": time.process_time() - c0}  # fmt: skip
        from netsim.service.service import SWITCH_INTERVAL_S, ServeOptions, Service
        from netsim.service.zenoh_bus import SessionOptions, ZenohBus

        endpoint = f"tcp/127.0.0.1:{_port()}"
        session = SessionOptions(listen=(endpoint,))
        if switch == "line":
            interval = None
            service = Service.in_line_process(session, ServeOptions("bench", every=1))
        else:
            interval = SWITCH_INTERVAL_S if switch == "service" else float(switch)
            serve = ServeOptions("bench", every=1, switch_interval_s=interval)
            service = Service.on_bus(ZenohBus.open(session), serve)
        out = Path(tmp) / "client.json"
        if case == "unsubscribed":
            try:
                c0 = time.process_time()
                res = run_scenario(METRO, opts, attach=service.attach)
                cpu = time.process_time() - c0
                service.finish(res.engine, res.outcome, res.summary)
                line_cpu = _line_cpu_s(service)
            finally:
                service.close()
            return {"case": case, "switch_s": interval, "run_s": res.wall_time_s,
                    "steps": res.engine.steps, "load": load, "cpu_s": cpu,
                    "line_cpu_s": line_cpu}  # fmt: skip
        q_rate = CASES[case]
        cmd = [sys.executable, __file__, "--case", "client", "--endpoint", endpoint,
               "--result", str(out)]  # fmt: skip
        if q_rate is None:
            cmd.append("--no-queries")
        else:
            cmd += ["--rate", str(rate if q_rate < 0 else q_rate)]
        client = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
        assert client.stdout is not None
        assert client.stdout.readline().strip() == "ready"
        client.stdout.close()
        try:
            c0 = time.process_time()
            res = run_scenario(METRO, opts, attach=service.attach)
            cpu = time.process_time() - c0
            service.finish(res.engine, res.outcome, res.summary)
            client.wait(timeout=60)
            line_cpu = _line_cpu_s(service)
        finally:
            service.close()
        got = json.loads(out.read_text())
        # every step is published (every=1): the line process's count is the steps sent
        side = getattr(service.line, "publisher", None)
        pub = side.published if side is not None else service.line.steps
        return {"case": case, "switch_s": interval, "run_s": res.wall_time_s,
                "steps": res.engine.steps, "published": pub, "load": load, "cpu_s": cpu,
                "line_cpu_s": line_cpu, **got}  # fmt: skip


def _line_cpu_s(service: Any) -> float | None:
    """CPU time (user + system) of the service's line process so far (Linux /proc), None
    without one. It includes its setup (imports, the session: about 0.4 s)."""
    proc = getattr(service.line, "proc", None)
    if proc is None:
        return None
    fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def client(endpoint: str, result: Path, *, queries: bool, rate: float) -> None:
    """Subscribe to the trains, query state and voltage in a loop until the run ends:
    back to back (``rate`` 0) or ``rate`` queries a second."""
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
    sizes: list[int] = []  # each answered reply's payload, bytes
    sent: list[float] = []  # when each answered query was sent (perf_counter)
    errors = 0
    period = 1.0 / rate if rate > 0 else 0.0
    with zenoh.open(client_config(endpoint)) as s:
        subs = [s.declare_subscriber("netsim/bench/trains", on_trains),
                s.declare_subscriber("netsim/bench/status", on_status)]  # fmt: skip
        print("ready", flush=True)
        selectors = ["netsim/bench/state", "netsim/bench/voltage?track=1;chainage_m=5000"]
        i = 0
        while not queries and not ended.wait(0.1):
            pass
        next_t = time.perf_counter()
        while not ended.is_set():
            if period:  # on a fixed schedule: a slow reply does not shift the next ones
                next_t += period
                ended.wait(max(next_t - time.perf_counter(), 0.0))
            t0 = time.perf_counter()
            replies = list(s.get(selectors[i % 2], timeout=5.0))
            dt = time.perf_counter() - t0
            i += 1
            if replies and replies[0].ok is not None:
                lat.append(dt)
                sent.append(t0)
                sizes.append(len(replies[0].ok.payload.to_bytes()))
            elif replies:
                errors += 1  # before the first step: "no step yet"
                time.sleep(0.01)
            else:
                time.sleep(0.01)  # the queryables are not declared yet
        for sub in subs:
            sub.undeclare()
    q = sorted(lat)
    import resource

    use = resource.getrusage(resource.RUSAGE_SELF)
    result.write_text(json.dumps({
        "client_cpu_s": use.ru_utime + use.ru_stime,
        "received": received[0], "queries": len(q), "query_errors": errors,
        "p50_ms": 1e3 * q[len(q) // 2] if q else None,
        "p99_ms": 1e3 * q[min(len(q) - 1, int(0.99 * len(q)))] if q else None,
        "max_ms": 1e3 * q[-1] if q else None,
        "latencies_ms": [round(1e3 * x, 4) for x in lat],
        "reply_bytes": sizes,
        # when each was sent, s after the first answered one (the run's first steps load
        # the compiled kernels with the GIL held)
        "sent_s": [round(t - sent[0], 4) for t in sent],
    }))  # fmt: skip


def bare(rate: float, n: int = 1000, sizes: tuple[int, ...] = (8000,)) -> None:
    """The floor: a bare queryable in an idle process, ``n`` queries at ``rate`` a second.
    Several ``sizes``: the replies go through them in turn, ``n`` each, and the queries
    slower than 2 ms are listed with their index and reply size."""
    import zenoh

    from netsim.service.zenoh_bus import SessionOptions, ZenohBus

    endpoint = f"tcp/127.0.0.1:{_port()}"
    bus = ZenohBus.open(SessionOptions(listen=(endpoint,)))  # the service's session config
    answered = [0]

    def on_query(q: zenoh.Query) -> None:
        # the client's first query (it waits for the queryable) gets the first size too
        k = max(answered[0] - 1, 0) // n
        answered[0] += 1
        q.reply(q.key_expr, b"x" * sizes[min(k, len(sizes) - 1)])
        q.drop()  # type: ignore[no-untyped-call]

    qbl = bus.session.declare_queryable("netsim/bare/q", on_query)
    cmd = [sys.executable, __file__, "--case", "bare-client", "--endpoint", endpoint,
           "--rate", str(rate), "--queries", str(n * len(sizes))]  # fmt: skip
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    finally:
        qbl.undeclare()
        bus.close()
    seq = json.loads(out)
    lat = sorted(seq)
    print(f"bare Zenoh queryable, {len(seq)} queries at {rate:g}/s: p50 "
          f"{1e3 * _pct(lat, 0.5):.2f} ms, p99 {1e3 * _pct(lat, 0.99):.2f} ms, max "
          f"{1e3 * lat[-1]:.2f} ms")  # fmt: skip
    if len(sizes) > 1:
        slow = [f"#{i} ({sizes[i // n]} B) {1e3 * x:.1f} ms" for i, x in enumerate(seq) if x > 2e-3]
        print(
            f"  replies of {', '.join(map(str, sizes))} B, {n} each; slower than 2 ms: "
            f"{', '.join(slow) or 'none'}"
        )


def bare_client(endpoint: str, rate: float, n: int) -> None:
    import zenoh

    from netsim.service.zenoh_bus import client_config

    with zenoh.open(client_config(endpoint)) as s:
        while not list(s.get("netsim/bare/q", timeout=1.0)):
            time.sleep(0.05)
        lat, nxt = [], time.perf_counter()
        for _ in range(n):
            nxt += 1.0 / rate
            time.sleep(max(nxt - time.perf_counter(), 0.0))
            t0 = time.perf_counter()
            list(s.get("netsim/bare/q", timeout=5.0))
            lat.append(time.perf_counter() - t0)
    print(json.dumps(lat))


def _name(case: str, switch: str) -> str:
    if case == "plain" or switch == "line":
        return case if case == "plain" else f"{case}/line"
    return f"{case}/{1e3 * float(switch):g}ms"


def _run_round(r: int, a: argparse.Namespace) -> list[dict[str, Any]]:
    rows = []
    order = [("plain", "0.005")] + [(c, w) for c in CASES for w in a.switches.split(",")]
    for case, switch in order:
        cmd = [sys.executable, __file__, "--case", case, "--from", a.start, "--until", a.until,
               "--switch", switch, "--rate", str(a.rate)]  # fmt: skip
        line = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        row = json.loads(line.strip().splitlines()[-1])
        row["round"], row["name"] = r, _name(case, switch)
        lats, sent = row.pop("latencies_ms", None), row.pop("sent_s", None)
        print(json.dumps(row), flush=True)
        row["latencies_ms"], row["sent_s"] = lats, sent
        rows.append(row)
    return rows


def _pct(xs: list[float], p: float) -> float:
    q = sorted(xs)
    return q[min(len(q) - 1, int(p * len(q)))]


def report(rows: list[dict[str, Any]], rounds: int, switches: str) -> None:
    plain = {x["round"]: x["run_s"] for x in rows if x["case"] == "plain"}
    print(f"\n{'case':<20}{'run s (min/med)':>18}{'/plain (min/med)':>19}{'queries':>9}"
          f"{'p50 ms (min/med)':>18}{'p99 ms (min/med)':>18}{'pooled p99':>11}")  # fmt: skip
    names = ["plain"] + [_name(c, w) for c in CASES for w in switches.split(",")]
    for name in names:
        sel = [x for x in rows if x["name"] == name]
        runs = [x["run_s"] for x in sel]
        ratio = [x["run_s"] / plain[x["round"]] for x in sel]
        line = (f"{name:<20}{min(runs):>8.2f} / {statistics.median(runs):>6.2f}"
                f"{min(ratio):>10.3f} / {statistics.median(ratio):.3f}")  # fmt: skip
        if sel[0].get("queries"):
            p50 = [x["p50_ms"] for x in sel]
            p99 = [x["p99_ms"] for x in sel]
            pooled = [v for x in sel for v in x["latencies_ms"]]
            line += (f"{statistics.median([x['queries'] for x in sel]):>9.0f}"
                     f"{min(p50):>9.2f} / {statistics.median(p50):<6.2f}"
                     f"{min(p99):>9.2f} / {statistics.median(p99):<6.2f}"
                     f"{_pct(pooled, 0.99):>9.2f}")  # fmt: skip
        print(line)
    print("\nCPU s, medians (the engine's process: all its threads, Zenoh's too where the "
          "service is in it; the line process: with its setup, ~0.4 s)")  # fmt: skip
    print(f"{'case':<20}{'engine process':>15}{'/plain':>8}{'line process':>14}{'client':>8}")
    cpu_plain = statistics.median([x["cpu_s"] for x in rows if x["case"] == "plain"])
    for name in names:
        sel = [x for x in rows if x["name"] == name]
        cpu = statistics.median([x["cpu_s"] for x in sel])
        line = f"{name:<20}{cpu:>15.2f}{cpu / cpu_plain:>8.3f}"
        lines = [x["line_cpu_s"] for x in sel if x.get("line_cpu_s") is not None]
        line += f"{statistics.median(lines):>14.2f}" if lines else f"{'':>14}"
        clients = [x["client_cpu_s"] for x in sel if x.get("client_cpu_s") is not None]
        line += f"{statistics.median(clients):>8.2f}" if clients else ""
        print(line)
    lost = [x for x in rows if "received" in x and x["received"] != x["published"]]
    print("every message received" if not lost else f"messages lost in {len(lost)} runs")
    loads = [x["load"] for x in rows]
    print(f"load average (1 min) at the cases' starts: {min(loads):.1f}-{max(loads):.1f}, "
          f"{rounds} rounds")  # fmt: skip


def alternate(n: int, a: argparse.Namespace) -> None:
    """``plain`` and ``published`` (``--switch``), one process each, alternating ``n``
    times: the medians of the two and their ratio (the machine's spread between runs of
    one case is wider than a round's ratio shows)."""
    runs: dict[str, list[float]] = {"plain": [], "published": []}
    cpu: dict[str, list[float]] = {"plain": [], "published": []}
    for _ in range(n):
        for case, taken in runs.items():
            cmd = [sys.executable, __file__, "--case", case, "--from", a.start, "--until",
                   a.until, "--switch", a.switch]  # fmt: skip
            line = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            row = json.loads(line.strip().splitlines()[-1])
            taken.append(row["run_s"])
            cpu[case].append(row["cpu_s"])
            print(f"  {case:10s} {row['run_s']:.3f} s, engine process CPU {row['cpu_s']:.2f} s",
                  flush=True)  # fmt: skip
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"\nmetro-750v {a.start}-{a.until}, {n} alternations, published with --switch "
          f"{a.switch}: plain {med['plain']:.3f} s (runs {min(runs['plain']):.2f}-"
          f"{max(runs['plain']):.2f}), published {med['published']:.3f} s (runs "
          f"{min(runs['published']):.2f}-{max(runs['published']):.2f}): "
          f"{med['published'] / med['plain']:.3f} x plain at the medians; engine process "
          f"CPU {statistics.median(cpu['published']) / statistics.median(cpu['plain']):.3f}"
          " x plain")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=("plain", *CASES, "client", "bare-client"))
    ap.add_argument("--queries", type=int, default=1000, help="--bare: how many")
    ap.add_argument("--no-queries", action="store_true")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--from", dest="start", default="08:00")
    ap.add_argument("--until", default="08:20")
    ap.add_argument("--rate", type=float, default=50.0, help="paced queries a second")
    ap.add_argument("--switch", default="line",
                    help="one case: 'line' (the line process) or the engine thread's GIL "
                    "switch interval, s")  # fmt: skip
    ap.add_argument("--switches", default=SWITCHES, help="what is compared (see above)")
    ap.add_argument("--endpoint")
    ap.add_argument("--result", type=Path)
    ap.add_argument("--json", type=Path, help="also write every row here")
    ap.add_argument("--bare", action="store_true", help="the floor: a bare Zenoh queryable")
    ap.add_argument("--sizes", default="8000", help="--bare: reply sizes in turn, B")
    ap.add_argument("--alternate", type=int, metavar="N",
                    help="plain and published (--switch) alternating N times: medians")  # fmt: skip
    a = ap.parse_args()
    if a.alternate:
        alternate(a.alternate, a)
        return
    if a.bare:
        bare(a.rate, a.queries, tuple(int(x) for x in a.sizes.split(",")))
        return
    if a.case == "bare-client":
        bare_client(a.endpoint, a.rate, a.queries)
        return
    if a.case == "client":
        client(a.endpoint, a.result, queries=not a.no_queries, rate=a.rate)
        return
    if a.case:
        print(json.dumps(run_case(a.case, a.start, a.until, switch=a.switch, rate=a.rate)))
        return
    rows = [row for r in range(a.rounds) for row in _run_round(r, a)]
    if a.json:
        a.json.write_text(json.dumps(rows))
    print(f"\nmetro-750v {a.start}-{a.until}, publishing every step; query rate of paced: "
          f"{a.rate:g}/s")  # fmt: skip
    report(rows, a.rounds, a.switches)


if __name__ == "__main__":
    main()
