"""``netsim brake`` through the real CLI: bad cases exit 2 naming the field; plots."""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from ruamel.yaml import YAML

from tests.conftest import CliRunner

from .conftest import TABLE2_DIR, base_case

NAN, INF = float("nan"), float("inf")


def _yaml(data: dict[str, Any]) -> str:
    """YAML text of a case (JSON cannot hold NaN or infinity: YAML writes .nan and .inf)."""
    buf = io.StringIO()
    YAML(typ="safe").dump(data, buf)
    return buf.getvalue()


def _without(key: str) -> dict[str, Any]:
    data = base_case()
    del data[key]
    return data


MALFORMED: list[tuple[str, dict[str, Any] | str, list[str]]] = [
    ("negative mass", base_case(mass_t=-236), ["mass_t", "must be > 0", "-236"]),
    (
        "factor below 1",
        base_case(rotating_mass_factor=0.95),
        ["rotating_mass_factor", "must be >= 1", "0.95"],
    ),
    ("from not above to", base_case(from_kmh=50, to_kmh=80), ["to_kmh", "from_kmh"]),
    ("from equals to", base_case(from_kmh=50, to_kmh=50), ["to_kmh", "from_kmh"]),
    ("zero step", base_case(step_kmh=0), ["step_kmh", "must be >= 0.1", "got 0"]),
    # absurd and non-finite numbers: the range of netsim.quantities, not a 300-digit figure
    ("absurd mass", base_case(mass_t=1e300), ["mass_t", "must be <= 50000", "got 1e+300"]),
    ("NaN mass", _yaml(base_case(mass_t=NAN)), ["mass_t", "expected a finite number, got nan"]),
    ("infinite start speed", _yaml(base_case(from_kmh=INF)), ["from_kmh", "finite"]),
    ("NaN in a table", _yaml(base_case(friction=[[0, 0.3], [160, NAN]])), ["friction", "finite"]),
    (
        "tiny time step",
        base_case(method="simulation", simulation={"time_step_s": 1e-9}),
        ["simulation.time_step_s", "must be >= 0.001"],
    ),
    ("unknown brake type", base_case(brake_type="magnetic"), ["brake_type", "electropneumatic"]),
    (
        "friction speeds not increasing",
        base_case(friction={"table": [[0, 0.36], [100, 0.25], [80, 0.26], [160, 0.237]]}),
        ["friction.table", "speeds must increase", "80 km/h after 100 km/h"],
    ),
    (
        "friction above 1",
        base_case(friction={"table": [[0, 1.2], [160, 0.237]]}),
        ["friction.table", "friction must be in (0, 1)", "1.2"],
    ),
    (
        "friction zero",
        base_case(friction={"table": [[0, 0.3], [160, 0.0]]}),
        ["friction.table", "(0, 1)"],
    ),
    ("unknown key", base_case(gradient_permile=-10), ["gradient_permile", "unknown field"]),
    ("missing key", _without("braking_ratio"), ["braking_ratio", "required field is missing"]),
    (
        "too steep to stop",
        base_case(gradient_permille=-90, braking_ratio=0.1),
        ["gradient_permille", "cannot stop"],
    ),
    (
        "freight without axles",
        base_case(brake_type="freight_pneumatic"),
        ["axles", "freight_pneumatic"],
    ),
    (
        "table does not cover the speed range",
        base_case(resistance={"table": [[0, 1.2], [120, 8.0]]}),
        ["resistance.table", "covers 0–120 km/h", "160"],
    ),
    (
        "formula and table at once",
        base_case(friction={"formula": "seed001", "table": [[0, 0.36], [160, 0.237]]}),
        ["friction", "exactly one"],
    ),
    (
        "resistance formula without car mass",
        base_case(resistance={"formula": "seed001"}),
        ["resistance", "car_mass_t"],
    ),
    (
        "negative resistance",
        base_case(resistance={"table": [[0, -1.0], [160, 11.0]]}),
        ["resistance.table", "w_n_per_kn must be in [0, 1000)", "-1"],
    ),
    (
        "negative preparation time on a steep climb",
        base_case(
            brake_type="freight_pneumatic", axles=320, gradient_permille=100, braking_ratio=0.3
        ),
        ["brake_type", "negative time", "preparation_time_s"],
    ),
    (
        "negative Davis coefficient",
        base_case(resistance={"davis": {"a_n": -5, "b_n_per_m_per_s": 0, "c_n_per_m_per_s2": 1}}),
        ["resistance.davis.a_n", "must be >= 0", "-5"],
    ),
    (
        "Davis and a table at once",
        base_case(
            resistance={
                "table": [[0, 1.0], [160, 5.0]],
                "davis": {"a_n": 5, "b_n_per_m_per_s": 0, "c_n_per_m_per_s2": 1},
            }
        ),
        ["resistance", "exactly one"],
    ),
    ("unknown friction formula", base_case(friction={"formula": "kiss"}), ["friction.formula"]),
    ("string for a number", base_case(mass_t="236 t"), ["mass_t", "expected a number"]),
    ("broken YAML", "mass_t: [236\nfrom_kmh: 160\n", ["not valid YAML"]),
]


@pytest.mark.parametrize(("label", "data", "needles"), MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_case_exits_2_naming_the_field(
    run_cli: CliRunner,
    write_case: Callable[..., Path],
    label: str,
    data: dict[str, Any] | str,
    needles: list[str],
) -> None:
    path = write_case(data)
    res = run_cli("brake", str(path))
    assert res.code == 2, (label, res.out, res.err)
    assert "Traceback" not in res.err
    assert res.out == ""
    assert str(path) in res.err
    for needle in needles:
        assert needle in res.err, (label, needle, res.err)


def test_missing_file_exits_2(run_cli: CliRunner, tmp_path: Path) -> None:
    res = run_cli("brake", str(tmp_path / "nope.yaml"))
    assert res.code == 2
    assert "file not found" in res.err


def test_bad_plot_arguments_exit_2(
    run_cli: CliRunner, write_case: Callable[..., Path], tmp_path: Path
) -> None:
    path = write_case(base_case())
    res = run_cli("brake", str(path), "--plot", str(tmp_path / "missing" / "x.png"))
    assert res.code == 2 and "--plot" in res.err and "does not exist" in res.err
    res = run_cli(
        "brake", str(path), "--plot", str(tmp_path / "x.png"), "--rotating-mass-factor", "0.9"
    )
    assert res.code == 2 and "--rotating-mass-factor" in res.err
    assert "Traceback" not in res.err


def test_plot_writes_a_png(run_cli: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "braking.png"
    res = run_cli(
        "brake",
        str(TABLE2_DIR / "kiss-table2-existing.yaml"),
        "--json",
        "--plot",
        str(out),
        "--rotating-mass-factor",
        "1.1",
    )
    assert res.code == 0, res.err
    json.loads(res.out)  # the plot message goes to stderr, stdout stays valid JSON
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 20_000


def test_method_override_and_simulation_json(run_cli: CliRunner) -> None:
    res = run_cli(
        "brake", str(TABLE2_DIR / "kiss-table2-innovative.yaml"), "--method", "simulation", "--json"
    )
    assert res.code == 0, res.err
    data = json.loads(res.out)
    assert data["method"] == "simulation"
    keys = {"from_kmh", "to_kmh", "friction", "resistance_n_per_kn", "distance_m", "time_s"}
    assert all(set(row) == keys for row in data["intervals"])
    for key in (
        "preparation_distance_m",
        "preparation_time_s",
        "actual_distance_m",
        "total_distance_m",
        "total_time_s",
        "mean_deceleration_m_per_s2",
    ):
        assert isinstance(data[key], float)
    assert sum(r["distance_m"] for r in data["intervals"]) == pytest.approx(
        data["actual_distance_m"]
    )


def test_compare_runs_both_methods(run_cli: CliRunner) -> None:
    path = str(TABLE2_DIR / "kiss-formula10.yaml")
    both = json.loads(run_cli("brake", path, "--compare", "--json").out)
    for method in ("interval", "simulation"):
        alone = json.loads(run_cli("brake", path, "--method", method, "--json").out)
        alone.pop("case")
        assert both[method] == alone
    text = run_cli("brake", path, "--compare")
    assert text.code == 0, text.err
    assert "actual braking distance" in text.out and "simulation" in text.out
    assert "-0.000" not in text.out and "+0.000" not in text.out  # netsim.text.fixed


def test_output_names_the_method_by_its_paper(run_cli: CliRunner) -> None:
    """The interval method is Abdullaev et al. (2024), in the table and in --help; the
    project's internal number for the paper ("seed 001") is not a name for users."""
    res = run_cli("brake", str(TABLE2_DIR / "kiss-table2-existing.yaml"))
    assert res.code == 0, res.err
    assert "method: interval (Abdullaev et al. (2024);" in res.out
    helped = run_cli("brake", "--help")
    assert "Abdullaev" in helped.out
    for text in (res.out, helped.out):
        assert "seed" not in text.lower()
