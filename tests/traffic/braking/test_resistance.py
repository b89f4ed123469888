"""Running resistance: seed 001 eq. (10), tables and whole-train Davis coefficients."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.traffic.braking import braking_interval, braking_simulation
from netsim.traffic.braking.case import case_resistance
from netsim.traffic.braking.resistance import w_seed001

from .conftest import constant_table, make_case


def test_formula10_by_hand() -> None:
    """w' + w'' at 160 km/h, 14.7 t cars: 2.4 + 1.76 + 8.96 + 0.7 + (3 + 17.28 + 64)/14.7."""
    expected = 2.4 + 1.76 + 8.96 + 0.7 + (3 + 17.28 + 64) / 14.7
    assert w_seed001(np.array([160.0]), car_mass_t=14.7)[0] == pytest.approx(expected)
    assert expected == pytest.approx(19.553, abs=5e-4)


def test_davis_by_hand() -> None:
    """R = 2000 + 60·v + 7·v² N at 100 km/h for 400 t, in N/kN."""
    case = make_case(
        mass_t=400,
        resistance={"davis": {"a_n": 2000, "b_n_per_m_per_s": 60, "c_n_per_m_per_s2": 7}},
    )
    v = 100 / 3.6
    expected = 1000 * (2000 + 60 * v + 7 * v**2) / (400e3 * 9.81)
    assert case_resistance(case)(np.array([100.0]))[0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("method", ["interval", "simulation"])
def test_constant_davis_equals_constant_table(method: str) -> None:
    a_n = 11_000.0
    w = 1000 * a_n / (236e3 * 9.81)
    davis = make_case(
        method=method,
        resistance={"davis": {"a_n": a_n, "b_n_per_m_per_s": 0, "c_n_per_m_per_s2": 0}},
    )
    table = make_case(method=method, resistance={"table": constant_table(w)})
    solve = braking_simulation if method == "simulation" else braking_interval
    assert solve(davis).total_distance_m == pytest.approx(solve(table).total_distance_m, rel=1e-12)


def test_bare_lists_are_tables() -> None:
    """``friction: [[v, phi], ...]`` is shorthand for ``friction: {table: [...]}``."""
    rows_phi, rows_w = [[0, 0.3], [100, 0.26], [200, 0.24]], [[0, 1.5], [200, 9.0]]
    short = make_case(friction=rows_phi, resistance=rows_w)
    long = make_case(friction={"table": rows_phi}, resistance={"table": rows_w})
    assert short == long
    assert braking_interval(short).total_distance_m == braking_interval(long).total_distance_m
