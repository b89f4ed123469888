"""Shared helpers of the engine tests: scenario variants and the in-memory traffic twin."""

from __future__ import annotations

import copy
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from ruamel.yaml import YAML

from netsim.engine.model import RunModel
from netsim.engine.run import RunOptions, RunResult, run_scenario
from netsim.scenario import Scenario, load_scenario
from netsim.traffic.sumo.adapter import Traffic
from netsim.traffic.sumo.fake import FakeTraffic
from netsim.traffic.sumo.network import build_network
from netsim.traffic.sumo.routes import VehicleInfo, write_routes

REPO = Path(__file__).resolve().parents[2]


def fake_traffic(
    model: RunModel, *, cache_dir: Path, work_dir: Path, seed: int
) -> tuple[Traffic, dict[str, VehicleInfo]]:
    """The real network and routes (netconvert, cached), traffic by the in-memory twin."""
    sc = model.scenario
    network = build_network(sc.line, cache_dir=cache_dir)
    vehicles = write_routes(
        model.trips,
        network,
        sc.line,
        sc.rolling_stock,
        work_dir / "routes.rou.xml",
        turns=model.turns,
    )
    return FakeTraffic(vehicles, begin_s=model.start_s, step_s=model.step_s), vehicles


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("sumo-cache")


def tiny_data() -> dict[str, Any]:
    yaml = YAML(typ="safe", pure=True)
    data: dict[str, Any] = yaml.load((REPO / "timetables" / "tiny.yaml").read_text())
    return data


def scenario_from(data: dict[str, Any], tmp_path: Path, name: str = "variant") -> Scenario:
    """Write ``data`` as a scenario file and load it through the real loader."""
    yaml = YAML(typ="safe", pure=True)
    buf = io.StringIO()
    yaml.dump(data, buf)
    path = tmp_path / f"{name}.yaml"
    path.write_text(buf.getvalue())
    return load_scenario(path)


Runner = Callable[..., RunResult]


@pytest.fixture
def run_fake(cache_dir: Path) -> Runner:
    """Run a scenario with the in-memory traffic twin."""

    def run(scenario: Scenario | Path | str, sinks: Any = (), **options: Any) -> RunResult:
        opts = RunOptions(cache_dir=cache_dir, **options)
        return run_scenario(scenario, opts, sinks=sinks, traffic_factory=fake_traffic)

    return run


@pytest.fixture
def run_sumo(cache_dir: Path) -> Runner:
    """Run a scenario with real SUMO (libsumo)."""

    def run(scenario: Scenario | Path | str, sinks: Any = (), **options: Any) -> RunResult:
        return run_scenario(scenario, RunOptions(cache_dir=cache_dir, **options), sinks=sinks)

    return run


def dense_with_delay() -> dict[str, Any]:
    """Three up trains two minutes apart; the first is held six minutes at GAMMA (5 km)."""
    data = tiny_data()
    data["line"]["stations"].insert(1, {"id": "GAMMA", "name": "Gamma", "chainage_m": 5000})
    up = data["timetable"]["services"][0]
    services = []
    for k, (dep, extra) in enumerate((("08:01", 360), ("08:03", 0), ("08:05", 0))):
        s = copy.deepcopy(up)
        s["id"] = f"T10{2 * k + 1}"
        s["route"] = ["ALPHA", "GAMMA", "BETA"]
        s["departure"] = dep
        start = int(dep[:2]) * 60 + int(dep[3:])

        def t(minutes: int, start: int = start) -> str:
            return f"{(start + minutes) // 60:02d}:{(start + minutes) % 60:02d}"

        s["stops"] = [
            {"station": "ALPHA", "departure": dep},
            {"station": "GAMMA", "arrival": t(3), "departure": t(4 + extra // 60)},
            {"station": "BETA", "arrival": t(9 + extra // 60)},
        ]
        services.append(s)
    data["timetable"]["services"] = services
    data["simulation"]["end"] = "08:40"
    return data
