"""The SUMO network of a line: built by real netconvert, cached, faithful to the line."""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from netsim.scenario.load import load_scenario
from netsim.scenario.model import Scenario
from netsim.traffic.sumo import SumoNetwork, build_network
from netsim.traffic.sumo import network as network_module
from netsim.traffic.sumo.geometry import elevation_m

from .conftest import REPO

pytestmark = pytest.mark.sumo


def tiny_elevation_m(x: float) -> float:
    """tiny.yaml by hand: level to 3 km, +8 ‰ to 6 km, −5 ‰ to 8 km, level after."""
    if x <= 3000:
        return 0.0
    if x <= 6000:
        return 0.008 * (x - 3000)
    if x <= 8000:
        return 24.0 - 0.005 * (x - 6000)
    return 14.0


def test_second_build_reuses_the_cache(
    tiny: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    runs: list[Path] = []
    real = network_module._run_netconvert

    def counting(folder: Path) -> None:
        runs.append(folder)
        real(folder)

    monkeypatch.setattr(network_module, "_run_netconvert", counting)
    first = build_network(tiny.line, cache_dir=tmp_path)
    mtime = first.net_file.stat().st_mtime_ns
    second = build_network(tiny.line, cache_dir=tmp_path)
    assert len(runs) == 1
    assert second.net_file == first.net_file
    assert second.net_file.stat().st_mtime_ns == mtime
    assert first.net_file.parent.parent == tmp_path
    assert len(first.net_file.parent.name) == 64  # sha256
    other = tiny.line.model_copy(update={"length_m": 10_500.0})
    assert build_network(other, cache_dir=tmp_path).net_file != first.net_file
    assert len(runs) == 2


def test_netconvert_failure_names_the_step(
    tiny: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(network_module, "_NETCONVERT_OPTIONS", ("--no-such-option", "1"))
    with pytest.raises(RuntimeError, match="netconvert failed"):
        build_network(tiny.line, cache_dir=tmp_path)
    assert not any(p.name.endswith(".net.xml") for p in tmp_path.rglob("*"))


def test_edges_cover_every_track(tiny: Scenario, tiny_network: SumoNetwork) -> None:
    assert tiny_network.tracks == ("1", "2")
    assert set(tiny_network.routes) == {(0, 1), (1, -1)}
    for (track, direction), chain in tiny_network.routes.items():
        spans = [tiny_network.edges[e] for e in chain]
        assert all(e.track == track and e.direction == direction for e in spans)
        ends = [spans[0].from_m] + [e.to_m for e in spans]
        expected = [0.0, tiny.line.length_m][::direction]
        assert (ends[0], ends[-1]) == tuple(expected)
        assert all(a.to_m == b.from_m for a, b in itertools.pairwise(spans))
        assert all(direction * (e.to_m - e.from_m) > 0 for e in spans)


def _lanes(network: SumoNetwork) -> dict[str, ET.Element]:
    root = ET.parse(network.net_file).getroot()
    return {lane.get("id", ""): lane for lane in root.iter("lane")}


def test_net_lanes_match_the_spans(tiny_network: SumoNetwork) -> None:
    lanes = _lanes(tiny_network)
    root = ET.parse(tiny_network.net_file).getroot()
    distance = {e.get("id"): float(e.get("distance", "0")) for e in root.iter("edge")}
    for edge in tiny_network.edges.values():
        lane = lanes[f"{edge.id}_0"]
        assert float(lane.get("length", "nan")) == pytest.approx(edge.length_m, abs=0.01)
        assert distance[edge.id] == pytest.approx(edge.direction * edge.from_m)
        limit_kmh = 120.0 if edge.from_m in (4500, 5200) and edge.length_m == 700 else 140.0
        assert float(lane.get("speed", "nan")) == pytest.approx(limit_kmh / 3.6, abs=0.01)
    signals = sorted(
        float(j.get("x", "nan"))
        for j in root.iter("junction")
        if j.get("type") == "rail_signal" and j.get("id", "").startswith("n0_")
    )
    assert signals == [2000.0, 4000.0, 6000.0, 8000.0]


def test_elevation_follows_the_gradients(tiny_network: SumoNetwork) -> None:
    root = ET.parse(tiny_network.net_file).getroot()
    points = 0
    for junction in root.iter("junction"):
        if junction.get("type") == "internal":
            continue
        x, z = float(junction.get("x", "nan")), float(junction.get("z", "0"))
        assert z == pytest.approx(tiny_elevation_m(x), abs=1e-3)
        points += 1
    for lane in _lanes(tiny_network).values():
        for point in lane.get("shape", "").split():
            x, _, *z = (float(c) for c in point.split(","))
            assert (z[0] if z else 0.0) == pytest.approx(tiny_elevation_m(x), abs=1e-3)
            points += 1
    assert points > 30
    xs = np.linspace(0.0, 10_000.0, 101)
    expected = [tiny_elevation_m(float(x)) for x in xs]
    assert elevation_m(load_scenario(REPO / "timetables/tiny.yaml").line, xs) == pytest.approx(
        expected
    )


def test_stops_sit_at_the_platform_stop_points(tiny_network: SumoNetwork) -> None:
    root = ET.parse(tiny_network.additional_file).getroot()
    stops = {s.get("id"): s for s in root.iter("trainStop")}
    assert len(stops) == 4
    expected = {("ALPHA", "1"): 400.0, ("ALPHA", "2"): 200.0, ("BETA", "1"): 9800.0}
    expected[("BETA", "2")] = 9600.0
    for (station, track), chainage in expected.items():
        place = tiny_network.stop(station, track)
        assert place.chainage_m == chainage
        xml = stops[tiny_network.stop_id(station, track)]
        edge = tiny_network.edges[xml.get("lane", "")[:-2]]
        end = float(xml.get("endPos", "nan"))
        assert edge.from_m + edge.direction * end == pytest.approx(chainage)
        assert end - float(xml.get("startPos", "nan")) == pytest.approx(250.0)


@pytest.mark.slow
def test_shipped_lines_build(tmp_path: Path) -> None:
    for name in ("direttissima.yaml", "metro-750v.yaml", "kiss-3kv.yaml"):
        line = load_scenario(REPO / "timetables" / name).line
        network = build_network(line, cache_dir=tmp_path)
        assert network.net_file.is_file()
        assert network.additional_file.is_file()
        for chain in network.routes.values():
            spans = [network.edges[e] for e in chain]
            assert sorted((spans[0].from_m, spans[-1].to_m)) == [0.0, line.length_m]
