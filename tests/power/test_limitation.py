"""Low-voltage traction limitation tables: the table itself (``law_kernel.tables``, against
numpy's interpolation), closed forms through both numeric paths, and the snapshot keys."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.power import PowerSolver, compile_network, kernel
from netsim.power.limitation import Limitation, evaluate
from netsim.power.snapshot import solve_snapshot_data
from netsim.power.synthetic import multi_track_line
from tests.power.builders import line, solve_both, sub, train
from tests.power.test_snapshot_cli import base, problems

RHO = (0.034 + 0.011) / 1000.0  # ohm per metre, catenary + rail of builders.line
#: the ETR1000 table of the shipped direttissima scenario (timetables/direttissima)
ETR_V, ETR_F = [1800.0, 2200.0, 2700.0], [0.0, 0.4, 1.0]


@st.composite
def tables(draw: Any) -> tuple[list[float], list[float]]:
    k = draw(st.integers(1, 5))
    volts = sorted(draw(st.lists(st.floats(0, 4000), min_size=k, max_size=k, unique=True)))
    fractions = draw(st.lists(st.floats(0, 1), min_size=k, max_size=k))
    return volts, fractions


@settings(max_examples=200, deadline=None)
@given(st.lists(tables(), min_size=1, max_size=6), st.floats(-100, 4500))
def test_table_is_numpy_interp_and_its_slope(
    rows: list[tuple[list[float], list[float]]], u: float
) -> None:
    lim = Limitation.from_tables(rows)
    uu = np.full(len(rows), u)
    lam, dlam = evaluate(lim.voltage_v, lim.fraction, uu)
    for k, (v, f) in enumerate(rows):
        assert lam[k] == pytest.approx(np.interp(u, v, f), abs=1e-12)
        if all(abs(u - x) > 1e-3 for x in v):  # off the breakpoints: the derivative
            h = 1e-4
            fd = (np.interp(u + h, v, f) - np.interp(u - h, v, f)) / (2 * h)
            assert dlam[k] == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_ramp_and_none_are_tables() -> None:
    ramp = Limitation.ramp(3, np.array([1000.0, 0.0, 500.0]), np.array([2000.0, 0.0, 700.0]))
    np.testing.assert_allclose(ramp.at(np.array([1500.0, 10.0, 600.0])), [0.5, 1.0, 0.5])
    assert Limitation.none(2).at(np.array([1.0, 1e4])).tolist() == [1.0, 1.0]
    with pytest.raises(ValueError, match="must be below"):
        Limitation.ramp(1, 2000.0, 2000.0)  # a step has no solution on it


def _segment_root(e: float, r: float, p: float, j: int) -> float:
    """One train behind a Thevenin source (E, R) on segment j of the ETR table:
    P (f_j + s (u - u_j)) = u (E - u)/R  ->  u^2 + (R P s - E) u + R P (f_j - s u_j) = 0."""
    s = (ETR_F[j + 1] - ETR_F[j]) / (ETR_V[j + 1] - ETR_V[j])
    b, c = r * p * s - e, r * p * (ETR_F[j] - s * ETR_V[j])
    return 0.5 * (-b + math.sqrt(b * b - 4 * c))


@pytest.mark.parametrize(
    ("x", "p", "segment"),
    [(20e3, 3e6, 1), (20e3, 5e6, 1), (30e3, 6e6, 0), (38e3, 14e6, 0)],
)
def test_one_train_on_its_table_closed_form(x: float, p: float, segment: int) -> None:
    r = 0.5 + RHO * x
    table = {"voltage_v": ETR_V, "power_fraction": ETR_F}
    data = line(subs=[sub("S", 0.0, r=0.5)], trains=[train("A", x, p)],
                low_voltage_limitation=True, traction_current_limitation=table)  # fmt: skip
    res = solve_both(data)
    u = _segment_root(3600.0, r, p, segment)
    assert ETR_V[segment] < u < ETR_V[segment + 1]
    assert res.train_voltage_v[0] == pytest.approx(u, rel=1e-11)
    assert res.train_power_w[0] == pytest.approx(p * float(np.interp(u, ETR_V, ETR_F)), rel=1e-10)
    assert res.train_limited[0]


def test_per_train_tables_override_the_default_rule() -> None:
    # two trains side by side: one on the default ramp (1-2 kV), one on its own table
    own = {"voltage_v": [1000.0, 3000.0], "power_fraction": [0.0, 1.0]}
    data = line(subs=[sub("S", 0.0, r=0.5)],
                trains=[train("A", 38e3, 4e6), train("B", 38e3 + 0.5, 4e6,
                                                      traction_current_limitation=own)],
                low_voltage_limitation=True)  # fmt: skip
    res = solve_both(data)
    u = res.train_voltage_v
    assert u.min() > 1000.0 and u.max() < 2000.0  # both within their ramps
    assert res.train_power_w[0] == pytest.approx(4e6 * (u[0] - 1000.0) / 1000.0, rel=1e-9)
    assert res.train_power_w[1] == pytest.approx(4e6 * (u[1] - 1000.0) / 2000.0, rel=1e-9)


@pytest.mark.parametrize("method", ["auto", "sparse"])
def test_table_floor_above_zero_can_collapse(method: str) -> None:
    # lam = 0.5 below 1000 V, u/2000 up to 2000 V, 1 above: u(E - u)/(R P lam(u)) is largest
    # at the kink u = 1000 V, so the largest feasible load factor is 2000 (E - 1000)/(R P)
    x, p = 20e3, 8e6
    r = 0.5 + RHO * x
    table = {"voltage_v": [1000.0, 2000.0], "power_fraction": [0.5, 1.0]}
    data = line(subs=[sub("S", 0.0, r=0.5)], trains=[train("A", x, p)],
                low_voltage_limitation=True, traction_current_limitation=table)  # fmt: skip
    res = solve_snapshot_data(data, method=method)
    assert res["status"] == "voltage_collapse"
    assert res["max_load_factor"] == pytest.approx(2000.0 * 2600.0 / (r * p), rel=1e-6)


def _table_run(enabled: bool) -> list[Any]:
    net = compile_network(multi_track_line(length_m=60e3, n_substations=3, n_posts=3))
    solver = PowerSolver(net, method="fast", use_kernel=enabled)
    lim = Limitation.from_tables([(ETR_V, ETR_F), ([500.0, 2500.0], [0.2, 1.0])] * 4)
    out = []
    pos = np.linspace(3e3, 57e3, 8)
    cond = np.arange(8) % 2
    for k in range(80):
        power = 9e6 * (0.6 + 0.5 * np.sin(0.1 * k + np.arange(8)))
        out.append(solver.solve(cond, pos + 100.0 * k % 3e3, power, max_voltage_v=3900.0,
                                limitation=lim))  # fmt: skip
    return out


def test_kernel_and_reference_agree_on_tables() -> None:
    before = kernel.STATS["kernel"] + kernel.STATS["steady"]
    fast = _table_run(True)
    assert kernel.STATS["kernel"] + kernel.STATS["steady"] > before  # the kernel ran
    ref = _table_run(False)
    limited = 0
    for a, b in zip(fast, ref, strict=True):
        np.testing.assert_allclose(a.train_voltage_v, b.train_voltage_v, rtol=1e-12, atol=1e-8)
        np.testing.assert_allclose(a.train_power_w, b.train_power_w, rtol=1e-10, atol=1e-3)
        limited += int(a.train_limited.sum())
    assert limited > 20  # the run really is on the tables


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (
            lambda d: d["power_supply"].update(
                traction_current_limitation={"voltage_v": [2000, 1000], "power_fraction": [0, 1]}
            ),
            "power_supply.traction_current_limitation: voltages must increase (1000 V after 2000",
        ),
        (
            lambda d: d["power_supply"].update(
                traction_current_limitation={"voltage_v": [1000, 2000], "power_fraction": [0, 1.5]}
            ),
            "power_supply.traction_current_limitation.power_fraction[1]: must be <= 1",
        ),
        (
            lambda d: d["trains"][0].update(
                traction_current_limitation={
                    "voltage_v": [1000, 2000, 2500],
                    "power_fraction": [0, 1],
                }
            ),
            "trains[0].traction_current_limitation: voltage_v and power_fraction must have the",
        ),
        (
            lambda d: d["power_supply"].update(
                min_voltage_v=2000,
                traction_current_limitation={"voltage_v": [1, 2], "power_fraction": [0, 1]},
            ),
            "power_supply: give either traction_current_limitation or min_voltage_v",
        ),
        (
            lambda d: d["trains"][0].update(min_voltage_v=2000),
            "trains[0].min_voltage_v: unknown field",
        ),
        (
            lambda d: d["power_supply"].update(zero_power_voltage_v=2000),
            "power_supply.zero_power_voltage_v: zero_power_voltage_v (2000 V) must be below "
            "min_voltage_v (2000 V)",
        ),
        (
            lambda d: d["power_supply"].update(
                low_voltage_limitation=False,
                traction_current_limitation={"voltage_v": [1, 2], "power_fraction": [0, 1]},
            ),
            "power_supply: traction_current_limitation given, but low_voltage_limitation is false",
        ),
        (
            lambda d: (
                d["power_supply"].update(low_voltage_limitation=False),
                d["trains"][0].update(
                    traction_current_limitation={"voltage_v": [1, 2], "power_fraction": [0, 1]}
                ),
            ),
            "trains[0].traction_current_limitation: given, but power_supply.low_voltage_limitation",
        ),
    ],
)
def test_bad_limitation_names_the_field(edit: Any, expected: str) -> None:
    data = base()
    edit(data)
    assert any(p.startswith(expected) for p in problems(data)), problems(data)


@pytest.mark.parametrize("method", ["fast", "sparse"])
def test_train_on_a_table_floor_gets_the_operated_branch(method: str) -> None:
    # tables keeping 10-21 % of the power below their first point make the loads constant
    # power at low voltage, so a second operating point exists: with the consuming train at
    # 393 V (found first) or at 2493 V (reached by continuation from zero demand, and by
    # ngspice). The operated one is the high one (random network, tables seed 5206)
    from netsim.power.spice import random_snapshot
    from tests.power.builders import solve_checked

    data = random_snapshot(np.random.default_rng(5206), load_scale=3.0, limitation_tables=True)
    _, res, _ = solve_checked(data, method)
    assert res.status == "ok"
    assert res.train_voltage_v[1] == pytest.approx(2493.0, abs=1.0)
