"""Braking a scenario's rolling stock: mass, 1+γ and Davis resistance come from the scenario."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from netsim.errors import InputError
from netsim.scenario import load_scenario
from netsim.traffic.braking import load_case, solve
from netsim.traffic.braking.case import case_resistance
from tests.conftest import CliRunner

from .conftest import REPO, TABLE2_DIR, base_case

SHIPPED = TABLE2_DIR / "kiss-3kv-rolling-stock.yaml"
SCENARIO = REPO / "timetables" / "kiss-3kv.yaml"


def test_values_come_from_the_scenario() -> None:
    case = load_case(SHIPPED)
    stock = load_scenario(SCENARIO).rolling_stock["kiss"]
    assert case.mass_t == stock.tare_mass_t + stock.load_mass_t
    assert case.rotating_mass_factor == stock.rotating_mass_factor
    assert case.resistance.davis is not None
    assert case.resistance.davis.a_n == stock.davis.a_n


def test_scenario_davis_is_seed001_w_prime() -> None:
    """The scenario converted eq. 10's w' to Davis N; back in N/kN it is w' again."""
    case = load_case(SHIPPED)
    v = np.linspace(0, 160, 17)
    w_prime = 2.4 + 0.011 * v + 0.00035 * v**2
    np.testing.assert_allclose(case_resistance(case)(v), w_prime, rtol=2e-4)


def test_same_as_giving_the_numbers_in_the_case(write_case: Callable[..., Path]) -> None:
    case = load_case(SHIPPED)
    assert case.resistance.davis is not None
    explicit = base_case(
        method="simulation",
        mass_t=case.mass_t,
        rotating_mass_factor=case.rotating_mass_factor,
        resistance={"davis": case.resistance.davis.model_dump()},
    )
    other = load_case(write_case(explicit))
    assert solve(other).total_distance_m == solve(case).total_distance_m


@pytest.mark.parametrize(
    ("ref", "extra", "needles"),
    [
        (
            {"scenario": "KISS3KV", "id": "nope"},
            {},
            ["rolling_stock.id", "no rolling stock 'nope'", "kiss"],
        ),
        (
            {"scenario": "KISS3KV", "id": "kiss"},
            {"mass_t": 236},
            ["mass_t", "comes from rolling stock"],
        ),
        (
            {"scenario": "missing.yaml", "id": "kiss"},
            {},
            ["rolling_stock.scenario: scenario 'missing.yaml': file not found"],
        ),
        ({"scenario": ".", "id": "kiss"}, {}, ["rolling_stock.scenario", "is a directory"]),
        ({"scenario": "KISS3KV"}, {}, ["rolling_stock.id", "required field is missing"]),
    ],
)
def test_bad_references_exit_2(
    run_cli: CliRunner,
    write_case: Callable[..., Path],
    ref: dict[str, str],
    extra: dict[str, object],
    needles: list[str],
) -> None:
    data = base_case(**extra)
    for key in ("mass_t", "rotating_mass_factor", "resistance"):
        if key not in extra:
            del data[key]
    if ref.get("scenario") == "KISS3KV":
        ref = dict(ref, scenario=str(SCENARIO))
    data["rolling_stock"] = ref
    res = run_cli("brake", str(write_case(data)))
    assert res.code == 2, res.err
    assert "Traceback" not in res.err
    for needle in needles:
        assert needle in res.err


def test_missing_scenario_names_field_and_line(write_case: Callable[..., Path]) -> None:
    data = base_case()
    for key in ("mass_t", "rotating_mass_factor", "resistance"):
        del data[key]
    data["rolling_stock"] = {"scenario": "../nosuch.yaml", "id": "kiss"}
    path = write_case(data)
    with pytest.raises(InputError) as info:
        load_case(path)
    (problem,) = info.value.problems
    assert (problem.file, problem.path) == (str(path), "rolling_stock.scenario")
    assert problem.line is not None
    assert '"scenario": "../nosuch.yaml"' in path.read_text().splitlines()[problem.line - 1]


def test_broken_scenario_is_reported_at_the_reference(
    write_case: Callable[..., Path], tmp_path: Path
) -> None:
    (tmp_path / "sc.yaml").write_text("name: x\n")
    data = base_case()
    for key in ("mass_t", "rotating_mass_factor", "resistance"):
        del data[key]
    data["rolling_stock"] = {"scenario": "sc.yaml", "id": "kiss"}
    with pytest.raises(InputError) as info:
        load_case(write_case(data))
    head, *rest = info.value.problems
    assert head.path == "rolling_stock.scenario" and head.line is not None
    assert f"has {len(rest)} problem(s)" in head.message
    assert rest and all(p.file == str(tmp_path / "sc.yaml") for p in rest)


def test_cli_on_shipped_rolling_stock_case(run_cli: CliRunner) -> None:
    res = run_cli("brake", str(SHIPPED), "--json")
    assert res.code == 0, res.err
    data = json.loads(res.out)
    assert data["method"] == "simulation"
    assert data["total_distance_m"] == pytest.approx(
        data["actual_distance_m"] + data["preparation_distance_m"]
    )
