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


def _merge(path: str, values: Data) -> Callable[[Data], None]:
    """Mutation that adds ``values`` to the mapping at a dotted path."""

    def apply(data: Data) -> None:
        node: Any = data
        for part in path.split("."):
            node = node[part]
        node.update(values)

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
NAN, INF = float("nan"), float("inf")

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
    # non-finite and absurd numbers (netsim.quantities): exit 2 naming the field
    ("line-length-infinite", _set("line.length_m", INF), "line.length_m: expected a finite number"),
    ("line-length-absurd", _set("line.length_m", 1e12), "line.length_m: must be <= 5000000"),
    (
        "speed-limit-to-infinity",
        _set("line.speed_limits[0].to_m", INF),
        "line.speed_limits[0].to_m: expected a finite number, got inf",
    ),
    ("mass-nan", _set(f"{EMU}.tare_mass_t", NAN), f"{EMU}.tare_mass_t: expected a finite number"),
    ("mass-absurd", _set(f"{EMU}.tare_mass_t", 1e300), f"{EMU}.tare_mass_t: must be <= 50000"),
    (
        "effort-table-nan",
        _set(f"{EMU}.traction.effort.force_kn", [200, NAN, 144, 90]),
        f"{EMU}.traction.effort.force_kn[1]: expected a finite number",
    ),
    (
        "platform-stop-nan",
        _set("line.stations[0].platforms[0].stop_position_m", NAN),
        "line.stations[0].platforms[0].stop_position_m: expected a finite number",
    ),
    (
        "nominal-voltage-absurd",
        _set("line.electrification.nominal_voltage_v", 3e6),
        "line.electrification.nominal_voltage_v: must be <= 50000",
    ),
    (
        "headway-too-short",
        _set("timetable.services[0].repeat", {"every_min": 1e-6, "until": "09:00"}),
        "timetable.services[0].repeat.every_min: must be >= 0.5",
    ),
    ("step-too-small", _set("simulation.step_s", 1e-9), "simulation.step_s: must be >= 0.01"),
    ("step-too-large", _set("simulation.step_s", 11), "simulation.step_s: must be <= 10"),
    # contradictory limits (checks across fields)
    (
        "min-voltage-above-max",
        _merge("power_supply", {"min_voltage_v": 3950, "max_voltage_v": 3900}),
        "power_supply.min_voltage_v: must be below the nominal 3000 V",
    ),
    (
        "first-stop-departure-differs",
        _set("timetable.services[0].stops[0].departure", "08:03"),
        "timetable.services[0].stops[0].departure: the first station's departure (08:03:00)",
    ),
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


# (case id, mutation, texts the warning must contain): the scenario still runs (exit 0)
WARNINGS: list[tuple[str, Callable[[Data], None], list[str]]] = [
    (
        "services-outside-the-window",
        _merge("simulation", {"start": "10:00", "end": "11:00"}),
        [
            "timetable.services[0]: service 'T101' never runs: it departs at 08:01:00, "
            "outside the simulated window 10:00:00–11:00:00",
            "service 'T202' never runs",
        ],
    ),
    (
        "repeated-service-outside-the-window",
        _set("timetable.services[1].repeat", {"every_min": 10, "until": "08:40"}),
        [],  # 08:02, 08:12 run: no warning (the check is on the whole service)
    ),
    (
        "train-longer-than-the-platforms",
        _set(f"{EMU}.length_m", 300),
        [
            "service 'T101': its 300 m train is longer than the platform on track '1' at "
            "ALPHA (250 m), BETA (250 m)",
            "service 'T202'",
        ],
    ),
    (
        "regeneration-limit-above-en50163",
        _merge("power_supply", {"max_voltage_v": 4200}),
        ["power_supply.max_voltage_v: 4200 V is above Umax2 (3900 V, EN 50163"],
    ),
    (
        "full-power-below-en50163",
        _merge("power_supply", {"min_voltage_v": 1800, "zero_power_voltage_v": 1000}),
        ["power_supply.min_voltage_v: trains keep full traction power down to 1800 V"],
    ),
    (
        "table-limits-at-nominal",
        _set(
            f"{EMU}.traction_current_limitation",
            {"voltage_v": [2000, 3200], "power_fraction": [0, 1]},
        ),
        [f"{EMU}.traction_current_limitation: allows 83 % of traction power at the nominal"],
    ),
    (
        "no-load-above-regeneration-limit",
        _merge("power_supply", {"max_voltage_v": 3500}),
        [
            "power_supply.substations[0].no_load_voltage_v: 3600 V is not below the regeneration",
            "power_supply.substations[1].no_load_voltage_v: 3600 V is not below the regeneration",
        ],
    ),
    (
        "train-regen-limit-below-no-load",
        _set(f"{EMU}.max_regen_voltage_v", 3500),
        [f"{EMU}.max_regen_voltage_v: 3500 V is not above the substations' no-load voltage"],
    ),
    (
        "planned-braking-beyond-the-pneumatic-brake",
        lambda d: d["rolling_stock"]["emu"]["braking"].update(
            electric=None, service_deceleration_m_per_s2=1.0
        ),
        [f"{EMU}.braking.service_deceleration_m_per_s2: the driver plans stops at 1 m/s²"],
    ),
]


@pytest.mark.parametrize(("case", "mutate", "texts"), WARNINGS, ids=[w[0] for w in WARNINGS])
def test_plausibility_warnings_leave_the_scenario_valid(
    case: str, mutate: Callable[[Data], None], texts: list[str], tmp_path: Path, run_cli: CliRunner
) -> None:
    data = copy.deepcopy(_tiny())
    mutate(data)
    path = tmp_path / f"{case}.yaml"
    path.write_text(_dump(data))
    res = run_cli("validate", str(path))
    assert res.code == 0, res.err
    assert "Traceback" not in res.err and "valid" in res.out
    warnings = [line for line in res.err.splitlines() if line]
    assert len(warnings) == len(texts) or (not texts and warnings == []), res.err
    for text in texts:
        assert any(f"{path}:" in w and ": warning: " in w and text in w for w in warnings), res.err


def test_schema_states_the_ranges() -> None:
    """netsim schema shows each quantity's range (netsim.quantities), for editors."""
    from netsim.quantities import MAX_LENGTH_M, MAX_MASS_T
    from netsim.scenario import scenario_json_schema

    defs = scenario_json_schema()["$defs"]
    length = defs["Line"]["properties"]["length_m"]
    assert (length["exclusiveMinimum"], length["maximum"]) == (0, MAX_LENGTH_M)
    assert defs["RollingStock"]["properties"]["tare_mass_t"]["maximum"] == MAX_MASS_T
    assert defs["Repeat"]["properties"]["every_min"]["minimum"] == 0.5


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
