"""A whole run from a scenario file: compile, build the SUMO network, step, summarise.

Used by ``netsim run`` (and later by the service and the sweeps)."""

from __future__ import annotations

import json
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.engine.loop import Control, Engine
from netsim.engine.model import RunModel, compile_run
from netsim.engine.sinks import ParquetSink, RunOutcome, Sink
from netsim.engine.summary import build_summary
from netsim.errors import InputError
from netsim.scenario import Scenario, load_scenario
from netsim.traffic.sumo.adapter import Traffic
from netsim.traffic.sumo.routes import VehicleInfo

#: (model, cache_dir=, work_dir=, seed=) -> (traffic, vehicles by id): SUMO or a twin
TrafficFactory = Callable[..., tuple[Traffic, dict[str, VehicleInfo]]]
#: the compiled model -> (more sinks, the between-steps control or None)
Attach = Callable[[RunModel], tuple[Sequence[Sink], Control | None]]

__all__ = [
    "Attach",
    "RunOptions",
    "RunResult",
    "TrafficFactory",
    "default_cache_dir",
    "recording_sink",
    "run_model",
    "run_scenario",
]


def default_cache_dir() -> Path:
    """Where built SUMO networks are kept (``NETSIM_CACHE`` or the user cache folder)."""
    env = os.environ.get("NETSIM_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "netsim"


@dataclass(frozen=True)
class RunOptions:
    start_s: float | None = None
    end_s: float | None = None
    step_s: float | None = None
    power: bool = True
    out_dir: Path | None = None
    cache_dir: Path | None = None
    profile_every_s: float = 60.0
    profile_spacing_m: float = 500.0
    solver_method: str = "auto"
    seed: int = 42
    rrd: Path | None = None  # a Rerun recording of the run (netsim.service.recording)


@dataclass
class RunResult:
    engine: Engine
    outcome: RunOutcome
    summary: dict[str, Any]
    wall_time_s: float
    setup_s: float
    #: a signal (SIGINT, SIGTERM) that came after the last step, while the results were
    #: being written: held until they were (the outcome is the run's, the results complete)
    late_signal: str | None = None


def sumo_traffic(
    model: RunModel, *, cache_dir: Path, work_dir: Path, seed: int
) -> tuple[Traffic, dict[str, VehicleInfo]]:
    """Build (or reuse) the SUMO network of the scenario's line, write the vehicles' routes
    and start libsumo; returns the traffic and the routes by vehicle id."""
    from netsim.traffic.sumo.adapter import SumoTraffic
    from netsim.traffic.sumo.network import build_network
    from netsim.traffic.sumo.routes import write_routes

    sc = model.scenario
    network = build_network(sc.line, cache_dir=cache_dir)
    routes = work_dir / "routes.rou.xml"
    vehicles = write_routes(
        model.trips, network, sc.line, sc.rolling_stock, routes, turns=model.turns
    )
    traffic = SumoTraffic(
        network,
        routes,
        begin_s=model.start_s,
        end_s=model.end_s,
        step_s=model.step_s,
        seed=seed,
        vehicles=vehicles,
    )
    return traffic, vehicles


def recording_sink(path: Path) -> Sink:
    """The Rerun recorder sink writing ``path`` (imports Rerun: only when asked for)."""
    from netsim.service.recording import RecordingSink
    from netsim.service.rerun_recorder import RerunRecorder

    try:
        return RecordingSink(RerunRecorder(path))
    except OSError as exc:
        raise InputError.single(None, "--rrd", f"cannot write {path}: {exc.strerror}") from None


def run_model(
    model: RunModel,
    traffic: Traffic,
    vehicles: Mapping[str, VehicleInfo],
    options: RunOptions,
    *,
    sinks: Sequence[Sink] = (),
    progress: Callable[[Engine], None] | None = None,
    setup_s: float = 0.0,
    control: Control | None = None,
) -> RunResult:
    all_sinks = list(sinks)
    if options.out_dir is not None:
        all_sinks.insert(0, ParquetSink(options.out_dir))
    if options.rrd is not None:
        all_sinks.append(recording_sink(options.rrd))
    engine = Engine(
        model,
        traffic,
        vehicles,
        sinks=all_sinks,
        profile_every_s=options.profile_every_s,
        profile_spacing_m=options.profile_spacing_m,
        solver_method=options.solver_method,
    )
    t0 = time.perf_counter()
    done: dict[str, Any] = {}

    def write_summary(outcome: RunOutcome) -> None:
        # after the sinks, a signal held until it is written (``Engine.run``)
        done["wall"] = wall = time.perf_counter() - t0
        done["summary"] = summary = build_summary(engine, outcome, wall_time_s=wall + setup_s)
        summary["setup_s"] = round(setup_s, 3)
        if options.out_dir is not None:
            options.out_dir.mkdir(parents=True, exist_ok=True)
            path = options.out_dir / "summary.json"
            path.write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")

    outcome = engine.run(progress=progress, control=control, finish=write_summary)
    summary, wall = done["summary"], done["wall"]
    return RunResult(engine, outcome, summary, wall, setup_s, engine.late_signal)


def run_scenario(
    scenario: Scenario | str | Path,
    options: RunOptions = RunOptions(),
    *,
    sinks: Sequence[Sink] = (),
    progress: Callable[[Engine], None] | None = None,
    traffic_factory: TrafficFactory | None = None,
    source: str | None = None,
    attach: Attach | None = None,
) -> RunResult:
    """Run a scenario with real SUMO (or ``traffic_factory``'s traffic); ``source`` names
    the scenario's file in errors (default: the path given); ``attach(model)`` gives more
    sinks and the between-steps control once the model is compiled (the service)."""
    t0 = time.perf_counter()
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if source is None and not isinstance(scenario, Scenario):
        source = str(scenario)
    model = compile_run(
        sc, start_s=options.start_s, end_s=options.end_s, step_s=options.step_s,
        power=options.power, source=source,
    )  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="netsim-run-") as tmp:
        work = Path(tmp)
        cache = options.cache_dir or default_cache_dir()
        factory = traffic_factory or sumo_traffic
        traffic, vehicles = factory(model, cache_dir=cache, work_dir=work, seed=options.seed)
        control = None
        if attach is not None:
            more, control = attach(model)
            sinks = [*sinks, *more]
        setup = time.perf_counter() - t0
        return run_model(
            model, traffic, vehicles, options, sinks=sinks, progress=progress, setup_s=setup,
            control=control,
        )  # fmt: skip
