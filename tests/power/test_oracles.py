"""Closed-form oracles: every case is solved by both paths and checked for KCL and balance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from netsim.power import laws as L
from tests.power.builders import add_track, line, solve_both, solve_checked, sub, train
from tests.power.builders import storage as make_storage

CONVERTER = {"mode": "converter", "charge_above_v": 3700.0, "discharge_below_v": 3300.0}

RHO = (0.034 + 0.011) / 1000.0  # catenary + rail, ohm per metre


def one_source_voltage(e: float, r: float, p: float) -> float:
    return 0.5 * (e + math.sqrt(e * e - 4.0 * r * p))


@pytest.mark.parametrize(
    "x, p", [(5000.0, 4.0e6), (20000.0, 3.0e6), (0.0, 2.0e6), (40000.0, 1.0e6)]
)
def test_one_train_one_thevenin_source(x: float, p: float) -> None:
    res = solve_both(line(subs=[sub("S", 0.0)], trains=[train("A", x, p)]))
    r = 0.08 + RHO * x
    assert res.train_voltage_v[0] == pytest.approx(one_source_voltage(3600.0, r, p), rel=1e-12)
    assert res.train_power_w[0] == pytest.approx(p, rel=1e-12)


def test_zero_rail_resistance_is_an_ideal_return() -> None:
    res = solve_both(line(rail=0.0, subs=[sub("S", 0.0)], trains=[train("A", 12000.0, 5e6)]))
    r = 0.08 + 0.034e-3 * 12000.0
    assert res.train_voltage_v[0] == pytest.approx(one_source_voltage(3600.0, r, 5e6), rel=1e-12)
    assert res.losses_rail_w == pytest.approx(0.0, abs=1e-6)


def test_voltage_collapse_reports_the_maximum_feasible_power() -> None:
    x, e = 30000.0, 3600.0
    r = 0.08 + RHO * x
    p_max = e * e / (4.0 * r)
    res = solve_both(line(subs=[sub("S", 0.0)], trains=[train("A", x, 1.5 * p_max)]))
    assert not res.converged
    assert res.status == "voltage_collapse"
    assert res.max_load_factor == pytest.approx(1.0 / 1.5, rel=1e-6)
    assert res.train_power_w[0] == pytest.approx(p_max, rel=1e-6)
    assert np.all(np.isfinite(res.train_voltage_v))


def test_train_between_two_substations() -> None:
    x, length, p = 13000.0, 40000.0, 7e6
    subs = [sub("S1", 0.0, e=3600.0, r=0.08), sub("S2", length, e=3550.0, r=0.12)]
    res = solve_both(line(length_m=length, subs=subs, trains=[train("A", x, p)]))
    r1, r2 = 0.08 + RHO * x, 0.12 + RHO * (length - x)
    e_th = (3600.0 / r1 + 3550.0 / r2) / (1.0 / r1 + 1.0 / r2)
    r_th = r1 * r2 / (r1 + r2)
    v = one_source_voltage(e_th, r_th, p)
    assert res.train_voltage_v[0] == pytest.approx(v, rel=1e-12)
    i = p / v
    i1 = (3600.0 - v - r2 * 0.0) / r1  # current from S1 into the train point
    assert res.source_current_a[0] == pytest.approx((3600.0 - v) / r1, rel=1e-10)
    assert res.source_current_a[0] + res.source_current_a[1] == pytest.approx(i, rel=1e-10)
    assert i1 > 0


def test_regeneration_exchange_between_two_trains() -> None:
    # A consumes 3 MW at the substation, B regenerates 1 MW 8 km away: B's current flows to A,
    # the substation supplies the rest.
    # V0 = E - Rs (Pa/V0 - Pb/Vb), Vb = (V0 + sqrt(V0^2 + 4 R Pb))/2
    e, rs, r, p_a, p_b = 3600.0, 0.08, RHO * 8000.0, 3e6, 1e6

    def v_b(v0: float) -> float:
        return 0.5 * (v0 + math.sqrt(v0 * v0 + 4.0 * r * p_b))

    v0 = brentq(lambda v: v - e + rs * (p_a / v - p_b / v_b(v)), 0.6 * e, e, xtol=1e-14)
    res = solve_both(
        line(subs=[sub("S", 0.0)], trains=[train("A", 0.0, p_a), train("B", 8000.0, -p_b)])
    )
    assert res.train_voltage_v == pytest.approx([v0, v_b(v0)], rel=1e-12)
    assert res.train_current_a[1] == pytest.approx(-p_b / v_b(v0), rel=1e-10)
    assert res.source_current_a[0] == pytest.approx(p_a / v0 - p_b / v_b(v0), rel=1e-10)
    assert res.train_curtailed_w == pytest.approx([0.0, 0.0], abs=1e-6)


def test_regeneration_curtailed_exactly_at_max_voltage() -> None:
    # consumer A at the diode substation, regenerating B 20 km away asks for 5 MW; the line can
    # take only what A consumes: V_A (3900 - V_A) / R = P_A.
    r, p_a = RHO * 20000.0, 1.0e6
    v_a = 0.5 * (3900.0 + math.sqrt(3900.0**2 - 4.0 * r * p_a))
    i = p_a / v_a
    res = solve_both(
        line(subs=[sub("S", 0.0)], trains=[train("A", 0.0, p_a), train("B", 20000.0, -5e6)])
    )
    assert res.train_mode[1] == L.T_AT_LIMIT
    assert res.train_voltage_v[1] == pytest.approx(3900.0, rel=1e-13)
    assert res.train_voltage_v[0] == pytest.approx(v_a, rel=1e-12)
    assert res.train_power_w[1] == pytest.approx(-3900.0 * i, rel=1e-10)
    assert res.train_curtailed_w[1] == pytest.approx(5e6 - 3900.0 * i, rel=1e-10)
    assert res.source_mode[0] == L.S_OFF


def test_curtailment_into_a_reversible_substation() -> None:
    x = 25000.0
    r = 0.08 + RHO * x
    res = solve_both(line(subs=[sub("S", 0.0, reversible=True)], trains=[train("B", x, -8e6)]))
    free_v = 0.5 * (3600.0 + math.sqrt(3600.0**2 + 4.0 * r * 8e6))
    assert free_v > 3900.0
    accepted = 3900.0 * (3900.0 - 3600.0) / r
    assert res.train_power_w[0] == pytest.approx(-accepted, rel=1e-10)
    assert res.train_curtailed_w[0] == pytest.approx(8e6 - accepted, rel=1e-10)
    assert res.source_power_w[0] < 0.0  # returned to the grid


def test_lone_regenerating_train_with_diode_substation_burns_everything() -> None:
    res = solve_both(line(subs=[sub("S", 0.0)], trains=[train("B", 15000.0, -3e6)]))
    assert res.source_mode[0] == L.S_OFF
    assert res.train_power_w[0] == pytest.approx(0.0, abs=1e-6)
    assert res.train_curtailed_w[0] == pytest.approx(3e6, rel=1e-12)
    assert res.train_voltage_v[0] >= 3900.0 * (1 - 1e-12)


def test_diode_blocks_while_reversible_neighbour_takes_regeneration() -> None:
    subs = [sub("D", 0.0), sub("R", 40000.0, reversible=True)]
    res = solve_both(line(subs=subs, trains=[train("B", 30000.0, -2e6)]))
    assert res.source_mode[0] == L.S_OFF and res.source_current_a[0] == 0.0
    assert res.source_voltage_v[0] >= 3600.0
    assert res.source_current_a[1] < 0.0
    assert res.train_curtailed_w[0] == pytest.approx(0.0, abs=1e-6)


def test_substation_current_limit_shifts_load_to_the_neighbour() -> None:
    # S1 (limit 1000 A) is 2 km from a 5 MW train, S2 18 km away supplies the rest:
    # u^2 - (E2 + 1000 R2) u + R2 P = 0 with R2 = Rs2 + rho (L - x)
    i_max, x, p, length = 1000.0, 2000.0, 5e6, 20000.0
    subs = [sub("S1", 0.0, current_limit_a=i_max), sub("S2", length)]
    res = solve_both(line(length_m=length, subs=subs, trains=[train("A", x, p)]))
    r2 = 0.08 + RHO * (length - x)
    b = 3600.0 + i_max * r2
    u = 0.5 * (b + math.sqrt(b * b - 4.0 * r2 * p))
    assert res.source_mode[0] == L.S_I_OUT
    assert res.source_current_a[0] == pytest.approx(i_max, rel=1e-12)
    assert res.train_voltage_v[0] == pytest.approx(u, rel=1e-12)
    assert res.source_voltage_v[0] == pytest.approx(u + RHO * x * i_max, rel=1e-12)
    assert res.source_voltage_v[0] < 3600.0 - 0.08 * i_max  # the limit is binding


def test_current_limit_beyond_the_nose_is_a_voltage_collapse() -> None:
    # one source limited to 1500 A: at most (E - R I) I = 4.2075 MW at the train
    res = solve_both(
        line(subs=[sub("S", 0.0, current_limit_a=1500.0)], trains=[train("A", 10000.0, 4.5e6)])
    )
    r = 0.08 + RHO * 10000.0
    assert res.status == "voltage_collapse"
    assert res.max_load_factor * 4.5e6 == pytest.approx((3600.0 - r * 1500.0) * 1500.0, rel=1e-6)


def test_low_voltage_traction_limitation_default_ramp() -> None:
    # limitation on: full power >= 2000 V, zero at 1000 V (defaults for 3 kV).
    x = 35000.0
    r = 0.5 + RHO * x
    data = line(
        subs=[sub("S", 0.0, r=0.5)], trains=[train("A", x, 6e6)], low_voltage_limitation=True
    )
    res = solve_both(data)
    # on the ramp: P(u) = 6e6 (u - 1000) / 1000, and u = 3600 - r P(u) / u
    u = res.train_voltage_v[0]
    assert 1000.0 < u < 2000.0
    assert res.train_limited[0]
    p_allowed = 6e6 * (u - 1000.0) / 1000.0
    assert res.train_power_w[0] == pytest.approx(p_allowed, rel=1e-10)
    assert u == pytest.approx(3600.0 - r * p_allowed / u, rel=1e-12)


def test_passive_storage_is_a_second_thevenin_source() -> None:
    x = 15000.0
    storage = [make_storage("E", 30000.0, e=3650.0, r=0.05)]
    res = solve_both(line(subs=[sub("S", 0.0)], trains=[train("A", x, 5e6)], storage=storage))
    r1, r2 = 0.08 + RHO * x, 0.05 + RHO * 15000.0
    e_th = (3600.0 / r1 + 3650.0 / r2) / (1 / r1 + 1 / r2)
    v = one_source_voltage(e_th, r1 * r2 / (r1 + r2), 5e6)
    assert res.train_voltage_v[0] == pytest.approx(v, rel=1e-12)
    assert res.source_power_w[1] > 0.0  # discharging


def test_converter_storage_charges_up_to_its_power_limit() -> None:
    storage = [
        {
            "id": "E",
            "chainage_m": 20000.0,
            "tracks": ["T1"],
            "technology": "thevenin",
            "series_resistance_ohm": 0.02,
            "control": CONVERTER,
            "max_charge_power_w": 2e6,
        }
    ]
    res = solve_both(
        line(subs=[sub("S", 0.0)], trains=[train("B", 20000.0, -5e6)], storage=storage)
    )
    assert res.source_mode[1] == L.S_P_IN
    assert res.source_power_w[1] == pytest.approx(-2e6, rel=1e-12)
    assert res.train_voltage_v[0] == pytest.approx(3900.0, rel=1e-13)
    assert res.train_curtailed_w[0] == pytest.approx(3e6, rel=1e-10)


def test_converter_storage_regulates_below_its_power_limit() -> None:
    storage = [
        {
            "id": "E",
            "chainage_m": 20000.0,
            "tracks": ["T1"],
            "technology": "thevenin",
            "series_resistance_ohm": 0.02,
            "control": CONVERTER,
        }
    ]
    res = solve_both(
        line(subs=[sub("S", 0.0)], trains=[train("B", 20000.0, -1e6)], storage=storage)
    )
    v = 0.5 * (3700.0 + math.sqrt(3700.0**2 + 4.0 * 0.02 * 1e6))
    assert res.source_mode[1] == L.S_BASE
    assert res.train_voltage_v[0] == pytest.approx(v, rel=1e-12)


def test_train_beyond_a_section_gap_without_source_is_unfed() -> None:
    data = line(
        subs=[sub("S", 0.0)],
        trains=[train("A", 5000.0, 2e6), train("B", 30000.0, 3e6)],
        section_gaps=[{"id": "G", "track": "T1", "chainage_m": 20000.0}],
    )
    res = solve_both(data)
    assert res.train_mode[1] == L.T_UNFED
    assert res.train_power_w[1] == 0.0 and res.train_current_a[1] == 0.0
    r = 0.08 + RHO * 5000.0
    assert res.train_voltage_v[0] == pytest.approx(one_source_voltage(3600.0, r, 2e6), rel=1e-12)


def test_paralleling_post_with_zero_resistance_merges_nodes_exactly() -> None:
    # two identical tracks fed at 0, tied at 10 km; a train at the post sees both catenaries in
    # parallel up to the post: R = 0.08 + (rho_cat / 2 + rho_rail / 2) * x  (rails bonded too)
    x = 10000.0
    data = line(
        subs=[
            {
                "id": "S",
                "chainage_m": 0.0,
                "tracks": ["T1", "T2"],
                "no_load_voltage_v": 3600.0,
                "internal_resistance_ohm": 0.08,
            }
        ],
        trains=[train("A", x, 5e6)],
        paralleling_posts=[{"id": "P", "chainage_m": x, "tracks": ["T1", "T2"]}],
    )
    add_track(data, "T2", 40000.0)
    res = solve_both(data)
    r = 0.08 + RHO * x / 2.0
    assert res.train_voltage_v[0] == pytest.approx(one_source_voltage(3600.0, r, 5e6), rel=1e-12)


def test_tie_with_resistance() -> None:
    # train on T2 which is fed only through a post of 0.1 ohm per connection at 0 km
    data = line(
        subs=[sub("S", 0.0)],
        trains=[train("A", 0.0, 3e6, cond="T2")],
        paralleling_posts=[
            {"id": "P", "chainage_m": 0.0, "tracks": ["T1", "T2"], "resistance_ohm": 0.1}
        ],
    )
    add_track(data, "T2", 1000.0)
    res = solve_both(data)
    assert res.train_voltage_v[0] == pytest.approx(
        one_source_voltage(3600.0, 0.08 + 0.2, 3e6), rel=1e-12
    )


def test_onboard_storage_absorbs_regeneration_before_the_line() -> None:
    res = solve_checked(
        line(
            subs=[sub("S", 0.0, reversible=True)],
            trains=[train("B", 1000.0, -3e6, onboard_storage_max_w=1e6)],
        ),
        "sparse",
    )[1]
    assert res.train_onboard_w[0] == pytest.approx(1e6)
    assert res.train_power_w[0] == pytest.approx(-2e6, rel=1e-12)
