"""Reversible substations with an inverter threshold: rectifying below the no-load voltage,
idle up to ``inverter_voltage_v``, returning power above it (closed forms, both paths)."""

from __future__ import annotations

import math

import pytest

from netsim.power.snapshot import solve_snapshot_data
from tests.power.builders import line, solve_both, sub, train
from tests.power.test_snapshot_cli import base, problems

RHO = (0.034 + 0.011) / 1000.0  # ohm per metre, catenary + rail of builders.line
R_SUB = 0.08


def dead_band(sid: str, x: float, **kw: float) -> dict[str, object]:
    return sub(sid, x, reversible=True, inverter_voltage_v=3700.0, **kw)


def test_regeneration_returns_only_above_the_inverter_threshold() -> None:
    # a lone regenerating train: u_s = 3700 + R I, u_t = u_s + R_line I, I = |P| / u_t
    # -> u_t^2 - 3700 u_t - (R + R_line) |P| = 0
    x, p = 3000.0, 1.0e6
    res = solve_both(line(subs=[dead_band("S", 0.0)], trains=[train("A", x, -p)]))
    r_tot = R_SUB + RHO * x
    u_t = 0.5 * (3700.0 + math.sqrt(3700.0**2 + 4 * r_tot * p))
    assert res.train_voltage_v[0] == pytest.approx(u_t, rel=1e-12)
    assert 3700.0 < u_t < 3900.0  # above the threshold, below the trains' limit
    assert res.source_current_a[0] == pytest.approx(-p / u_t, rel=1e-10)  # returned


def test_traction_is_fed_as_by_a_rectifier() -> None:
    x, p = 12000.0, 4.0e6
    res = solve_both(line(subs=[dead_band("S", 0.0)], trains=[train("A", x, p)]))
    r_tot = R_SUB + RHO * x
    assert res.train_voltage_v[0] == pytest.approx(
        0.5 * (3600.0 + math.sqrt(3600.0**2 - 4 * r_tot * p)), rel=1e-12
    )


def test_idle_between_no_load_and_inverter_voltage() -> None:
    # S1 (3650 V) holds the line between S2's no-load voltage and its threshold: S2 idles,
    # where a plain reversible S2 would absorb (u - 3600) / R from S1
    trains = [train("A", 2000.0, 0.5e6)]
    idle = solve_both(line(subs=[sub("S1", 0.0, e=3650.0), dead_band("S2", 10000.0)],
                           trains=trains))  # fmt: skip
    assert idle.source_current_a[1] == 0.0
    r_tot = R_SUB + RHO * 2000.0
    assert idle.train_voltage_v[0] == pytest.approx(
        0.5 * (3650.0 + math.sqrt(3650.0**2 - 4 * r_tot * 0.5e6)), rel=1e-12
    )
    plain = solve_both(line(subs=[sub("S1", 0.0, e=3650.0),
                                  sub("S2", 10000.0, reversible=True)], trains=trains))  # fmt: skip
    assert plain.source_current_a[1] < -40.0  # S2 absorbing from S1


def test_snapshot_reports_the_inverting_piece() -> None:
    res = solve_snapshot_data(line(subs=[dead_band("S", 0.0)], trains=[train("A", 3e3, -1e6)]))
    assert res["substations"][0]["binding"] == "inverting"
    res = solve_snapshot_data(line(subs=[dead_band("S", 0.0)], trains=[train("A", 8e3, 3e6)]))
    assert res["substations"][0]["binding"] == "conducting"


@pytest.mark.parametrize(
    ("threshold", "reversible", "expected"),
    [
        (3700.0, False, "power_supply.substations[0]: inverter_voltage_v needs type: reversible"),
        (3500.0, True, "power_supply.substations[0]: inverter_voltage_v (3500 V) must be above"),
    ],
)
def test_bad_inverter_threshold_names_the_field(
    threshold: float, reversible: bool, expected: str
) -> None:
    data = base()
    kind = "reversible" if reversible else "diode"
    data["power_supply"]["substations"][0] |= {"inverter_voltage_v": threshold, "type": kind}
    assert any(p.startswith(expected) for p in problems(data)), problems(data)


@pytest.mark.parametrize("method", ["fast", "sparse"])
def test_unloaded_section_sits_at_the_no_load_voltage(method: str) -> None:
    # no current anywhere: every voltage of the dead band is a solution; like an unloaded
    # rectifier, the substation reports its no-load voltage (it starts rectifying), not
    # its inverter threshold (random network 100110 of the ngspice sweep)
    data = line(subs=[dead_band("S", 0.0)], trains=[])
    res = solve_snapshot_data(data, method=method)
    (s,) = res["substations"]
    assert s["voltage_v"] == pytest.approx(3600.0, rel=1e-12)
    assert s["binding"] == "conducting" and s["current_a"] == 0.0
