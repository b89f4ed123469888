"""The sweep file: expansion into runs, stable ids, and bad files refused (exit 2) before
anything runs, naming the file, the line and the field."""

from __future__ import annotations

from pathlib import Path

import pytest

from netsim.cli import main
from netsim.service.sweep_format import Range
from netsim.service.sweep_paths import PathNotFound, set_path
from netsim.service.sweep_plan import OUTAGE, load_sweep
from tests.service.conftest import TINY

HEAD = f"name: s\nscenario: {TINY}\n"


def _write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(HEAD + body)
    return path


def test_product_and_zip_expand_in_order_with_stable_ids(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "parameters:\n"
        "  - {path: rolling_stock.emu.braking.electric.max_power_w, values: [1.0e6, 2.0e6]}\n"
        "  - zip:\n"
        "    - {path: power_supply.substations.SSE_A.no_load_voltage_v,\n"
        "       range: {from: 3400, to: 3800, step: 200}}\n"
        "    - {path: power_supply.substations.SSE_B.no_load_voltage_v,\n"
        "       values: [3500, 3600, 3700]}\n",
    )
    plan = load_sweep(path)
    assert len(plan.tasks) == 2 * 3
    sub = "power_supply.substations"
    a_b = [
        (t.params[f"{sub}.SSE_A.no_load_voltage_v"], t.params[f"{sub}.SSE_B.no_load_voltage_v"])
        for t in plan.tasks
    ]
    assert a_b[:3] == [(3400, 3500), (3600, 3600), (3800, 3700)] and a_b[3:] == a_b[:3]
    first = plan.tasks[0].scenario
    assert first is not None
    assert first.rolling_stock["emu"].braking.electric is not None
    assert first.rolling_stock["emu"].braking.electric.max_power_w == 1.0e6
    assert [s.no_load_voltage_v for s in first.power_supply.substations] == [3400, 3500]
    assert [t.run_id for t in load_sweep(path).tasks] == [t.run_id for t in plan.tasks]
    assert len({t.run_id for t in plan.tasks}) == 6


def test_n1_is_the_base_then_each_substation_out(tmp_path: Path) -> None:
    plan = load_sweep(_write(tmp_path, "study: n-1\n"))
    assert [t.params[OUTAGE] for t in plan.tasks] == ["none", "SSE_A", "SSE_B"]
    out = [
        [s.id for s in t.scenario.power_supply.substations if not s.in_service]
        for t in plan.tasks
        if t.scenario is not None
    ]
    assert out == [[], ["SSE_A"], ["SSE_B"]]


def test_range_includes_its_end_on_a_step() -> None:
    assert Range.model_validate({"from": 0.1, "to": 0.3, "step": 0.1}).values() == [0.1, 0.2, 0.3]
    assert Range.model_validate({"from": 1, "to": 10, "step": 4}).values() == [1, 5, 9]


def test_set_path_by_id_track_and_index() -> None:
    data = {"a": [{"id": "X", "v": 1}, {"track": "2", "v": 2}], "b": {"c": 3}}
    assert set_path(data, "a.X.v", 5) == ("a", 0, "v")
    assert set_path(data, "a.2.v", 6) == ("a", 1, "v")
    assert set_path(data, "a.0.v", 7) == ("a", 0, "v")
    assert data["a"] == [{"id": "X", "v": 7}, {"track": "2", "v": 6}]
    with pytest.raises(PathNotFound, match=r"'a\.Y'"):
        set_path(data, "a.Y.v", 1)
    with pytest.raises(PathNotFound, match=r"'b\.c' is a value"):
        set_path(data, "b.c.d", 1)


BAD = {
    "unknown path": (
        "parameters:\n  - {path: rolling_stock.emu.brakes.max_power_w, values: [1.0]}\n",
        "sweep.yaml:4: parameters[0].path: 'rolling_stock.emu.brakes' is not in the base",
    ),
    "unknown field": (
        "parameters:\n  - {path: rolling_stock.emu.max_power_kw, values: [1.0]}\n",
        "sweep.yaml:4: parameters[0].values: rolling_stock.emu.max_power_kw = 1.0: unknown field",
    ),
    "wrong type": (
        "parameters:\n  - {path: power_supply.substations.SSE_A.no_load_voltage_v,\n"
        "     values: [3600, high]}\n",
        "sweep.yaml:4: parameters[0].values: power_supply.substations.SSE_A.no_load_voltage_v "
        "= 'high': expected a number",
    ),
    "out of range": (
        "parameters:\n  - {path: power_supply.substations.SSE_A.no_load_voltage_v, values: [-1]}\n",
        "= -1: must be > 0, got -1",
    ),
    "empty values": (
        "parameters:\n  - {path: power_supply.substations.SSE_A.no_load_voltage_v, values: []}\n",
        "sweep.yaml:4: parameters[0].values: needs at least 1 item(s), got 0",
    ),
    "empty range": (
        "parameters:\n  - path: power_supply.substations.SSE_A.no_load_voltage_v\n"
        "    range: {from: 3800, to: 3400, step: 100}\n",
        "parameters[0].range: empty range: 'to' (3400) is below 'from' (3800)",
    ),
    "zip lengths": (
        "parameters:\n  - zip:\n    - {path: power_supply.substations.SSE_A.no_load_voltage_v,"
        " values: [1, 2]}\n    - {path: power_supply.substations.SSE_B.no_load_voltage_v,"
        " values: [1]}\n",
        "zipped parameters need as many values each, got [2, 1]",
    ),
    "nan bound": (
        "parameters:\n  - path: power_supply.substations.SSE_A.no_load_voltage_v\n"
        "    range: {from: .nan, to: 3400, step: 100}\n",
        "parameters[0].range.from: expected a finite number",
    ),
    "missing base": (
        "scenario: nowhere.yaml\n",
        "sweep.yaml:2: scenario: 'nowhere.yaml' not found",
    ),
    "unknown study": ("study: n-2\n", "sweep.yaml:3: study: expected 'timetable', 'n-1'"),
}


@pytest.mark.parametrize("body, expected", BAD.values(), ids=BAD.keys())
def test_bad_sweep_files_exit_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, expected: str
) -> None:
    path = _write(tmp_path, body)
    if body.startswith("scenario:"):  # the base named once, but not there
        path.write_text(f"name: s\n{body}")
    out = tmp_path / "out"
    code = main(["sweep", str(path), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert expected in err.replace(str(tmp_path) + "/", "")
    assert "Traceback" not in err
    assert not out.exists()  # nothing ran


@pytest.mark.parametrize(
    "name", sorted(p.name for p in (TINY.parent / "sweeps").glob("*.yaml")), ids=str
)
def test_every_shipped_sweep_plans(name: str) -> None:
    """Each shipped sweep file is valid and expands to runs before anything runs; the
    Direttissima N-1 studies are the base and one run per substation (16 in service)."""
    sweep = load_sweep(TINY.parent / "sweeps" / name)
    assert sweep.tasks
    if name.startswith("direttissima-n-1"):
        assert len(sweep.tasks) == 1 + 16
        assert len({t.run_id for t in sweep.tasks}) == 17
