"""Where a coupled step goes, and what SUMO's own step costs around it (docs/performance.md).

    python benchmarks/bench_step_parts.py parts           # the parts of netsim's step
    python benchmarks/bench_step_parts.py parts --day     # the same over the whole day
    python benchmarks/bench_step_parts.py sink            # the Parquet sink, 06:00-10:00
    python benchmarks/bench_step_parts.py sumo-cache      # SUMO alone, with setSpeed, with
                                                          # memory work between its steps
    python benchmarks/bench_step_parts.py service         # the live service's own work
    python benchmarks/bench_step_parts.py service-line    # the same with the line process
    python benchmarks/bench_step_parts.py encode          # JSON: Python's encoder, orjson
    python benchmarks/bench_step_parts.py pump            # a thread waking every 1/3 ms
    python benchmarks/bench_step_parts.py steady-call     # the steady kernel, and its calling
    python benchmarks/bench_step_parts.py puts            # Zenoh puts with and without a subscriber
    python benchmarks/bench_step_parts.py numba-first-call  # numba's first call in a process
    python benchmarks/bench_step_parts.py metro           # the metro's steps and solves
    python benchmarks/bench_step_parts.py fused           # the fused steady step against the
                                                          # separate calls, in one run each

``parts``: direttissima 07:00-09:00 coupled (as ``bench_engine.py --case coupled
--quick``), every call of the step wrapped with a timer; µs per step for each
(``--day``: the whole day, all 134 trips). ``sink``: direttissima 06:00-10:00 coupled
with the Parquet sink of ``netsim run``, its ``step`` and ``finish`` (the writing left
at the end) timed. ``sumo-cache``: SUMO alone on the same routes, (a) stepping only, (b)
with ``setSpeed`` on every train every step, (c) the same with a 1.6 MB numpy sort
between steps (work that evicts SUMO's data from the caches, as netsim's step does).
``service``: metro-750v 08:00-08:05 with the service attached to its in-memory bus; µs
per step in the service's hook between steps and in its publishing sink. ``pump``: a
Python workload (3,000 × 60 small numpy operations, GIL switch interval 0.1 ms) alone
and with a thread that wakes every 1 or 3 ms as the service's query pump does; eight
runs each, interleaved. ``steady-call``: the steady power kernel's inputs captured at
one step of direttissima 07:00-07:30, then the kernel timed alone, beside a compiled
function that does nothing with the same arguments and results. ``puts``: a loopback
Zenoh peer putting a step's three JSON payloads (5 kB, 600 B, 300 B; congestion control
BLOCK) 2,400 times with a 1.5 ms busy loop between, with no subscriber, then with one in
another process, batched (Zenoh's default) and with ``express``.
``numba-first-call``: a one-line cached kernel called in three fresh processes, the
import of numba and the first call timed (numba's own start, whatever the kernel).
``metro``: metro-750v 08:00-08:20 coupled, no sinks (the first 30 steps untimed): the
stepping, ``solver.solve``'s share, and the spread of the step times. ``fused``: the one
trip (as ``bench_engine.py --case one-trip``) and direttissima 07:00-09:00 (``--day``: the
whole day), each one run in which blocks of 20 steps alternate between the fused steady
step and the step's head (``Engine.fused``, ``netsim.engine.steady_step``;
``Engine.use_head``, ``netsim.engine.head``) and the separate calls (the same results):
the median and mean step of each, and their ratios. Each runs in this process
(``numba-first-call`` in children); run each a few times (the machine is noisy).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_engine import Clock, one_trip  # noqa: E402

QUICK = (7 * 3600.0, 9 * 3600.0)
DAY = (0.0, 86400.0)


@contextmanager
def coupled(
    scenario: str, start_s: float, end_s: float, *, warm_steps: int = 0, parquet: bool = False
) -> Iterator[tuple[Any, Any, Any]]:
    """A coupled engine on ``timetables/<scenario>.yaml`` over the window (the traffic
    adapter, the engine, and its Parquet sink if ``parquet``), stepped ``warm_steps`` times
    (the compiled kernels loaded, the first trains running); its work folder lives while
    the caller uses it."""
    from netsim.engine import loop
    from netsim.engine.model import compile_run
    from netsim.engine.run import default_cache_dir, sumo_traffic
    from netsim.engine.sinks import ParquetSink
    from netsim.scenario import load_scenario

    sc = load_scenario(ROOT / "timetables" / f"{scenario}.yaml")
    model = compile_run(sc, start_s=start_s, end_s=end_s)
    with tempfile.TemporaryDirectory(prefix=f"bench-{scenario}-") as tmp:
        traffic, vehicles = sumo_traffic(
            model, cache_dir=default_cache_dir(), work_dir=Path(tmp), seed=42
        )
        sink = ParquetSink(Path(tmp) / "out") if parquet else None
        engine = loop.Engine(model, traffic, vehicles, sinks=[sink] if sink else [])
        for _ in range(warm_steps):
            engine.step()
        yield traffic, engine, sink


def parts(window: tuple[float, float] = QUICK) -> None:
    from netsim.engine import head, loop, steady_step

    with coupled("direttissima", *window, warm_steps=50) as (traffic, engine, _):
        clock = Clock()
        for fn in ("plan_step", "move_step"):
            clock.wrap(loop, fn, fn)
        for name in ("step", "read", "set_speed"):
            clock.wrap(traffic, name, f"traffic.{name}")
        assert engine.solver is not None and engine.ledger is not None
        clock.wrap(engine.solver, "solve", "solver.solve")
        clock.wrap(engine.ledger, "add", "ledger.add")
        clock.wrap(engine.tally, "step", "tally.step")
        clock.wrap(engine, "_record", "step record")
        # (since session 22 most steps' head is in the fused call, ``headed_step``: the
        # head's own call runs where the fused step's arguments did not hold)
        clock.wrap(head, "step_head", "head apart")
        clock.wrap(engine, "_signals", "signals (apart)")
        clock.wrap(engine.fused_step, "_lane_for", "the lane made")
        clock.wrap(engine.solver.steady_calls, "resume", "resume (hand-overs)")
        clock.wrap(steady_step, "steady_step", "the fused step's call")
        clock.wrap(steady_step, "headed_step", "the call with head")
        n0, t = engine.steps, time.perf_counter()
        engine.run()
        wall, n = time.perf_counter() - t, engine.steps - n0
    span = "the whole day" if window == DAY else "07:00-09:00"
    print(f"direttissima {span}: {n} steps, {wall / n * 1e6:.0f} us per step")
    for label, s in clock.total.items():
        print(f"  {label:22s} {s / n * 1e6:7.1f} us")
    print(f"  {'the rest (the loop)':22s} {(wall - sum(clock.total.values())) / n * 1e6:7.1f} us")


def sumo_cache() -> None:
    import libsumo
    import numpy as np
    from bench_engine import _sumo_setup

    from netsim.traffic.sumo.adapter import sumo_args

    results = {}
    for mode in ("alone", "setSpeed", "setSpeed + sort between steps"):
        with tempfile.TemporaryDirectory(prefix="bench-sumo-cache-") as tmp:
            _, model, network, routes, end = _sumo_setup(argparse.Namespace(quick=True), Path(tmp))
            libsumo.start(sumo_args(network, routes, begin_s=model.start_s, end_s=end, step_s=1.0))
            v, spent, n = libsumo.vehicle, 0.0, 0
            while libsumo.simulation.getTime() < end - 0.5:
                t = time.perf_counter()
                libsumo.simulationStep()
                spent += time.perf_counter() - t
                n += 1
                if mode == "alone":
                    continue
                for vid in libsumo.simulation.getDepartedIDList():
                    v.setSpeedMode(vid, 31)
                if mode.endswith("between steps"):
                    np.sort(np.random.default_rng(n).random(200_000))
                for vid in v.getIDList():
                    v.setSpeed(vid, min(v.getSpeed(vid) + 0.5, 70.0))
            libsumo.close()
        results[mode] = spent / n * 1e6
    print("SUMO's simulationStep, direttissima 07:00-09:00 routes (us per step):")
    for mode, us in results.items():
        print(f"  {mode:32s} {us:7.1f}")


def service(line: bool = False) -> None:
    import netsim.service.service as svc
    from netsim.engine.run import RunOptions, run_scenario
    from netsim.scenario import load_scenario
    from netsim.service import publisher
    from netsim.service.bus import MemoryBus
    from netsim.service.zenoh_bus import SessionOptions

    sc = load_scenario(ROOT / "timetables" / "metro-750v.yaml")
    clock = Clock()
    clock.wrap(svc.Service, "between_steps", "between steps (service)")
    if line:
        clock.wrap(svc._StepSink, "step", "step sink (to the pipe)")
    else:
        clock.wrap(publisher.LinePublisher, "step", "publisher sink")
    with tempfile.TemporaryDirectory(prefix="bench-service-parts-") as tmp:
        out = Path(tmp)
        opts = svc.ServeOptions("bench", out_dir=out)
        if line:
            session = SessionOptions(listen=(f"tcp/127.0.0.1:{_free_port()}",))
            service = svc.Service.in_line_process(session, opts)
        else:
            service = svc.Service.on_bus(MemoryBus(), opts)
        run = RunOptions(start_s=8 * 3600.0, end_s=8 * 3600.0 + 300, out_dir=out)
        res = run_scenario(sc, run, attach=service.attach)
        service.close()
    n = res.engine.steps
    where = "the line process (a Zenoh peer, no subscriber)" if line else "the in-memory bus"
    print(f"metro-750v 08:00-08:05 with {where}: {n} steps (us per step, the engine's thread)")
    for label, s in clock.total.items():
        print(f"  {label:24s} {s / n * 1e6:7.1f}")


def encode() -> None:
    import json
    import timeit

    import numpy as np

    from netsim.service.payload import dumps

    block = np.random.default_rng(1).random((13, 26)) * 1e4  # a metro step's train columns
    as_lists = {"x": block.tolist()}
    as_arrays = {"x": list(block)}
    x = float(block[0, 0])
    for label, fn in (
        ("repr of one float", lambda: repr(x)),
        ("json.dumps, 13 x 26 floats", lambda: json.dumps(as_lists, allow_nan=False)),
        ("payload.dumps (orjson), the same", lambda: dumps(as_arrays)),
    ):
        n = 200 if "json" in label else 20000
        best = min(timeit.repeat(fn, number=n, repeat=5)) / n
        print(f"  {label:34s} {best * 1e6:8.2f} us")


def pump() -> None:
    import threading

    import numpy as np

    sys.setswitchinterval(0.0001)  # the service's, while it serves
    a = np.random.default_rng(0).random(2000)

    def work() -> float:
        t = time.perf_counter()
        for _ in range(3000):
            s = 0.0
            for _ in range(60):
                s += float((a[:50] * 2.0).sum())
        return time.perf_counter() - t

    def run(period: float) -> float:
        stop = threading.Event()

        def wake() -> None:
            while not stop.is_set():
                time.sleep(period)

        th = threading.Thread(target=wake, daemon=True) if period else None
        if th is not None:
            th.start()
        dt = work()
        stop.set()
        if th is not None:
            th.join()
        return dt

    res: dict[float, list[float]] = {0.0: [], 0.001: [], 0.003: []}
    for _ in range(4):
        for p in (0.0, 0.001, 0.003, 0.003, 0.001, 0.0):
            res[p].append(run(p))
    print("a Python workload with a thread waking every ... (s, min of 8 / median):")
    for p, xs in res.items():
        label = f"{p * 1e3:g} ms" if p else "no thread"
        print(f"  {label:10s} {min(xs):.3f} / {sorted(xs)[len(xs) // 2]:.3f}")


def steady_call() -> None:
    import copy
    import timeit

    import numpy as np
    from numba import njit

    from netsim.engine import loop
    from netsim.engine.model import compile_run
    from netsim.engine.run import default_cache_dir, sumo_traffic
    from netsim.power import steady
    from netsim.scenario import load_scenario

    captured: list[tuple[object, ...]] = []
    real = steady._step
    calls = [0]

    def spy(*args: object) -> object:
        calls[0] += 1
        if calls[0] == 1500:
            captured.append(copy.deepcopy(args))
        return real(*args)

    steady._step = spy
    sc = load_scenario(ROOT / "timetables" / "direttissima.yaml")
    model = compile_run(sc, start_s=7 * 3600.0, end_s=7.5 * 3600.0)
    with tempfile.TemporaryDirectory(prefix="bench-steady-") as tmp:
        traffic, vehicles = sumo_traffic(
            model, cache_dir=default_cache_dir(), work_dir=Path(tmp), seed=42
        )
        # (separate calls: the fused step calls the kernel from compiled code, unseen here)
        loop.Engine(model, traffic, vehicles, fused=False).run()
    steady._step = real
    args = captured[0]

    @njit
    def nothing(*a: object) -> object:  # the same results to box (``steady._step``'s)
        return (0, 0, np.zeros((3, 3), np.int64), np.zeros((6, 3)), np.zeros(3, np.bool_),
                np.zeros((4, 3)), np.zeros(3), 0.0, 0.0)  # fmt: skip

    def kernel() -> object:
        return real(*args[:16], args[16].copy(), args[17])  # seen: the kernel writes it  # type: ignore[arg-type]

    def empty() -> object:
        return nothing(*args[:16], args[16].copy(), args[17])

    kernel(), empty()
    n = 20000
    print(f"the steady kernel at one step ({args[2].size} trains), warm, us a call:")  # type: ignore[attr-defined]
    print(f"  the kernel                         {timeit.timeit(kernel, number=n) / n * 1e6:6.1f}")
    print(f"  nothing, same arguments, results   {timeit.timeit(empty, number=n) / n * 1e6:6.1f}")


def puts() -> None:
    import subprocess

    import zenoh

    from netsim.service.zenoh_bus import SessionOptions, session_config

    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    payloads = [b"x" * 5000, b"y" * 600, b"z" * 300]
    with zenoh.open(session_config(SessionOptions(listen=(endpoint,)))) as session:
        for label, subscribed, express in (("no subscriber", False, False),
                                           ("a subscriber", True, False),
                                           ("a subscriber, express", True, True)):  # fmt: skip
            pubs = [session.declare_publisher(f"bench/{k}", express=express,
                                              congestion_control=zenoh.CongestionControl.BLOCK)
                    for k in range(3)]  # fmt: skip
            sub = None
            if subscribed:
                cmd = [sys.executable, __file__, "puts-subscriber", endpoint]
                pipe = subprocess.PIPE
                sub = subprocess.Popen(cmd, stdout=pipe, stdin=pipe, text=True)
                assert sub.stdout is not None and sub.stdout.readline().strip() == "ready"
                time.sleep(1.0)  # the route is up
            spent = 0.0
            for _ in range(2400):
                t = time.perf_counter()
                for pub, body in zip(pubs, payloads, strict=True):
                    pub.put(body)
                spent += time.perf_counter() - t
                t = time.perf_counter()
                while time.perf_counter() - t < 0.0015:  # the rest of a step
                    pass
            print(f"  {label:24s} three puts {spent / 2400 * 1e6:6.1f} us a step")
            for pub in pubs:
                pub.undeclare()
            if sub is not None:
                sub.communicate("")


def puts_subscriber(endpoint: str) -> None:
    import zenoh

    from netsim.service.zenoh_bus import client_config

    with zenoh.open(client_config(endpoint)) as session:
        sub = session.declare_subscriber("bench/**", lambda sample: None)
        print("ready", flush=True)
        sys.stdin.read()  # until the parent is done
        sub.undeclare()


def metro() -> None:
    import numpy as np

    with coupled("metro-750v", 8 * 3600.0, 8 * 3600.0 + 1200.0, warm_steps=30) as (_, engine, _):
        assert engine.solver is not None
        clock = Clock()
        clock.wrap(engine.solver, "solve", "solver.solve")
        steps: list[float] = []
        last = [time.perf_counter()]

        def between(_: object) -> bool:  # the engine's control hook: once a step
            now = time.perf_counter()
            steps.append(now - last[0])
            last[0] = now
            return True

        t = time.perf_counter()
        engine.run(control=between)
        wall = time.perf_counter() - t
    st = np.array(steps[1:])  # (the first: before the first step)
    p50, p99 = np.percentile(st, [50, 99]) * 1e6
    print(f"metro-750v 08:00-08:20 (after 30 steps): {st.size} steps, stepping {wall:.3f} s, "
          f"solver.solve {clock.total['solver.solve']:.3f} s")  # fmt: skip
    print(f"  step median {p50:.0f} us, p99 {p99:.0f} us, max {st.max() * 1e6:.0f} us; "
          f"over 1 ms {int((st > 1e-3).sum())}, over 3 ms {int((st > 3e-3).sum())}")  # fmt: skip


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def sink() -> None:
    with coupled("direttissima", 6 * 3600.0, 10 * 3600.0, parquet=True) as (_, engine, parquet):
        clock = Clock()
        clock.wrap(parquet, "step", "ParquetSink.step")
        clock.wrap(parquet, "finish", "ParquetSink.finish")
        t = time.perf_counter()
        engine.run()
        wall, n = time.perf_counter() - t, engine.steps
    print(f"direttissima 06:00-10:00 with the Parquet sink: {n} steps, "
          f"{wall / n * 1e6:.0f} us per step")  # fmt: skip
    for label, spent in clock.total.items():
        print(f"  {label:22s} {spent / n * 1e6:7.1f} us a step ({spent:.2f} s)")


_FIRST_CALL = """
import time
t = time.perf_counter()
import numba
t1 = time.perf_counter()
import first_call_kernel as k
t2 = time.perf_counter()
k.f(1.0)
t3 = time.perf_counter()
k.f(2.0)
t4 = time.perf_counter()
print(f"  import numba {t1 - t:.3f} s, first call {t3 - t2:.3f} s, second {(t4 - t3) * 1e6:.0f} us")
"""


def numba_first_call() -> None:
    """A one-line ``@njit(cache=True)`` function, compiled once, then called in fresh
    processes: what numba's first call costs a process however small the kernel."""
    import subprocess

    with tempfile.TemporaryDirectory(prefix="bench-numba-") as tmp:
        (Path(tmp) / "first_call_kernel.py").write_text(
            "from numba import njit\n\n\n@njit(cache=True)\ndef f(x):\n    return x + 1.0\n"
        )
        run = [sys.executable, "-c", "import first_call_kernel as k; k.f(1.0)"]
        subprocess.run(run, cwd=tmp, check=True)  # compiles it into the cache
        print("a cached one-line kernel, in a fresh process each (cache warm):")
        for _ in range(3):
            subprocess.run([sys.executable, "-c", _FIRST_CALL], cwd=tmp, check=True)


#: ``fused``: steps in a block of one kind
FUSED_BLOCK = 20


def _alternate(engine: Any, label: str) -> None:
    """Step ``engine`` to its end, blocks of ``FUSED_BLOCK`` steps fused and not in turn."""
    import numpy as np

    times: dict[bool, list[float]] = {True: [], False: []}
    k = 0
    while engine.time_s + 0.5 * engine.dt < engine.model.end_s:
        if engine.slots.finished.all():
            break
        engine.fused = engine.use_head = (k // FUSED_BLOCK) % 2 == 0
        t = time.perf_counter()
        engine.step()
        times[engine.fused].append(time.perf_counter() - t)
        k += 1
    engine.traffic.close()
    on, off = (np.array(times[m]) * 1e6 for m in (True, False))
    print(f"{label}: {k} steps; fused {engine.fused_step.steps}, handed over "
          f"{engine.fused_step.handed_over}")  # fmt: skip
    for name, x in (("fused", on), ("separate", off)):
        print(f"  {name:9s} median {np.median(x):7.1f} us  mean {x.mean():7.1f} us  "
              f"({x.size} steps)")  # fmt: skip
    print(f"  fused / separate: medians {np.median(on) / np.median(off):.3f}, means "
          f"{on.mean() / off.mean():.3f}")  # fmt: skip


def fused(window: tuple[float, float] = QUICK) -> None:
    from netsim.engine import loop
    from netsim.engine.model import compile_run
    from netsim.engine.run import default_cache_dir, sumo_traffic

    sc, trip, _ = one_trip()
    model = compile_run(sc, start_s=trip.departure_s - 60.0)
    with tempfile.TemporaryDirectory(prefix="bench-fused-") as tmp:
        traffic, vehicles = sumo_traffic(
            model, cache_dir=default_cache_dir(), work_dir=Path(tmp), seed=42
        )
        _alternate(loop.Engine(model, traffic, vehicles), f"one trip ({trip.id})")
    with coupled("direttissima", *window) as (_, engine, _):
        span = "the whole day" if window == DAY else "07:00-09:00"
        _alternate(engine, f"direttissima {span}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    choices = {"sumo-cache": sumo_cache, "service": service,
               "service-line": partial(service, line=True), "encode": encode, "pump": pump,
               "steady-call": steady_call, "sink": sink,
               "numba-first-call": numba_first_call, "metro": metro}  # fmt: skip
    ap.add_argument("what", choices=("parts", "fused", *choices, "puts", "puts-subscriber"))
    ap.add_argument("endpoint", nargs="?", help="puts-subscriber: the endpoint to join")
    ap.add_argument("--day", action="store_true", help="parts, fused: the whole day")
    args = ap.parse_args()
    if args.what == "parts":
        parts(DAY if args.day else QUICK)
    elif args.what == "fused":
        fused(DAY if args.day else QUICK)
    elif args.what == "puts":
        puts()
    elif args.what == "puts-subscriber":
        puts_subscriber(args.endpoint)
    else:
        choices[args.what]()


if __name__ == "__main__":
    main()
