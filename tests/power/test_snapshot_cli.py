"""The snapshot command: validation messages, exit codes, JSON keys, table output."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from netsim.errors import InputError
from netsim.power.snapshot import load_snapshot, solve_snapshot_data
from tests.conftest import CliRunner

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "power" / "double_track.yaml"


STORAGE = {
    "id": "E",
    "chainage_m": 1,
    "tracks": ["track1"],
    "technology": "thevenin",
    "open_circuit_voltage_v": 3600,
    "series_resistance_ohm": 0.1,
}


def base() -> dict[str, Any]:
    return {
        "nominal_voltage_v": 3000,
        "tracks": [{"id": "track1", "length_m": 40000}],
        "power_supply": {
            "conductors": [
                {
                    "track": "track1",
                    "catenary_resistance_ohm_per_km": 0.034,
                    "rail_resistance_ohm_per_km": 0.011,
                }
            ],
            "substations": [
                {
                    "id": "SSE1",
                    "chainage_m": 0,
                    "tracks": ["track1"],
                    "no_load_voltage_v": 3600,
                    "internal_resistance_ohm": 0.08,
                }
            ],
        },
        "trains": [{"id": "R1", "track": "track1", "chainage_m": 5000, "power_w": 4.0e6}],
    }


def problems(data: dict[str, Any]) -> list[str]:
    with pytest.raises(InputError) as info:
        solve_snapshot_data(data, file="snap.yaml")
    return [f"{p.path}: {p.message}" for p in info.value.problems]


def test_json_keys_of_the_issue(run_cli: CliRunner) -> None:
    res = run_cli("power", "solve", str(EXAMPLE), "--json")
    assert res.code == 0, res.err
    out = json.loads(res.out)
    for key in (
        "converged",
        "iterations",
        "trains",
        "substations",
        "storage",
        "losses_w",
        "balance_error_w",
    ):
        assert key in out
    assert set(out["trains"][0]) >= {
        "id",
        "voltage_v",
        "current_a",
        "power_w",
        "curtailed_w",
        "limited",
    }
    assert set(out["substations"][0]) >= {"id", "voltage_v", "current_a", "power_w", "conducting"}
    assert set(out["storage"][0]) >= {"id", "voltage_v", "current_a", "power_w"}
    throughput = sum(abs(s["power_w"]) for s in out["substations"] + out["storage"])
    assert abs(out["balance_error_w"]) <= 1e-9 * throughput


def test_metro_example_with_storage_and_tables(run_cli: CliRunner) -> None:
    example = EXAMPLE.with_name("metro_750v_storage.yaml")
    res = run_cli("power", "solve", str(example), "--json")
    assert res.code == 0, res.err
    out = json.loads(res.out)
    assert out["converged"] and [s["id"] for s in out["storage"]] == ["SC01", "BAT01"]
    throughput = sum(abs(s["power_w"]) for s in out["substations"] + out["storage"])
    assert abs(out["balance_error_w"]) <= 1e-9 * throughput
    # the trains with their own 500/600/675 V table are above it: full power
    assert all(t["power_w"] == pytest.approx(t["requested_w"]) for t in out["trains"])


def test_table_output(run_cli: CliRunner) -> None:
    res = run_cli("power", "solve", str(EXAMPLE))
    assert res.code == 0
    assert "Trains" in res.out and "SSE1" in res.out and "converged" in res.out


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (
            lambda d: d["trains"][0].update(track="track9"),
            "trains[0].track: unknown track 'track9'",
        ),
        (
            lambda d: d["trains"][0].update(chainage_m=50000),
            "trains[0].chainage_m: 50000 m is beyond the end of track 'track1'",
        ),
        (
            lambda d: d["power_supply"]["conductors"][0].update(rail_resistance_ohm_per_km=-1),
            "power_supply.conductors[0].rail_resistance_ohm_per_km: must be >= 0",
        ),
        (lambda d: d["trains"].append(dict(d["trains"][0])), "trains[1].id: duplicate train id"),
        (
            lambda d: d["power_supply"]["substations"][0].pop("no_load_voltage_v"),
            "power_supply.substations[0].no_load_voltage_v: required field is missing",
        ),
        (
            lambda d: d["power_supply"]["substations"][0].update(tracks=["nope"]),
            "power_supply.substations[0].tracks[0]: unknown track 'nope'",
        ),
        (
            lambda d: d["power_supply"].update(
                paralleling_posts=[
                    {"id": "P", "chainage_m": 1, "tracks": ["track1"], "resistance_ohm": -2}
                ]
            ),
            "power_supply.paralleling_posts[0].resistance_ohm: must be >= 0",
        ),
        (
            lambda d: d["power_supply"]["substations"][0].update(in_service="no"),
            "power_supply.substations[0].in_service: expected true or false",
        ),
        (
            lambda d: d["power_supply"].update(storage=[dict(STORAGE, tracks=["track7"])]),
            "power_supply.storage[0].tracks[0]: unknown track 'track7'",
        ),
        (
            lambda d: d.update(tracks=[{"id": "track1", "length_m": 40000}] * 2),
            "tracks[1].id: duplicate track id 'track1'",
        ),
        (lambda d: d.pop("tracks"), ": give either tracks (with nominal_voltage_v) or a line"),
        (
            lambda d: d["power_supply"].update(min_voltage_v=3950, max_voltage_v=3900),
            "power_supply.min_voltage_v: must be below the nominal 3000 V",
        ),
        (
            lambda d: d["trains"][0].update(max_voltage_v=2500),
            "trains[0].max_voltage_v: 2500 V must be above the line's nominal 3000 V",
        ),
        (
            lambda d: d["trains"][0].update(chainage_m=float("inf")),
            "trains[0].chainage_m: expected a finite number, got inf",
        ),
    ],
)
def test_bad_snapshots_name_the_field(edit: Any, expected: str) -> None:
    data = base()
    edit(data)
    assert any(p.startswith(expected) for p in problems(data)), problems(data)


def test_bad_snapshot_exits_2_without_traceback(run_cli: CliRunner, tmp_path: Path) -> None:
    data = base()
    data["trains"][0]["track"] = "track9"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    res = run_cli("power", "solve", str(path), "--json")
    assert res.code == 2
    assert "trains[0].track" in res.err and "Traceback" not in res.err


def test_load_snapshot_reports_lines(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(
        EXAMPLE.read_text().replace(
            "track: track1, chainage_m: 5000", "track: trackX, chainage_m: 5000"
        )
    )
    with pytest.raises(InputError) as info:
        load_snapshot(path)
    (p,) = info.value.problems
    assert p.path == "trains[0].track" and p.line is not None


def test_minimal_keys_keep_their_meaning() -> None:
    out = solve_snapshot_data(base())
    # diode default, passive Thevenin storage, default limits: full power above 2000 V
    assert out["converged"] and out["trains"][0]["limited"] is False
    assert out["substations"][0]["conducting"] is True
    assert out["trains"][0]["power_w"] == pytest.approx(4.0e6, rel=1e-12)


def _strict_json(text: str) -> Any:
    """Parse JSON as the standard has it: NaN and Infinity are not JSON."""

    def refuse(name: str) -> None:
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (".nan", "trains[0].power_w: expected a finite number, got nan"),
        (".inf", "trains[0].power_w: expected a finite number, got inf"),
        ("-.inf", "trains[0].power_w: expected a finite number, got -inf"),
        ("1.0e+300", "trains[0].power_w: must be <= 100000000, got 1e+300"),
    ],
)
def test_non_finite_and_absurd_power_exits_2(
    run_cli: CliRunner, tmp_path: Path, value: str, expected: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(EXAMPLE.read_text().replace("power_w: 4.0e6", f"power_w: {value}"))
    res = run_cli("power", "solve", str(path), "--json")
    assert res.code == 2, res.out + res.err
    assert "Traceback" not in res.err and res.out == ""
    assert f"{path}:" in res.err and expected in res.err, res.err


def test_json_output_is_standard_json(run_cli: CliRunner) -> None:
    for example in (EXAMPLE, EXAMPLE.with_name("metro_750v_storage.yaml")):
        res = run_cli("power", "solve", str(example), "--json")
        assert res.code == 0, res.err
        out = _strict_json(res.out)
        # blocked substations carry no current: zero, never a negative zero
        assert "-0.0" not in res.out
        assert out["converged"] is True


def test_table_explains_signs_and_states(run_cli: CliRunner) -> None:
    res = run_cli("power", "solve", str(EXAMPLE.with_name("metro_750v_storage.yaml")))
    assert res.code == 0, res.err
    assert "-0.0" not in res.out  # the example has blocked substations and an idle storage
    assert "> 0: discharging into the line; < 0: charging" in res.out
    assert "> 0: delivered to the line; < 0: returned to the grid" in res.out
    assert "> 0: drawn from the line; < 0: regenerated into it" in res.out
    assert "binding" not in res.out
    assert "blocked" in res.out and "feeding" in res.out


@pytest.mark.parametrize(
    ("binding", "current_a", "words"),
    [
        ("conducting", 80.0, "discharging"),
        ("conducting", -80.0, "charging"),
        ("conducting", -0.0, "idle"),
        ("current_limit_in", -500.0, "at charge current limit"),
        ("power_limit", 500.0, "at discharge power limit"),
    ],
)
def test_storage_state_follows_the_sign_convention(
    binding: str, current_a: float, words: str
) -> None:
    from netsim.power.report import state_words

    assert state_words("storage", {"binding": binding, "current_a": current_a}) == words


def test_warnings_are_printed_and_the_snapshot_still_solves(
    run_cli: CliRunner, tmp_path: Path
) -> None:
    path = tmp_path / "high.yaml"
    path.write_text(EXAMPLE.read_text().replace("max_voltage_v: 3900", "max_voltage_v: 4200"))
    res = run_cli("power", "solve", str(path), "--json")
    assert res.code == 0, res.err
    assert f"{path}:9: warning: power_supply.max_voltage_v: 4200 V is above Umax2" in res.err
    assert _strict_json(res.out)["converged"] is True


def test_a_train_limit_below_the_no_load_voltage_is_a_warning(
    run_cli: CliRunner, tmp_path: Path
) -> None:
    """Solvable (that train's regeneration is always curtailed), so a warning, not an error."""
    data = base()
    data["trains"][0]["max_voltage_v"] = 3500
    path = tmp_path / "low.json"
    path.write_text(json.dumps(data))
    res = run_cli("power", "solve", str(path), "--json")
    assert res.code == 0, res.err
    assert (
        "warning: trains[0].max_voltage_v: 3500 V is not above the substations' no-load voltage"
        in res.err
    )
    assert _strict_json(res.out)["converged"] is True
