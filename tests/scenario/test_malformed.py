"""Malformed scenarios: every one gets exit 2 from the real CLI and a message naming the field.

Each case starts from the valid ``timetables/tiny.yaml`` and breaks one thing.
"""

from __future__ import annotations

import copy
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from ruamel.yaml import YAML

from tests.conftest import REPO, CliRunner

Data = dict[str, Any]


def _tiny() -> Data:
    data: Data = YAML(typ="safe").load((REPO / "timetables" / "tiny.yaml").read_text())
    return data


def _dump(data: Data) -> str:
    buf = io.StringIO()
    YAML(typ="safe").dump(data, buf)
    return buf.getvalue()


def _set(path: str, value: Any) -> Callable[[Data], None]:
    """Mutation that sets a dotted path (``a.b[2].c``) to ``value``."""

    def apply(data: Data) -> None:
        node: Any = data
        parts = path.replace("]", "").replace("[", ".").split(".")
        for part in parts[:-1]:
            node = node[int(part)] if part.isdigit() else node[part]
        last = parts[-1]
        if last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value

    return apply


def _delete(path: str) -> Callable[[Data], None]:
    def apply(data: Data) -> None:
        node: Any = data
        parts = path.replace("]", "").replace("[", ".").split(".")
        for part in parts[:-1]:
            node = node[int(part)] if part.isdigit() else node[part]
        del node[parts[-1]]

    return apply


EMU = "rolling_stock.emu"

# (case id, mutation, text that the message must contain: the field path)
CASES: list[tuple[str, Callable[[Data], None], str]] = [
    ("mass-as-string", _set(f"{EMU}.tare_mass_t", "180 t"), f"{EMU}.tare_mass_t"),
    ("mass-negative", _set(f"{EMU}.tare_mass_t", -5), f"{EMU}.tare_mass_t"),
    ("missing-length", _delete(f"{EMU}.length_m"), f"{EMU}.length_m"),
    ("unknown-field-typo", _set(f"{EMU}.max_sped_kmh", 160), f"{EMU}.max_sped_kmh"),
    (
        "effort-speeds-decrease",
        _set(f"{EMU}.traction.effort.speed_kmh", [0, 80, 70, 160]),
        f"{EMU}.traction.effort",
    ),
    (
        "effort-columns-differ",
        _set(f"{EMU}.traction.effort.force_kn", [200, 200, 144]),
        f"{EMU}.traction.effort",
    ),
    (
        "effort-negative",
        _set(f"{EMU}.traction.effort.force_kn", [200, -1, 144, 90]),
        f"{EMU}.traction.effort",
    ),
    (
        "effort-short-of-vmax",
        _set(f"{EMU}.traction.effort.speed_kmh", [0, 60, 100, 150]),
        f"{EMU}",
    ),
    ("rotating-mass-below-one", _set(f"{EMU}.rotating_mass_factor", 0.95), "rotating_mass_factor"),
    ("adhesion-unknown-model", _set(f"{EMU}.adhesion", {"model": "magic"}), f"{EMU}.adhesion"),
    (
        "adhesion-muller-missing-k",
        _set(f"{EMU}.adhesion", {"model": "muller", "mu0": 0.3}),
        f"{EMU}.adhesion.k_per_kmh",
    ),
    ("blending-unknown", _set(f"{EMU}.braking.blending", "whatever"), f"{EMU}.braking.blending"),
    ("efficiency-above-one", _set(f"{EMU}.efficiency.mechanical", 1.2), "efficiency.mechanical"),
    (
        "regen-voltage-below-nominal",
        _set(f"{EMU}.max_regen_voltage_v", 2500),
        "max_regen_voltage_v",
    ),
    ("rolling-stock-not-mapping", _set("rolling_stock", ["emu"]), "rolling_stock"),
    (
        "negative-catenary-resistance",
        _set("power_supply.conductors[0].catenary_resistance_ohm_per_km", -0.05),
        "power_supply.conductors[0].catenary_resistance_ohm_per_km",
    ),
    (
        "negative-rail-resistance",
        _set("power_supply.conductors[1].rail_resistance_ohm_per_km", -1),
        "power_supply.conductors[1].rail_resistance_ohm_per_km",
    ),
    (
        "substation-unknown-track",
        _set("power_supply.substations[0].tracks", ["1", "9"]),
        "power_supply.substations[0].tracks[1]",
    ),
    (
        "substation-beyond-line",
        _set("power_supply.substations[1].chainage_m", 12000),
        "power_supply.substations[1].chainage_m",
    ),
    (
        "inverter-threshold-on-a-diode",
        _set("power_supply.substations[0].inverter_voltage_v", 3700),
        "power_supply.substations[0]",
    ),
    (
        "substation-type-unknown",
        _set("power_supply.substations[0].type", "thyristor"),
        "power_supply.substations[0].type",
    ),
    (
        "duplicate-substation-id",
        _set("power_supply.substations[1].id", "SSE_A"),
        "power_supply.substations[1].id",
    ),
    (
        "track-without-conductor",
        lambda d: d["power_supply"]["conductors"].pop(),
        "power_supply.conductors",
    ),
    (
        "stations-out-of-order",
        _set("line.stations[1].chainage_m", 100),
        "line.stations[1].chainage_m",
    ),
    ("duplicate-station-id", _set("line.stations[1].id", "ALPHA"), "line.stations[1].id"),
    ("gradient-range-reversed", _set("line.gradients[0].to_m", 2000), "line.gradients[0]"),
    ("gradients-overlap", _set("line.gradients[1].from_m", 5000), "line.gradients[1].from_m"),
    ("speed-limits-gap", _set("line.speed_limits[0].to_m", 9000), "line.speed_limits"),
    (
        "signals-both-ways",
        _set("line.signals", {"block_length_m": 2000, "positions_m": {"1": [1000]}}),
        "line.signals",
    ),
    (
        "crossover-unknown-track",
        _set("line.crossovers[0].to_track", "7"),
        "line.crossovers[0].to_track",
    ),
    (
        "platform-unknown-track",
        _set("line.stations[0].platforms[0].track", "X"),
        "line.stations[0].platforms[0].track",
    ),
    (
        "service-unknown-rolling-stock",
        _set("timetable.services[0].rolling_stock", "ice"),
        "timetable.services[0].rolling_stock",
    ),
    (
        "service-unknown-station",
        _set("timetable.services[0].route", ["ALPHA", "GAMMA"]),
        "timetable.services[0].route[1]",
    ),
    (
        "service-bad-time",
        _set("timetable.services[0].departure", "25:99"),
        "timetable.services[0].departure",
    ),
    (
        "stop-times-decrease",
        _set("timetable.services[0].stops[1].arrival", "07:59"),
        "timetable.services[0].stops[1].arrival",
    ),
    (
        "stop-not-on-route",
        _set("timetable.services[1].stops[1].station", "GAMMA"),
        "timetable.services[1].stops[1].station",
    ),
    (
        "track-direction-mismatch",
        _set("timetable.services[0].track", "2"),
        "timetable.services[0].track",
    ),
    (
        "circulation-unknown-service",
        _set("timetable.circulations", [{"id": "C1", "services": ["T101", "T999"]}]),
        "timetable.circulations[0].services[1]",
    ),
    (
        "circulation-too-tight",
        _set(
            "timetable.circulations",
            [{"id": "C1", "services": ["T202", "T101"], "min_turnaround_s": 300}],
        ),
        "timetable.circulations[0].services[1]",
    ),
    ("simulation-end-before-start", _set("simulation.end", "07:00"), "simulation"),
    ("missing-power-supply", _delete("power_supply"), "power_supply"),
    ("wrong-type-list-for-mapping", _set("line.electrification", [3000]), "line.electrification"),
]


@pytest.mark.parametrize(("case", "mutate", "field"), CASES, ids=[c[0] for c in CASES])
def test_malformed_scenario_is_rejected(
    case: str, mutate: Callable[[Data], None], field: str, tmp_path: Path, run_cli: CliRunner
) -> None:
    data = copy.deepcopy(_tiny())
    mutate(data)
    path = tmp_path / f"{case}.yaml"
    path.write_text(_dump(data))
    res = run_cli("validate", str(path))
    assert res.code == 2, res.out + res.err
    assert "Traceback" not in res.err
    assert str(path) in res.err
    assert field in res.err, res.err


def test_distinct_cases() -> None:
    assert len(CASES) >= 30
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize(
    ("name", "text", "expected"),
    [
        ("unreadable.yaml", "name: [unclosed\n", "not valid YAML"),
        ("duplicate-key.yaml", "name: a\nname: b\n", "not valid YAML"),
        ("scalar.yaml", "just a string\n", "expected a mapping"),
        ("missing-include.yaml", "name: x\ninclude: [nothere.yaml]\n", "include[0]"),
        ("self-include.yaml", "name: x\ninclude: [self-include.yaml]\n", "cycle"),
    ],
)
def test_unreadable_files(
    name: str, text: str, expected: str, tmp_path: Path, run_cli: CliRunner
) -> None:
    path = tmp_path / name
    path.write_text(text)
    res = run_cli("validate", str(path))
    assert res.code == 2
    assert "Traceback" not in res.err
    assert expected in res.err, res.err


def test_missing_file(run_cli: CliRunner, tmp_path: Path) -> None:
    res = run_cli("validate", str(tmp_path / "absent.yaml"))
    assert res.code == 2
    assert "file not found" in res.err


def _bomb() -> str:
    lines = ["a0: &a0 [" + ", ".join(['"lol"'] * 9) + "]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("name", "text", "expected"),
    [
        ("bomb.yaml", _bomb(), "aliases expand to more than"),
        ("deep-flow.yaml", "name: " + "[" * 1000 + "]" * 1000 + "\n", "nested deeper than"),
        (
            "deep-block.yaml",
            "".join("  " * i + f"k{i}:\n" for i in range(1000)) + "  " * 1000 + "x\n",
            "nested deeper than",
        ),
        ("broken.json", '{"name": "x",\n "line": [1, 2\n}\n', "broken.json:3: not valid JSON"),
    ],
)
def test_hostile_yaml_is_a_clean_refusal(
    name: str, text: str, expected: str, tmp_path: Path, run_cli: CliRunner
) -> None:
    path = tmp_path / name
    path.write_text(text)
    res = run_cli("validate", str(path), timeout=30)
    assert res.code == 2
    assert "Traceback" not in res.err
    assert expected in res.err, res.err
    assert len(res.err.splitlines()) == 1


def test_error_list_is_capped(tmp_path: Path, run_cli: CliRunner) -> None:
    from netsim.errors import MAX_REPORTED

    data = copy.deepcopy(_tiny())
    bad = {"departure": "08:61", "stops": [{"station": "ALPHA", "departure": "08:61"}]}
    services = data["timetable"]["services"]
    services += [{**services[0], **bad, "id": f"B{k}"} for k in range(300)]
    path = tmp_path / "many.yaml"
    path.write_text(_dump(data))
    res = run_cli("validate", str(path))
    assert res.code == 2
    lines = res.err.splitlines()
    # two bad times in each of the 300 copies: MAX_REPORTED printed, the rest counted
    assert len(lines) == MAX_REPORTED + 1
    assert all("08:61" in line for line in lines[:-1])
    assert lines[-1] == f"… and {600 - MAX_REPORTED:,} more"
