"""Seed 001 Table 2: the shipped cases reproduce the printed distances."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from netsim.traffic.braking import load_case, solve
from netsim.traffic.braking.friction import phi_seed001
from tests.conftest import CliRunner

from .conftest import (
    TABLE2_DIR,
    TABLE2_EXISTING_M,
    TABLE2_INNOVATIVE_M,
    TABLE2_PHI,
    TABLE2_SPEEDS_KMH,
    TABLE2_TOTAL_EXISTING_M,
    TABLE2_TOTAL_INNOVATIVE_M,
)

CASES = [
    ("kiss-table2-existing.yaml", TABLE2_TOTAL_EXISTING_M, TABLE2_EXISTING_M),
    ("kiss-table2-innovative.yaml", TABLE2_TOTAL_INNOVATIVE_M, TABLE2_INNOVATIVE_M),
]


@pytest.mark.parametrize(("name", "total", "printed"), CASES)
def test_shipped_case_reproduces_table2_total(
    name: str, total: float, printed: list[float]
) -> None:
    result = solve(load_case(TABLE2_DIR / name))
    assert result.total_distance_m == pytest.approx(total, rel=0.005)
    assert result.actual_distance_m == pytest.approx(total, rel=0.005)
    # every interval, too: printed φ is truncated to 3 decimals, so intervals move ≤ 0.4 %
    np.testing.assert_allclose(result.intervals.distance_m, printed, rtol=0.005)


@pytest.mark.parametrize(("name", "total", "printed"), CASES)
def test_cli_on_shipped_case(
    run_cli: CliRunner, name: str, total: float, printed: list[float]
) -> None:
    res = run_cli("brake", str(TABLE2_DIR / name), "--json")
    assert res.code == 0, res.err
    data = json.loads(res.out)
    assert data["total_distance_m"] == pytest.approx(total, rel=0.005)
    assert [row["from_kmh"] for row in data["intervals"]] == TABLE2_SPEEDS_KMH[:-1]
    got = [row["distance_m"] for row in data["intervals"]]
    np.testing.assert_allclose(got, printed, rtol=0.005)
    assert sum(got) == pytest.approx(data["actual_distance_m"], rel=1e-12)
    table = run_cli("brake", str(TABLE2_DIR / name))
    assert table.code == 0, table.err
    assert f"{data['total_distance_m']:.2f} m" in table.out


def test_friction_formula_against_printed_column() -> None:
    """The printed φ column is the seed 001 formula at each speed, truncated to 3 decimals."""
    phi = phi_seed001(np.array(TABLE2_SPEEDS_KMH, dtype=float))
    np.testing.assert_allclose(phi, TABLE2_PHI, atol=1e-3)
    truncated = [math.floor(p * 1000 + 1e-9) / 1000 for p in phi]
    assert truncated == pytest.approx(TABLE2_PHI, abs=1e-12)
    assert phi[0] == pytest.approx(0.36 * 310 / 470)
    assert phi[-1] == pytest.approx(0.36)


@pytest.mark.parametrize(
    ("name", "xi", "total", "printed"),
    [
        ("kiss-table2-existing-exact.yaml", 117.0, 670.779, TABLE2_EXISTING_M),
        ("kiss-table2-innovative-exact.yaml", 122.0, 643.286, TABLE2_INNOVATIVE_M),
    ],
)
def test_table2_is_exactly_reproduced_with_unrounded_phi_and_table1_xi(
    name: str, xi: float, total: float, printed: list[float]
) -> None:
    """Finding: Table 2 used φ unrounded at the upper speed, printed w, ξ = 117 / 122."""
    case = load_case(TABLE2_DIR / name)
    assert case.xi == xi and case.friction.formula == "seed001"
    result = solve(case)
    # every printed distance to within one unit of its last printed digit
    np.testing.assert_allclose(result.intervals.distance_m, printed, atol=0.0012)
    assert result.actual_distance_m == pytest.approx(total, abs=0.003)
    # ξ = 127/(1+γ) scales every interval by ξ·(1+γ)/127 (−0.14 % existing, ±0 innovative)
    plain = solve(case.model_copy(update={"xi": None}))
    scale = xi * case.rotating_mass_factor / 127
    assert plain.actual_distance_m == pytest.approx(result.actual_distance_m * scale, rel=1e-12)


@pytest.mark.parametrize("path", sorted(TABLE2_DIR.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_case_solves_by_both_methods(path: Path) -> None:
    case = load_case(path)
    interval = solve(case.model_copy(update={"method": "interval"}))
    simulated = solve(case.model_copy(update={"method": "simulation"}))
    for result in (interval, simulated):
        assert result.total_distance_m == pytest.approx(
            result.actual_distance_m + result.preparation_distance_m
        )
    assert simulated.total_distance_m == pytest.approx(interval.total_distance_m, rel=0.02)


def test_table2_ratio_pins_xi_from_table1() -> None:
    """Printed existing/innovative ratios are 122/117, not 1.084/1.041."""
    ratios = np.array(TABLE2_EXISTING_M[:13]) / np.array(TABLE2_INNOVATIVE_M[:13])
    np.testing.assert_allclose(ratios, 122 / 117, rtol=1e-4)
    assert abs(1.084 / 1.041 - 122 / 117) > 1e-3


def test_shipped_files_are_table2_inputs() -> None:
    """The tables in the shipped files are Table 2's printed φ column, speed by speed."""
    for name, _, _ in CASES:
        case = load_case(Path(TABLE2_DIR / name))
        assert case.friction.table is not None
        table = dict((v, phi) for v, phi in case.friction.table)
        assert [table[v] for v in TABLE2_SPEEDS_KMH] == TABLE2_PHI
