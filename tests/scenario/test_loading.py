"""Scenario loading: includes, origins of errors, schema, repeat expansion."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from ruamel.yaml import YAML

from netsim.errors import InputError
from netsim.scenario import expand_trips, load_scenario, parse_time, scenario_json_schema
from tests.conftest import REPO, CliRunner

TINY = REPO / "timetables" / "tiny.yaml"


def _tiny() -> dict[str, Any]:
    data: dict[str, Any] = YAML(typ="safe").load(TINY.read_text())
    return data


def _write(path: Path, data: dict[str, Any]) -> Path:
    buf = io.StringIO()
    YAML(typ="safe").dump(data, buf)
    path.write_text(buf.getvalue())
    return path


def _split(tmp_path: Path) -> tuple[Path, Path, Path]:
    """tiny.yaml split into a main file, an infrastructure part and a fleet part."""
    data = _tiny()
    parts = tmp_path / "parts"
    parts.mkdir()
    infra = _write(
        parts / "infra.yaml", {"line": data.pop("line"), "power_supply": data.pop("power_supply")}
    )
    fleet = _write(parts / "fleet.yaml", {"rolling_stock": data.pop("rolling_stock")})
    data["include"] = ["parts/infra.yaml", "parts/fleet.yaml"]
    main = _write(tmp_path / "main.yaml", data)
    return main, infra, fleet


def test_included_scenario_equals_single_file(tmp_path: Path) -> None:
    main, _, _ = _split(tmp_path)
    whole, split = load_scenario(TINY), load_scenario(main)
    assert split.line == whole.line
    assert split.power_supply == whole.power_supply
    assert split.rolling_stock == whole.rolling_stock


def test_error_points_at_included_file(tmp_path: Path) -> None:
    main, _, fleet = _split(tmp_path)
    data = YAML(typ="safe").load(fleet.read_text())
    data["rolling_stock"]["emu"]["length_m"] = -3
    _write(fleet, data)
    with pytest.raises(InputError) as info:
        load_scenario(main)
    (problem,) = info.value.problems
    assert problem.file == str(fleet)
    assert problem.path == "rolling_stock.emu.length_m"
    assert problem.line is not None
    assert "length_m: -3" in fleet.read_text().splitlines()[problem.line - 1]


def test_cross_reference_error_points_at_included_file(tmp_path: Path) -> None:
    main, infra, _ = _split(tmp_path)
    data = YAML(typ="safe").load(infra.read_text())
    data["power_supply"]["substations"][0]["tracks"] = ["1", "7"]
    _write(infra, data)
    with pytest.raises(InputError) as info:
        load_scenario(main)
    assert [p.file for p in info.value.problems] == [str(infra)]


def test_rolling_stock_merges_across_files_and_duplicates_are_errors(tmp_path: Path) -> None:
    main, _, fleet = _split(tmp_path)
    extra = YAML(typ="safe").load(fleet.read_text())
    extra["rolling_stock"]["emu2"] = extra["rolling_stock"].pop("emu")
    _write(tmp_path / "parts" / "fleet2.yaml", extra)
    data = YAML(typ="safe").load(main.read_text())
    data["include"].append("parts/fleet2.yaml")
    _write(main, data)
    assert set(load_scenario(main).rolling_stock) == {"emu", "emu2"}
    _write(tmp_path / "parts" / "fleet2.yaml", YAML(typ="safe").load(fleet.read_text()))
    with pytest.raises(InputError, match="defined twice"):
        load_scenario(main)


def test_section_defined_twice(tmp_path: Path) -> None:
    main, _, _ = _split(tmp_path)
    data = YAML(typ="safe").load(main.read_text())
    data["line"] = _tiny()["line"]
    _write(main, data)
    with pytest.raises(InputError, match="section defined twice"):
        load_scenario(main)


def test_json_schema_accepts_shipped_and_rejects_typos() -> None:
    schema = scenario_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    data = _tiny()
    jsonschema.validate(data, schema)
    data["line"]["lenght_m"] = 1
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema)


def test_schema_command_prints_json(run_cli: CliRunner) -> None:
    res = run_cli("schema")
    assert res.code == 0
    assert json.loads(res.out)["title"] == "netsim scenario"


def test_repeat_expansion_numbers_and_times(tmp_path: Path) -> None:
    data = _tiny()
    service = data["timetable"]["services"][0]
    service["id"] = "R2100"
    service["repeat"] = {"every_min": 15, "until": "09:00", "number_step": 2}
    sc = load_scenario(_write(tmp_path / "r.yaml", data))
    trips = [t for t in expand_trips(sc.timetable, sc.line) if t.service == "R2100"]
    # 08:01 + k·15 min up to 09:00: 08:01, 08:16, 08:31, 08:46
    assert [t.id for t in trips] == ["R2100", "R2102", "R2104", "R2106"]
    assert [t.departure_s for t in trips] == [parse_time("08:01") + k * 900 for k in range(4)]
    arrival = parse_time(service["stops"][-1]["arrival"])
    assert trips[2].stops[-1].arrival_s == arrival + 1800
    assert all(t.direction == "up" for t in trips)


@pytest.mark.parametrize(
    ("text", "seconds"),
    [
        ("06:00", 21600.0),
        ("6:00:30", 21630.0),
        ("23:59:59", 86399.0),
        ("25:10", 90600.0),
        (3600, 3600.0),
    ],
)
def test_parse_time(text: str | int, seconds: float) -> None:
    assert parse_time(text) == seconds


@pytest.mark.parametrize("bad", ["6h", "12:60", "48:00", -1, True, "06:00:61"])
def test_parse_time_rejects(bad: object) -> None:
    with pytest.raises(ValueError):
        parse_time(bad)


# The include policy (docs/scenario.md, "Includes")


def _with_includes(tmp_path: Path, *includes: str) -> Path:
    """tiny.yaml in tmp_path/scenario/ with its fleet moved to whatever ``includes`` name."""
    folder = tmp_path / "scenario"
    folder.mkdir(exist_ok=True)
    data = _tiny()
    data["include"] = list(includes)
    return _write(folder / "main.yaml", data)


def _fleet(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return _write(path, {"rolling_stock": _tiny()["rolling_stock"]})


def _problem(main: Path, **options: bool) -> str:
    with pytest.raises(InputError) as info:
        load_scenario(main, **options)
    (problem,) = info.value.problems
    assert problem.file == str(main) and problem.path == "include[0]"
    assert problem.line is not None
    return problem.message


def _without_fleet(main: Path) -> None:
    data = YAML(typ="safe").load(main.read_text())
    del data["rolling_stock"]
    _write(main, data)


def test_include_outside_the_tree_needs_the_option(tmp_path: Path) -> None:
    _fleet(tmp_path / "shared" / "fleet.yaml")
    main = _with_includes(tmp_path, "../shared/fleet.yaml")
    _without_fleet(main)
    assert "outside the main file's folder" in _problem(main)
    assert "--allow-include-outside" in _problem(main)
    assert set(load_scenario(main, allow_outside=True).rolling_stock) == {"emu"}


def test_include_in_a_subfolder_is_inside(tmp_path: Path) -> None:
    _fleet(tmp_path / "scenario" / "parts" / "deep" / "fleet.yaml")
    main = _with_includes(tmp_path, "parts/deep/fleet.yaml")
    _without_fleet(main)
    assert set(load_scenario(main).rolling_stock) == {"emu"}


def test_dotdot_that_comes_back_inside_is_inside(tmp_path: Path) -> None:
    _fleet(tmp_path / "scenario" / "parts" / "fleet.yaml")
    main = _with_includes(tmp_path, "../scenario/parts/fleet.yaml")
    _without_fleet(main)
    assert set(load_scenario(main).rolling_stock) == {"emu"}


def test_symlink_escaping_the_tree_is_outside(tmp_path: Path) -> None:
    target = _fleet(tmp_path / "elsewhere" / "fleet.yaml")
    main = _with_includes(tmp_path, "fleet.yaml")
    (main.parent / "fleet.yaml").symlink_to(target)
    _without_fleet(main)
    assert "outside the main file's folder" in _problem(main)
    assert set(load_scenario(main, allow_outside=True).rolling_stock) == {"emu"}


def test_absolute_include_is_refused_even_with_the_option(tmp_path: Path) -> None:
    fleet = _fleet(tmp_path / "scenario" / "fleet.yaml")
    main = _with_includes(tmp_path, str(fleet))
    _without_fleet(main)
    for options in ({}, {"allow_outside": True}):
        assert "is an absolute path" in _problem(main, **options)


def test_include_of_a_directory_says_directory(tmp_path: Path) -> None:
    (tmp_path / "scenario" / "parts").mkdir(parents=True)
    main = _with_includes(tmp_path, "parts")
    message = _problem(main)
    assert "is a directory" in message and "not found" not in message


def test_missing_include_says_not_found(tmp_path: Path) -> None:
    main = _with_includes(tmp_path, "parts/nothere.yaml")
    assert "not found" in _problem(main)


def test_same_include_twice(tmp_path: Path) -> None:
    _fleet(tmp_path / "scenario" / "fleet.yaml")
    main = _with_includes(tmp_path, "fleet.yaml", "./fleet.yaml")
    _without_fleet(main)
    with pytest.raises(InputError) as info:
        load_scenario(main)
    (problem,) = info.value.problems
    assert problem.path == "include[1]" and "already included" in problem.message


def test_cli_option_allows_outside(tmp_path: Path, run_cli: CliRunner) -> None:
    _fleet(tmp_path / "shared" / "fleet.yaml")
    main = _with_includes(tmp_path, "../shared/fleet.yaml")
    _without_fleet(main)
    refused = run_cli("validate", str(main))
    assert refused.code == 2 and "outside the main file's folder" in refused.err
    allowed = run_cli("validate", "--allow-include-outside", str(main))
    assert allowed.code == 0, allowed.err


def test_snapshot_includes_follow_the_same_policy(tmp_path: Path) -> None:
    from netsim.power.snapshot import load_snapshot

    tiny = _tiny()
    (tmp_path / "shared").mkdir()
    _write(tmp_path / "shared" / "infra.yaml", {"line": tiny["line"]})
    _write(tmp_path / "shared" / "power.yaml", {"power_supply": tiny["power_supply"]})
    (tmp_path / "snap").mkdir()
    snap = _write(
        tmp_path / "snap" / "s.yaml",
        {
            "include": ["../shared/infra.yaml", "../shared/power.yaml"],
            "trains": [{"id": "T1", "track": "1", "chainage_m": 5000, "power_w": 1.0e6}],
        },
    )
    with pytest.raises(InputError, match="outside the main file's folder"):
        load_snapshot(snap)
    assert load_snapshot(snap, allow_outside=True).trains[0].id == "T1"


def test_repeats_beyond_the_trip_limit_are_refused_before_expanding(tmp_path: Path) -> None:
    import time

    from netsim.scenario.schedule import MAX_TRIPS

    data = _tiny()
    # every period is at least 0.5 min (netsim.quantities), but many services at the
    # shortest period over two days still expand past the limit: 08:01 to 47:00 every
    # 0.5 min is 4,679 copies; T101 and 24 copies of it, with T202, make 25 x 4,679 + 1 =
    # 116,976 trips
    first = data["timetable"]["services"][0]
    first["repeat"] = {"every_min": 0.5, "until": "47:00"}
    copies = [dict(first, id=f"X{k:02d}-1") for k in range(24)]
    data["timetable"]["services"].extend(copies)
    path = _write(tmp_path / "r.yaml", data)
    start = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_scenario(path)
    assert time.perf_counter() - start < 5.0
    (problem,) = info.value.problems
    assert problem.path.endswith("repeat.every_min")
    assert f"more than the {MAX_TRIPS:,}" in problem.message and "116,976 trips" in problem.message
    assert problem.line is not None
