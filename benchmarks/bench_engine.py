"""Coupled engine (``netsim run``) against SUMO alone and SUMO's own overhead-wire model.

    python benchmarks/bench_engine.py            # full day of direttissima (minutes)
    python benchmarks/bench_engine.py --quick    # 07:00-09:00 window for the day cases

Every measured configuration runs in its own process (libsumo holds one simulation per
process; it also gives each a clean peak memory), the parent prints them side by side.
Cases (``--case NAME`` runs one and prints its JSON):

* ``coupled``   direttissima with the power network, the day (or the quick window):
                setup (scenario, compile, network from cache, routes, SUMO start), the
                stepping, time in ``traffic.step``/``read``/``set_speed`` (and in
                ``libsumo.simulationStep`` inside it), in ``engine.solver.solve`` and
                ``steady_calls.resume`` (the steps the general path solves, the second
                those going on from the fused call's pass) and in the fused steady
                step's compiled call (``netsim.engine.steady_step``: the trains' plan,
                the steady solve, their motion and the ledger's step, in most steps;
                since session 22 most of those calls make the step's head too,
                ``headed_step``)
* ``sumo``      SUMO alone: same network and routes, vehicles driven by SUMO itself
* ``sumo-ohw``  SUMO with device elecHybrid on every train, its substations and
                overhead wire built from the scenario (``sumo_overhead.py``), solver on
* ``one-trip``  one ETR1000 Firenze -> Roma (FR9301, non-stop), coupled
* ``metro``     the densest hour of metro-750v.yaml (most trips running), coupled
* ``collapse``  tiny.yaml on a weak supply (one substation out, 0.25 ohm/km catenary,
                a 12 MW train, no low-voltage limitation): solve times by status, eight
                collapsing steps in a row (the first is dearer: no collapse before it)
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

DIRETTISSIMA = ROOT / "timetables" / "direttissima.yaml"
METRO = ROOT / "timetables" / "metro-750v.yaml"
TINY = ROOT / "timetables" / "tiny.yaml"
QUICK = (7 * 3600.0, 9 * 3600.0)
ONE_TRIP = "FR9301"


# ---- instrumentation -------------------------------------------------------------------
class Clock:
    """Accumulated wall time of wrapped calls, by name."""

    def __init__(self) -> None:
        self.total: dict[str, float] = {}
        self.calls: dict[str, int] = {}

    def wrap(self, obj: Any, name: str, label: str | None = None) -> None:
        fn = getattr(obj, name)
        key = label or name
        self.total.setdefault(key, 0.0)
        self.calls.setdefault(key, 0)
        total, calls, perf = self.total, self.calls, time.perf_counter

        def timed(*a: Any, **k: Any) -> Any:
            t = perf()
            try:
                return fn(*a, **k)
            finally:
                total[key] += perf() - t
                calls[key] += 1

        setattr(obj, name, timed)

    def snapshot(self) -> dict[str, float]:
        return dict(self.total)


def _maxrss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _loadavg() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


# ---- one coupled run, instrumented -----------------------------------------------------
def coupled_run(
    scenario: Any,
    *,
    start_s: float | None,
    end_s: float | None,
    window: tuple[float, float] | None = None,
    solve_log: list[tuple[float, str]] | None = None,
    max_collapse_steps: int | None = None,
    fused: bool = True,
) -> dict[str, Any]:
    """Set up and run ``scenario`` as ``run_scenario`` does, timing each part.

    ``window`` (simulated times): also report the wall time of the steps inside it.
    ``fused``: ``Engine.fused`` (False: every solve through ``solver.solve``).
    ``max_collapse_steps``: step by hand and stop after that many collapsing steps (a
    collapsing solve takes seconds)."""
    import libsumo

    from netsim.engine.loop import Engine
    from netsim.engine.model import compile_run
    from netsim.engine.run import default_cache_dir
    from netsim.engine.summary import build_summary
    from netsim.engine.warm import warm_up
    from netsim.traffic.sumo.adapter import SumoTraffic
    from netsim.traffic.sumo.network import build_network
    from netsim.traffic.sumo.routes import write_routes

    clock = Clock()
    # SumoTraffic calls the SWIG function itself (libsumo.simulationStep wraps it twice)
    raw = getattr(getattr(libsumo, "libsumo", None), "_libsumo", None)
    if raw is not None:
        clock.wrap(raw, "simulation_step", "libsumo.simulationStep")
    else:
        clock.wrap(libsumo, "simulationStep", "libsumo.simulationStep")
    setup: dict[str, float] = {}
    t = time.perf_counter()
    model = compile_run(scenario, start_s=start_s, end_s=end_s)
    setup["compile"] = time.perf_counter() - t
    with tempfile.TemporaryDirectory(prefix="bench-engine-") as tmp:
        t = time.perf_counter()
        network = build_network(scenario.line, cache_dir=default_cache_dir())
        setup["network_from_cache"] = time.perf_counter() - t
        t = time.perf_counter()
        routes = Path(tmp) / "routes.rou.xml"
        vehicles = write_routes(
            model.trips, network, scenario.line, scenario.rolling_stock, routes, turns=model.turns
        )
        setup["routes"] = time.perf_counter() - t
        t = time.perf_counter()
        traffic = SumoTraffic(
            network,
            routes,
            begin_s=model.start_s,
            end_s=model.end_s,
            step_s=model.step_s,
            vehicles=vehicles,
        )
        setup["sumo_start"] = time.perf_counter() - t
        t = time.perf_counter()
        engine = Engine(model, traffic, vehicles, warm=False, fused=fused)
        setup["engine"] = time.perf_counter() - t
        t = time.perf_counter()
        warm_up(engine)  # (Engine does it itself by default: timed apart here)
        setup["kernels_load"] = time.perf_counter() - t
        for name in ("step", "read", "set_speed"):
            clock.wrap(traffic, name, f"traffic.{name}")
        if engine.solver is not None:
            _wrap_solve(engine, clock, solve_log)
            from netsim.engine import steady_step

            clock.wrap(steady_step, "steady_step", "steady_step")
            clock.wrap(steady_step, "headed_step", "steady_step")  # (with the head: one timer)
            clock.wrap(engine.solver.steady_calls, "resume", "solver.resume")
        marks: dict[str, Any] = {}
        running: list[int] = []
        # the first steps with a train load the compiled kernels from numba's cache (the
        # first call in a process also initialises numba): their wall time, kept apart
        loading = {"since": time.perf_counter(), "s": 0.0, "left": 2}

        def progress(e: Engine) -> None:
            now = time.perf_counter()
            if loading["left"] and e.slots.active.size:
                loading["s"] += now - loading["since"]
                loading["left"] -= 1
            loading["since"] = now
            running.append(int(e.slots.active.size))
            if window is None:
                return
            for tag, at in (("in", window[0]), ("out", window[1])):
                if tag not in marks and e.time_s >= at:
                    marks[tag] = (time.perf_counter(), e.steps, clock.snapshot())

        t = time.perf_counter()
        if max_collapse_steps is None:
            outcome = engine.run(progress=progress)
        else:
            from netsim.engine.sinks import RunOutcome

            while engine.time_s + 0.5 * engine.dt < model.end_s:
                engine.step()
                if engine.collapse_steps >= max_collapse_steps or engine.slots.finished.all():
                    break
            traffic.close()
            outcome = RunOutcome("stopped", "bench: enough collapsing steps", engine.time_s)
        stepping = time.perf_counter() - t
        t = time.perf_counter()
        build_summary(engine, outcome, wall_time_s=stepping)
        summary_s = time.perf_counter() - t
    sim_s = engine.time_s - model.start_s
    res: dict[str, Any] = {
        "setup_parts_s": setup,
        "setup_s": sum(setup.values()),
        "stepping_s": stepping,
        "summary_s": summary_s,
        "steps": engine.steps,
        "step_s": model.step_s,
        "simulated_s": sim_s,
        "trains": len(model.trips),
        "mean_running": statistics.fmean(running) if running else 0.0,
        "max_running": max(running, default=0),
        "outcome": outcome.status,
        "collapse_steps": engine.collapse_steps,
        "nonconverged_steps": engine.nonconverged_steps,
        "timers_s": clock.snapshot(),
        "calls": dict(clock.calls),
        "maxrss_mb": _maxrss_mb(),
        "first_train_steps_s": loading["s"],
    }
    if window is not None and "in" in marks:
        end = marks.get("out", (time.perf_counter(), engine.steps, clock.snapshot()))
        res["window"] = {
            "from_s": window[0],
            "until_s": window[1],
            "wall_s": end[0] - marks["in"][0],
            "steps": end[1] - marks["in"][1],
            "timers_s": {k: end[2][k] - marks["in"][2].get(k, 0.0) for k in end[2]},
            "mean_running": statistics.fmean(running[marks["in"][1] : end[1]] or [0]),
        }
    return res


def _wrap_solve(engine: Any, clock: Clock, log: list[tuple[float, str]] | None) -> None:
    solve = engine.solver.solve
    total = clock.total
    total["solver.solve"] = 0.0
    clock.calls["solver.solve"] = 0

    def timed(*a: Any, **k: Any) -> Any:
        t = time.perf_counter()
        res = solve(*a, **k)
        dt = time.perf_counter() - t
        total["solver.solve"] += dt
        clock.calls["solver.solve"] += 1
        if log is not None:
            log.append((dt, res.status))
        return res

    engine.solver.solve = timed


# ---- cases (run in a child process) ----------------------------------------------------
def case_coupled(args: argparse.Namespace) -> dict[str, Any]:
    from netsim.scenario import load_scenario

    t = time.perf_counter()
    sc = load_scenario(DIRETTISSIMA)
    load = time.perf_counter() - t
    start, end = QUICK if args.quick else (None, None)
    res = coupled_run(sc, start_s=start, end_s=end)
    res["setup_parts_s"] = {"load_scenario": load, **res["setup_parts_s"]}
    res["setup_s"] += load
    return res


def one_trip() -> tuple[Any, Any, float]:
    """direttissima with ``ONE_TRIP`` alone (its first run): the scenario, the trip, and
    the time loading the scenario took."""
    from netsim.scenario import expand_trips, load_scenario

    t = time.perf_counter()
    sc = load_scenario(DIRETTISSIMA)
    load = time.perf_counter() - t
    service = next(s for s in sc.timetable.services if s.id == ONE_TRIP)
    one = service.model_copy(update={"repeat": None})
    timetable = sc.timetable.model_copy(update={"services": [one], "circulations": []})
    sc = sc.model_copy(update={"timetable": timetable})
    (trip,) = expand_trips(sc.timetable, sc.line)
    return sc, trip, load


def case_one_trip(args: argparse.Namespace) -> dict[str, Any]:
    sc, trip, load = one_trip()
    res = coupled_run(sc, start_s=trip.departure_s - 60.0, end_s=None)
    res["setup_parts_s"] = {"load_scenario": load, **res["setup_parts_s"]}
    res["setup_s"] += load
    res["trip"] = trip.id
    return res


def densest_hour(scenario: Any, grid_s: float = 300.0) -> tuple[float, float, float]:
    """(start, mean trips running, longest trip) of the hour with the most train-hours."""
    from netsim.scenario import expand_trips

    trips = expand_trips(scenario.timetable, scenario.line)
    spans = [(t.departure_s, t.stops[-1].arrival_s or t.departure_s) for t in trips]
    lo, hi = min(a for a, _ in spans), max(b for _, b in spans)
    best = (lo, -1.0)
    t0 = lo
    while t0 + 3600.0 <= hi:
        t1 = t0 + 3600.0
        busy = sum(max(0.0, min(b, t1) - max(a, t0)) for a, b in spans) / 3600.0
        if busy > best[1]:
            best = (t0, busy)
        t0 += grid_s
    longest = max(b - a for a, b in spans)
    return best[0], best[1], longest


def case_metro(args: argparse.Namespace) -> dict[str, Any]:
    from netsim.scenario import load_scenario

    sc = load_scenario(METRO)
    start, busy, longest = densest_hour(sc)
    # start early enough that the trains running at the peak's start are on the line
    warm = longest + 120.0
    res = coupled_run(
        sc, start_s=start - warm, end_s=start + 3600.0, window=(start, start + 3600.0)
    )
    res["peak"] = {"from_s": start, "timetable_mean_running": busy, "warm_up_s": warm}
    return res


def case_collapse(args: argparse.Namespace) -> dict[str, Any]:
    from netsim.scenario import load_scenario

    sc = load_scenario(TINY)
    ps = sc.power_supply
    subs = [s.model_copy(update={"in_service": s.id != "SSE_B"}) for s in ps.substations]
    cond = [c.model_copy(update={"catenary_resistance_ohm_per_km": 0.25}) for c in ps.conductors]
    ps = ps.model_copy(
        update={"substations": subs, "conductors": cond, "low_voltage_limitation": False}
    )
    rs = {}
    for name, stock in sc.rolling_stock.items():
        tr = stock.traction.model_copy(update={"max_power_w": 12.0e6})
        effort = tr.effort.model_copy(update={"force_kn": [f * 2.5 for f in tr.effort.force_kn]})
        rs[name] = stock.model_copy(update={"traction": tr.model_copy(update={"effort": effort})})
    sc = sc.model_copy(update={"power_supply": ps, "rolling_stock": rs})
    log: list[tuple[float, str]] = []
    # every solve through ``solver.solve`` (the fused steady step would take the normal ones)
    res = coupled_run(sc, start_s=None, end_s=None, solve_log=log, max_collapse_steps=8,
                      fused=False)  # fmt: skip
    by: dict[str, list[float]] = {}
    for dt, status in log:
        by.setdefault(status, []).append(dt)
    res["solve_by_status"] = {
        k: {
            "n": len(v),
            "first_s": v[0],  # a collapse's first step: no collapsed solve before it
            "min_s": min(v),
            "median_s": statistics.median(v),
            "max_s": max(v),
            "sum_s": sum(v),
        }
        for k, v in by.items()
    }
    return res


def _sumo_setup(args: argparse.Namespace, folder: Path) -> tuple[Any, Any, Any, Path, float]:
    from netsim.engine.model import compile_run
    from netsim.engine.run import default_cache_dir
    from netsim.scenario import load_scenario
    from netsim.traffic.sumo.network import build_network
    from netsim.traffic.sumo.routes import write_routes

    sc = load_scenario(DIRETTISSIMA)
    start, end = QUICK if args.quick else (None, None)
    model = compile_run(sc, start_s=start, end_s=end, power=False)
    network = build_network(sc.line, cache_dir=default_cache_dir())
    routes = folder / "routes.rou.xml"
    # each trip its own timed vehicle: SUMO alone has no adapter to insert a turned trip
    # when its unit has left (the coupled case runs the circulations' turns)
    write_routes(model.trips, network, sc.line, sc.rolling_stock, routes)
    return sc, model, network, routes, model.end_s


def case_sumo(args: argparse.Namespace) -> dict[str, Any]:
    from sumo_overhead import run_sumo_alone, sumo_args

    with tempfile.TemporaryDirectory(prefix="bench-sumo-") as tmp:
        _, model, network, routes, end = _sumo_setup(args, Path(tmp))
        argv = sumo_args(network, routes, begin_s=model.start_s, end_s=end, step_s=model.step_s)
        res = run_sumo_alone(argv, end_s=end)
    res["simulated_s"] = res["sim_end_s"] - model.start_s
    res["trains"] = len(model.trips)
    res["maxrss_mb"] = _maxrss_mb()
    return res


def case_sumo_ohw(args: argparse.Namespace) -> dict[str, Any]:
    from sumo_overhead import (
        check_outputs,
        net_with_internal_lanes,
        ohw_options,
        run_sumo_alone,
        sumo_args,
        write_overhead_wire,
    )

    with tempfile.TemporaryDirectory(prefix="bench-ohw-") as tmp:
        folder = Path(tmp)
        sc, model, network, routes, end = _sumo_setup(args, folder)
        ow = write_overhead_wire(sc, network, routes, folder)
        t = time.perf_counter()
        net = net_with_internal_lanes(network, folder)
        netconvert_s = time.perf_counter() - t
        argv = sumo_args(
            network,
            ow.routes_file,
            begin_s=model.start_s,
            end_s=end,
            step_s=model.step_s,
            additional=(ow.additional_file,),
            net_file=net,
        ) + ohw_options(folder)
        res = run_sumo_alone(argv, end_s=end, sample_every=300)
        res.update(check_outputs(folder))
    res["netconvert_internal_lanes_s"] = netconvert_s
    res["sections"] = len([s for s in ow.sections.values() if s])
    res["segments"] = sum(len(s) for s in ow.sections.values())
    res["simulated_s"] = res["sim_end_s"] - model.start_s
    res["trains"] = len(model.trips)
    res["maxrss_mb"] = _maxrss_mb()
    return res


CASES: dict[str, Callable[[argparse.Namespace], dict[str, Any]]] = {
    "coupled": case_coupled,
    "sumo": case_sumo,
    "sumo-ohw": case_sumo_ohw,
    "one-trip": case_one_trip,
    "metro": case_metro,
    "collapse": case_collapse,
}


# ---- the parent: run the cases, print them side by side --------------------------------
def run_case(name: str, quick: bool) -> dict[str, Any]:
    cmd = [sys.executable, __file__, "--case", name] + (["--quick"] if quick else [])
    t = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    res: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
    res["process_wall_s"] = time.perf_counter() - t
    res["loadavg"] = _loadavg()
    return res


def best_of(name: str, n: int, quick: bool, key: Callable[[dict[str, Any]], float]) -> dict:
    runs = [run_case(name, quick) for _ in range(n)]
    best = min(runs, key=key)
    best["repeats"] = [round(key(r), 4) for r in runs]
    return best


def _us(x: float) -> str:
    return f"{x * 1e6:9.1f}"


def report(r: dict[str, dict[str, Any]], quick: bool) -> None:
    c, s, o = r["coupled"], r["sumo"], r["sumo-ohw"]
    span = "07:00-09:00" if quick else "full day (05:45-24:30)"
    print(f"\n== direttissima.yaml, {span}, 1 s step, {c['trains']} trips ==")
    t = c["timers_s"]
    traffic = t["traffic.step"] + t["traffic.read"] + t["traffic.set_speed"]
    step_c = c["stepping_s"] / c["steps"]
    netsim_c = (c["stepping_s"] - traffic) / c["steps"]
    step_s = s["step_wall_s"] / s["steps"]
    step_o = o["step_wall_s"] / o["steps"]
    print(
        f"  coupled: setup {c['setup_s']:.2f} s "
        + "(" + ", ".join(f"{k} {v:.2f}" for k, v in c["setup_parts_s"].items()) + "), "
        f"stepping {c['stepping_s']:.1f} s for {c['steps']} steps "
        f"(mean {c['mean_running']:.1f}, max {c['max_running']} trains running), "
        f"summary {c['summary_s']:.2f} s, peak RSS {c['maxrss_mb']:.0f} MB"
    )  # fmt: skip
    wall = c["setup_s"] + c["stepping_s"]
    print(
        f"  real-time factor: {c['simulated_s'] / wall:,.0f}x including setup, "
        f"{c['simulated_s'] / c['stepping_s']:,.0f}x stepping only (target >= 3000x)"
    )
    print(f"  SUMO alone: {s['steps']} steps, mean {s['mean_running']:.1f} trains, "
          f"{s['simulated_s'] / (s['step_wall_s'] + s['start_s']):,.0f}x real time, "
          f"peak RSS {s['maxrss_mb']:.0f} MB")  # fmt: skip
    print(f"  SUMO + overhead wire: {o['steps']} steps, {o['sections']} sections, "
          f"{o['segments']} segments, mean {o['mean_running']:.1f} trains, "
          f"{o['simulated_s'] / (o['step_wall_s'] + o['start_s']):,.0f}x real time; "
          f"outputs: substations {o['substations_output_bytes']} B, tripinfo "
          f"{o['tripinfo_output_bytes']} B, elecHybrid consumed "
          f"{o.get('elechybrid_total_consumed_wh', 0) / 1e3:,.0f} kWh, regenerated "
          f"{o.get('elechybrid_total_regenerated_wh', 0) / 1e3:,.0f} kWh; sampled "
          f"{o['sampled_under_wire']}/{o['sampled_vehicle_steps']} vehicle-steps "
          f"under the wire")  # fmt: skip
    print("\n  per step (µs)                    µs/step   ratio to SUMO alone")
    rows = [
        ("SUMO alone (simulationStep)", step_s),
        ("SUMO + overhead-wire model", step_o),
        ("netsim coupled step", step_c),
        ("  of it traffic.step/read/set", traffic / c["steps"]),
        ("    of it libsumo.simulationStep", t["libsumo.simulationStep"] / c["steps"]),
        ("  of it netsim (physics+power+glue)", netsim_c),
        ("    of it solver.solve", t.get("solver.solve", 0.0) / c["steps"]),
        ("    of it solver.resume", t.get("solver.resume", 0.0) / c["steps"]),
        ("    of it the steady step's call", t.get("steady_step", 0.0) / c["steps"]),
    ]
    for label, v in rows:
        print(f"  {label:34s} {_us(v)}   {v / step_s:6.2f}")
    print("  per running train and step (µs; the runs do not have the same trains running):")
    for label, v, n in (
        ("SUMO alone", step_s, s["mean_running"]),
        ("SUMO + overhead-wire model", step_o, o["mean_running"]),
        ("netsim coupled step", step_c, c["mean_running"]),
    ):
        print(f"  {label:34s} {_us(v / n)}   (mean {n:.1f} trains running)")
    print(
        f"  netsim share / traffic share: {netsim_c * c['steps'] / traffic:.2f} "
        "(target <= 1: netsim costs no more than SUMO's share)"
    )
    print(f"  netsim coupled / SUMO overhead-wire: {step_c / step_o:.2f} (claim: < 1)")

    one = r["one-trip"]
    print(f"\n== one ETR1000 Firenze -> Roma ({one['trip']}), coupled ==")
    print(
        f"  stepping {one['stepping_s']:.2f} s (best of {len(one['repeats'])}: "
        f"{one['repeats']}), {one['steps']} steps, {one['stepping_s'] / one['steps'] * 1e6:.0f} "
        f"µs/step (target <= 0.5 s; seed 000: 5 s); setup {one['setup_s']:.2f} s "
        f"({', '.join(f'{k} {v:.2f}' for k, v in one['setup_parts_s'].items())})"
    )
    load = one.get("first_train_steps_s")  # absent from runs saved before session 13
    traffic_s = sum(v for k, v in one["timers_s"].items() if k.startswith("traffic."))
    if load is not None:
        print(
            f"  of the stepping: the first two steps with the train {load:.2f} s; the traffic "
            f"adapter with SUMO's step {traffic_s:.2f} s; the rest "
            f"{one['stepping_s'] - load - traffic_s:.2f} s"
        )
    kernels = one["setup_parts_s"].get("kernels_load")  # since session 14, in the setup
    if kernels is not None:
        print(
            f"  numba started and the step's kernels loaded before the first step (setup, "
            f"kernels_load): {kernels:.2f} s; stepping with it {one['stepping_s'] + kernels:.2f} s"
        )

    m = r["metro"]
    w = m["window"]
    hh = int(m["peak"]["from_s"] // 3600)
    mm = int(m["peak"]["from_s"] % 3600 // 60)
    print(f"\n== metro-750v.yaml peak hour from {hh:02d}:{mm:02d} (0.5 s step), coupled ==")
    wt = w["timers_s"]
    wtraffic = wt["traffic.step"] + wt["traffic.read"] + wt["traffic.set_speed"]
    print(
        f"  {w['steps']} steps in {w['wall_s']:.1f} s: {3600.0 / w['wall_s']:,.0f}x real time "
        f"(mean {w['mean_running']:.1f} trains running, timetable "
        f"{m['peak']['timetable_mean_running']:.1f}); "
        f"per step {w['wall_s'] / w['steps'] * 1e6:.0f} µs, "
        f"of it traffic {wtraffic / w['steps'] * 1e6:.0f}, solver "
        f"{wt.get('solver.solve', 0) / w['steps'] * 1e6:.0f}, the steady step's call "
        f"{wt.get('steady_step', 0) / w['steps'] * 1e6:.0f}; peak RSS {m['maxrss_mb']:.0f} MB"
    )

    k = r["collapse"]
    print("\n== weak supply (tiny.yaml, SSE_B out, 0.25 ohm/km, 12 MW train), solve times ==")
    print(f"  collapse steps {k['collapse_steps']} of {k['steps']}")
    st = k["solve_by_status"]
    for status, v in sorted(st.items()):
        print(
            f"  {status:18s} n={v['n']:5d}  min {v['min_s'] * 1e3:8.2f} ms  median "
            f"{v['median_s'] * 1e3:8.2f} ms  max {v['max_s'] * 1e3:8.2f} ms"
            + (f"  first {v['first_s'] * 1e3:.2f} ms" if "first_s" in v else "")
        )
    if "voltage_collapse" in st:  # the target's measure: against the coupled run's mean step
        v, day = st["voltage_collapse"], step_c
        print(f"  collapsing solve / direttissima's mean coupled step ({day * 1e6:.0f} µs): median "
              f"{v['median_s'] / day:.1f}, first {v.get('first_s', v['max_s']) / day:.1f} "
              "(target <= ~10)")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="07:00-09:00 for the day cases")
    ap.add_argument("--case", choices=sorted(CASES), help="run one case, print its JSON")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of the short cases")
    ap.add_argument("--json", type=Path, help="also write every result here")
    ap.add_argument("--report", type=Path, help="print the report of a --json file again")
    a = ap.parse_args()
    if a.case:
        print(json.dumps(CASES[a.case](a)))
        return
    if a.report:
        saved = json.loads(a.report.read_text())
        report(saved["results"], saved["quick"])
        return
    print(f"load average at start: {_loadavg()}")
    run_case("sumo", True)  # warm: network cache, numba cache, page cache (not reported)
    r: dict[str, dict[str, Any]] = {}

    def save() -> None:
        if a.json:
            a.json.write_text(json.dumps({"quick": a.quick, "results": r}, indent=1))

    r["coupled"] = run_case("coupled", a.quick)
    save()
    r["sumo"] = best_of("sumo", 2 if not a.quick else a.repeat, a.quick,
                        lambda x: x["step_wall_s"])  # fmt: skip
    r["sumo-ohw"] = best_of("sumo-ohw", 1 if not a.quick else a.repeat, a.quick,
                            lambda x: x["step_wall_s"])  # fmt: skip
    r["one-trip"] = best_of("one-trip", a.repeat, a.quick, lambda x: x["stepping_s"])
    r["metro"] = run_case("metro", a.quick)
    save()
    r["collapse"] = best_of("collapse", a.repeat, a.quick, lambda x: x["stepping_s"])
    save()
    report(r, a.quick)
    print(f"\nload average at the end: {_loadavg()} (per case: "
          + ", ".join(f"{k} {v['loadavg'][0]}" for k, v in r.items()) + ")")  # fmt: skip


if __name__ == "__main__":
    main()
