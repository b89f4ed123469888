"""The SPICE exporter itself, proven against closed forms before it judges the solver."""

from __future__ import annotations

import math
import shutil
from typing import Any

import numpy as np
import pytest

from netsim.errors import InputError, SolverError
from netsim.power.spice import (
    parse_ascii_raw,
    random_snapshot,
    run_ngspice,
    snapshot_to_netlist,
    solve_with_ngspice,
)
from tests.power.builders import SUPPLY_KEYS, add_track, conductor, snapshot


def needs_ngspice(test: Any) -> Any:
    """Runs the external ngspice program: a ``service`` test, skipped when it is absent."""
    skip = pytest.mark.skipif(shutil.which("ngspice") is None, reason="ngspice not installed")
    return pytest.mark.service(skip(test))


REL = 1e-9  # ngspice with the exporter's options lands ~1e-12 from the closed forms


def line(
    *, length_m: float = 20e3, cat: float = 0.04, rail: float = 0.01, **elements: Any
) -> dict[str, Any]:
    """A single-track snapshot (track 't1'); ``elements``: power_supply keys, or trains."""
    supply = {"max_voltage_v": 3900.0, "min_voltage_v": 2000.0,
              "conductors": [conductor("t1", cat, rail)]}  # fmt: skip
    supply |= {k: v for k, v in elements.items() if k in SUPPLY_KEYS}
    data = snapshot({"t1": length_m}, trains=elements.get("trains", []), **supply)
    data |= {k: v for k, v in elements.items() if k not in SUPPLY_KEYS | {"trains"}}
    return data


def sub(name: str, pos: float, e: float, r: float, reversible: bool = False) -> dict[str, Any]:
    kind = "reversible" if reversible else "diode"
    return {"id": name, "chainage_m": pos, "tracks": ["t1"], "no_load_voltage_v": e,
            "internal_resistance_ohm": r, "type": kind}  # fmt: skip


def train(name: str, pos: float, p: float, cond: str = "t1") -> dict[str, Any]:
    return {"id": name, "track": cond, "chainage_m": pos, "power_w": p}


def one_source_voltage(e: float, r: float, p: float) -> float:
    return 0.5 * (e + math.sqrt(e * e - 4 * r * p))


# --------------------------------------------------------------------- netlist structure


def test_zero_resistance_ties_are_shared_nodes_not_resistors() -> None:
    data = line(rail=0.0, substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 5e3, 1e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.01)
    ps = data["power_supply"]
    ps["substations"][0]["tracks"] = ["t1", "t2"]
    ps["paralleling_posts"] = [{"id": "P", "chainage_m": 5e3, "tracks": ["t1", "t2"]}]
    net = snapshot_to_netlist(data)
    src, tr = net.sources[0], net.trains[0]
    # 0 -> 5 km: the two catenaries in parallel; the ideal t1 rail is one node, and the t2
    # rail segment is tied to it at both ends (substation and post): no resistor at all
    feed = [r.ohm for r in net.resistors if {r.a, r.b} == {src.pos, tr.cat}]
    assert feed == [pytest.approx(0.2)] * 2
    # 5 -> 20 km: dangling ends (t1 catenary, t2 catenary, t2 rail), no current but present
    assert sorted(r.ohm for r in net.resistors) == pytest.approx([0.15, 0.2, 0.2, 0.6, 0.6])
    assert src.neg == tr.rail  # the ideal rail is a single node


def test_every_island_gets_its_own_reference() -> None:
    data = line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 5e3, 1e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.01)
    data["power_supply"]["substations"].append(dict(sub("S2", 0, 3600, 0.1), tracks=["t2"]))
    data["trains"].append(train("B", 5e3, 1e6, "t2"))
    text = snapshot_to_netlist(data).text
    assert text.count(" 0 DC") == 2  # each island's source sits on its own ground rail


def test_bad_input_names_the_field() -> None:
    data = line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 25e3, 1e6)])
    with pytest.raises(InputError, match=r"trains\[0\].conductor: position 25000"):
        snapshot_to_netlist(data)
    data["trains"][0].update(chainage_m=1e3, track="nope")
    with pytest.raises(InputError, match="unknown conductor 'nope'"):
        snapshot_to_netlist(data)
    del data["power_supply"]["substations"][0]["no_load_voltage_v"]
    data["trains"][0]["track"] = "t1"
    with pytest.raises(InputError, match=r"substations\[0\].no_load_voltage_v: is required"):
        snapshot_to_netlist(data)


def test_features_the_export_does_not_model_are_refused_by_name() -> None:
    data = line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 5e3, 1e6)])
    data["trains"][0]["pantograph_count"] = 2
    with pytest.raises(SolverError, match=r"trains\[0\]\.pantograph_count = 2 is not modelled"):
        snapshot_to_netlist(data)
    del data["trains"][0]["pantograph_count"]
    data["earth_conductance_s_per_km"] = 0.5
    with pytest.raises(SolverError, match="earth_conductance_s_per_km is not modelled"):
        snapshot_to_netlist(data)


def test_parse_ascii_raw_reads_variables_by_name() -> None:
    raw = "Title: x\nVariables:\n\t0\tv(a)\tvoltage\n\t1\ti(v1)\tcurrent\n"
    raw += "Values:\n 0\t1.5e+03\n\t-2\n"
    assert parse_ascii_raw(raw) == {"v(a)": 1500.0, "i(v1)": -2.0}
    with pytest.raises(SolverError, match="2 variables but 1 values"):
        parse_ascii_raw(raw.replace("\t-2\n", ""))


def test_missing_ngspice_is_a_clear_error() -> None:
    data = line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 5e3, 1e6)])
    with pytest.raises(SolverError, match="not found on PATH"):
        run_ngspice(snapshot_to_netlist(data), ngspice="no-such-ngspice-binary")


def test_failing_program_and_exhausted_budget_are_clear_errors() -> None:
    net = snapshot_to_netlist(
        line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 5e3, 1e6)])
    )
    false, true = shutil.which("false") or "/bin/false", shutil.which("true") or "/bin/true"
    with pytest.raises(SolverError, match=r"ngspice failed \(exit 1\)"):
        run_ngspice(net, ngspice=false)  # a program that exits with status 1
    with pytest.raises(SolverError, match="time budget"):
        run_ngspice(net, timeout_s=0.0, ngspice=true)


# --------------------------------------------------------------------- closed forms


@needs_ngspice
@pytest.mark.parametrize("rail", [0.0, 0.011])
@pytest.mark.parametrize("p", [0.5e6, 4e6, 6.5e6])
def test_one_train_one_source_closed_form(rail: float, p: float) -> None:
    e, r, x = 3600.0, 0.08, 7.5e3
    res = solve_with_ngspice(line(rail=rail, substations=[sub("S", 0, e, r)],
                                  trains=[train("A", x, p)]))  # fmt: skip
    loop = r + (0.04 + rail) * x / 1000
    v = one_source_voltage(e, loop, p)
    (t,) = res["trains"]
    assert t["voltage_v"] == pytest.approx(v, rel=REL)
    assert t["current_a"] == pytest.approx(p / v, rel=REL)
    assert res["substations"][0]["current_a"] == pytest.approx(p / v, rel=REL)
    assert res["losses_w"] == pytest.approx((p / v) ** 2 * (loop - r), rel=1e-8)
    assert abs(res["balance_error_w"]) < 1e-6 * p
    assert res["ngspice_residual_a"] < 1e-6


@needs_ngspice
@pytest.mark.parametrize("x", [2e3, 10e3, 17e3])
def test_train_between_two_substations_is_fed_by_their_thevenin_equivalent(x: float) -> None:
    e1, r1, e2, r2, p, per_km = 3600.0, 0.08, 3550.0, 0.12, 6e6, 0.04 + 0.01
    res = solve_with_ngspice(line(substations=[sub("S1", 0, e1, r1), sub("S2", 20e3, e2, r2)],
                                  trains=[train("A", x, p)]))  # fmt: skip
    ra, rb = r1 + per_km * x / 1000, r2 + per_km * (20e3 - x) / 1000
    e_th, r_th = (e1 * rb + e2 * ra) / (ra + rb), ra * rb / (ra + rb)
    v = one_source_voltage(e_th, r_th, p)
    assert res["trains"][0]["voltage_v"] == pytest.approx(v, rel=REL)
    s1, s2 = res["substations"]
    assert s1["current_a"] == pytest.approx((e1 - v) / ra, rel=REL)
    assert s2["current_a"] == pytest.approx((e2 - v) / rb, rel=REL)


@needs_ngspice
def test_diode_blocks_and_the_regeneration_goes_to_the_reversible_substation() -> None:
    p, e, r, per_km = -0.8e6, 3600.0, 0.1, 0.05
    res = solve_with_ngspice(line(substations=[sub("D", 0, e, r), sub("R", 20e3, e, r, True)],
                                  trains=[train("G", 4e3, p)]))  # fmt: skip
    rb = r + per_km * 16
    v = one_source_voltage(e, rb, p)
    assert res["trains"][0]["voltage_v"] == pytest.approx(v, rel=REL)
    diode, rev = res["substations"]
    assert diode["conducting"] is False
    assert diode["current_a"] == 0.0
    assert diode["voltage_v"] == pytest.approx(v, rel=REL)  # no current: busbar at the train
    assert diode["voltage_v"] > e
    assert rev["current_a"] == pytest.approx((e - v) / rb, rel=REL)
    assert rev["current_a"] < 0  # returned to the grid


@needs_ngspice
def test_surplus_regeneration_is_curtailed_exactly_at_max_voltage() -> None:
    umax, pc, per_km = 3900.0, 1e6, 0.05
    trains = [train("C", 5e3, pc), train("G", 10e3, -5e6)]
    res = solve_with_ngspice(line(substations=[sub("D", 0, 3600, 0.1)], trains=trains))
    rgc = per_km * 5
    vc = one_source_voltage(umax, rgc, pc)
    c, g = res["trains"]
    assert g["voltage_v"] == pytest.approx(umax, rel=1e-12)
    assert c["voltage_v"] == pytest.approx(vc, rel=REL)
    accepted = pc + (pc / vc) ** 2 * rgc
    assert -g["power_w"] == pytest.approx(accepted, rel=REL)
    assert g["curtailed_w"] == pytest.approx(5e6 - accepted, rel=REL)
    assert res["substations"][0]["conducting"] is False
    assert res["substations"][0]["voltage_v"] == pytest.approx(vc, rel=REL)


@needs_ngspice
def test_regeneration_fully_curtailed_when_the_line_is_already_above_max_voltage() -> None:
    res = solve_with_ngspice(line(substations=[sub("R", 0, 3950, 0.1, True)],
                                  trains=[train("G", 5e3, -2e6)]))  # fmt: skip
    (g,) = res["trains"]
    assert g["current_a"] == 0.0
    assert g["voltage_v"] == pytest.approx(3950, rel=REL)
    assert g["curtailed_w"] == pytest.approx(2e6, rel=REL)


@needs_ngspice
def test_overload_beyond_collapse_is_reported_not_returned() -> None:
    e, r = 3600.0, 0.5
    data = line(substations=[sub("S", 0, e, r)], trains=[train("A", 1e3, 1.2 * e * e / (4 * r))])
    data["power_supply"]["low_voltage_limitation"] = False  # with it, the train backs off instead
    with pytest.raises(SolverError, match=r"collapse|no operating point"):
        solve_with_ngspice(data)


@needs_ngspice
def test_random_snapshots_balance_power_and_satisfy_kirchhoff() -> None:
    solved = 0
    for seed in range(15):
        try:
            res = solve_with_ngspice(random_snapshot(np.random.default_rng(seed)))
        except SolverError:
            continue  # an infeasible draw (voltage collapse) is allowed here
        solved += 1
        scale = sum(abs(t["power_w"]) for t in res["trains"])
        assert abs(res["balance_error_w"]) < 1e-8 * scale
        assert res["ngspice_residual_a"] < 1e-5
    assert solved >= 12


@needs_ngspice
def test_low_voltage_limitation_closed_form() -> None:
    # below u1 the power is P (V - u0) / (u1 - u0): with V = E - R I and I = P_eff / V,
    # V^2 - (E - k) V - k u0 = 0 with k = R P / (u1 - u0)
    e, r, p, u1, u0 = 3600.0, 0.8, 4e6, 3000.0, 1000.0
    data = line(cat=0.01, rail=0.0, substations=[sub("S", 0, e, r)],
                trains=[train("A", 0.0, p)], min_voltage_v=u1, zero_power_voltage_v=u0)  # fmt: skip
    k = r * p / (u1 - u0)
    v = 0.5 * ((e - k) + math.sqrt((e - k) ** 2 + 4 * k * u0))
    (t,) = solve_with_ngspice(data)["trains"]
    assert u0 < v < u1
    assert t["limited"] is True
    assert t["voltage_v"] == pytest.approx(v, rel=REL)
    assert t["power_w"] == pytest.approx(p * (v - u0) / (u1 - u0), rel=REL)


@needs_ngspice
@pytest.mark.parametrize("segment", [0, 1])
def test_limitation_table_closed_form(segment: int) -> None:
    # on segment j of a table, lam = f_j + s (V - u_j): V (E - V) / R = P lam(V) gives
    # V^2 + (R P s - E) V + R P (f_j - s u_j) = 0 (the high root)
    volts, fracs = [1800.0, 2200.0, 2700.0], [0.0, 0.4, 1.0]
    e, r = 3600.0, 1.0
    p = (10.0e6, 4.0e6)[segment]
    table = {"voltage_v": volts, "power_fraction": fracs}
    data = line(cat=0.01, rail=0.0, substations=[sub("S", 0, e, r)],
                trains=[train("A", 0.0, p) | {"traction_current_limitation": table}])  # fmt: skip
    s = (fracs[segment + 1] - fracs[segment]) / (volts[segment + 1] - volts[segment])
    b, c = r * p * s - e, r * p * (fracs[segment] - s * volts[segment])
    v = 0.5 * (-b + math.sqrt(b * b - 4 * c))
    assert volts[segment] < v < volts[segment + 1]
    (t,) = solve_with_ngspice(data)["trains"]
    assert t["limited"] is True
    assert t["voltage_v"] == pytest.approx(v, rel=REL)
    assert t["power_w"] == pytest.approx(p * float(np.interp(v, volts, fracs)), rel=REL)


@needs_ngspice
def test_train_in_a_section_without_source_is_unfed() -> None:
    data = line(substations=[sub("S", 0, 3600, 0.1)],
                trains=[train("A", 5e3, 1e6), train("B", 15e3, 1e6)],
                section_gaps=[{"id": "G", "track": "t1", "chainage_m": 10e3}])  # fmt: skip
    a, b = solve_with_ngspice(data)["trains"]
    assert a["unfed"] is False and a["voltage_v"] > 3000
    assert b["unfed"] is True and b["current_a"] == 0.0


@needs_ngspice
def test_resistive_paralleling_post_is_a_star_to_its_busbar() -> None:
    # two identical tracks fed at 0, a post at the train's position: by symmetry the post
    # carries half of the train's current through each of its two arms (0.5 + 0.5 ohm)
    data = line(rail=0.0, substations=[sub("S", 0, 3600, 0.1)], trains=[train("A", 10e3, 2e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.0)
    data["power_supply"]["substations"][0]["tracks"] = ["t1", "t2"]
    data["power_supply"]["paralleling_posts"] = [
        {"id": "P", "chainage_m": 10e3, "tracks": ["t1", "t2"], "resistance_ohm": 0.5}
    ]
    (t,) = solve_with_ngspice(data)["trains"]
    # track 1 direct (0.4 ohm) in parallel with track 2 + both arms (0.4 + 1.0 ohm)
    loop = 0.1 + 0.4 * 1.4 / 1.8
    assert t["voltage_v"] == pytest.approx(one_source_voltage(3600, loop, 2e6), rel=REL)


def two_separate_tracks(*, regen_w: float, bond_rails: bool | None) -> dict[str, Any]:
    data = line(substations=[sub("S1", 0, 3600, 0.1)], trains=[train("A", 8e3, 2e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.01)
    ps = data["power_supply"]
    ps["substations"] += [dict(sub("S2", 5e3, 3650, 0.1), tracks=["t2"]),
                          dict(sub("S3", 15e3, 3600, 0.1), tracks=["t2"])]  # fmt: skip
    if regen_w:
        data["trains"].append(train("B", 12e3, -regen_w, "t2"))
    if bond_rails is not None:
        ps["paralleling_posts"] = [
            {"id": "P", "chainage_m": 10e3, "tracks": ["t1", "t2"], "bond_rails": bond_rails}
        ]
    return data


@needs_ngspice
def test_unloaded_track_sits_at_its_highest_no_load_voltage() -> None:
    res = solve_with_ngspice(two_separate_tracks(regen_w=0.0, bond_rails=None))
    _, s2, s3 = res["substations"]
    assert res["trains"][0]["voltage_v"] == pytest.approx(
        one_source_voltage(3600, 0.1 + 0.05 * 8, 2e6), rel=REL
    )
    assert (s2["conducting"], s3["conducting"]) == (True, False)
    assert s2["current_a"] == pytest.approx(0.0, abs=1e-9)
    assert s2["voltage_v"] == pytest.approx(3650.0, rel=REL)
    assert s3["voltage_v"] == pytest.approx(3650.0, rel=REL)  # no current: same level


@needs_ngspice
def test_regeneration_without_return_path_is_curtailed_entirely() -> None:
    # catenaries tied, rails not: B's current could only return through track 2's rail and
    # its rectifiers, which cannot take current back; B is capped and delivers nothing
    res = solve_with_ngspice(two_separate_tracks(regen_w=1e6, bond_rails=False))
    a, b = res["trains"]
    assert a["voltage_v"] == pytest.approx(one_source_voltage(3600, 0.5, 2e6), rel=REL)
    assert b["current_a"] == pytest.approx(0.0, abs=1e-9)
    assert b["curtailed_w"] == pytest.approx(1e6, rel=REL)
    assert [s["conducting"] for s in res["substations"]] == [True, False, False]


@needs_ngspice
def test_substation_at_its_current_limit_drives_the_train_into_limitation() -> None:
    # natural current 1.27 kA > 1 kA. On the normal branch a binding current limit is
    # infeasible for a constant-power load ((E - R I) I grows with I), so the train must
    # take less: P (V - u0)/(u1 - u0) = V I_max with u0 = 1000, u1 = 2000 -> V = 4000/3
    data = line(substations=[dict(sub("S", 0, 3600, 0.1), current_limit_a=1000.0)],
                trains=[train("A", 5e3, 4.0e6)], zero_power_voltage_v=1000.0)  # fmt: skip
    res = solve_with_ngspice(data)
    (t,), (s,) = res["trains"], res["substations"]
    assert (s["binding"], s["current_a"]) == ("current_limit", 1000.0)
    assert t["limited"] is True
    assert t["voltage_v"] == pytest.approx(4000.0 / 3.0, rel=REL)
    assert s["voltage_v"] == pytest.approx(4000.0 / 3.0 + 0.05 * 5 * 1000.0, rel=REL)


@needs_ngspice
def test_return_current_limit_caps_what_a_reversible_substation_takes_back() -> None:
    # 2 MW of regeneration, the substation returns at most 300 A: the train sits at max
    # voltage and delivers 3900 V x 300 A, the rest is curtailed
    data = line(substations=[dict(sub("S", 0, 3600, 0.1, True), return_current_limit_a=300.0)],
                trains=[train("G", 5e3, -2e6)])  # fmt: skip
    res = solve_with_ngspice(data)
    (g,), (s,) = res["trains"], res["substations"]
    assert (s["binding"], s["current_a"]) == ("return_current_limit", -300.0)
    assert g["voltage_v"] == pytest.approx(3900.0, rel=REL)
    assert g["current_a"] == pytest.approx(-300.0, rel=REL)
    assert g["curtailed_w"] == pytest.approx(2e6 - 3900.0 * 300.0, rel=REL)
    assert s["voltage_v"] == pytest.approx(3900.0 - 0.05 * 5 * 300.0, rel=REL)


@needs_ngspice
def test_onboard_storage_takes_regeneration_before_the_line() -> None:
    # 2 MW of regeneration, 1.5 MW absorbed on board: the line gets 0.5 MW
    data = line(substations=[sub("S", 0, 3600, 0.1, True)], trains=[train("G", 5e3, -2e6)])
    data["trains"][0]["onboard_storage_max_w"] = 1.5e6
    (g,) = solve_with_ngspice(data)["trains"]
    assert g["onboard_storage_w"] == 1.5e6
    assert g["requested_w"] == -2e6
    assert g["power_w"] == pytest.approx(-0.5e6, rel=REL)
    assert g["voltage_v"] == pytest.approx(one_source_voltage(3600, 0.35, -0.5e6), rel=REL)


def storage_line(**storage: Any) -> dict[str, Any]:
    """A train fed only by one storage unit at the same point (Thevenin loop: R only)."""
    unit = {"id": "E", "chainage_m": 0.0, "tracks": ["t1"], "series_resistance_ohm": 0.2,
            "technology": "thevenin", "soc_min": 0.0, "soc_max": 1.0}  # fmt: skip
    return line(rail=0.0, storage=[unit | storage], trains=[train("A", 0.0, 2e6)])


@needs_ngspice
@pytest.mark.parametrize(
    ("storage", "emf"),
    [
        ({"open_circuit_voltage_v": 3650.0}, 3650.0),
        ({"technology": "battery", "capacity_kwh": 100.0, "soc_initial": 0.25,
          "open_circuit_voltage": {"soc": [0.0, 1.0], "voltage_v": [3400.0, 3800.0]}},
         3500.0),
        ({"technology": "supercapacitor", "capacity_kwh": 10.0, "rated_voltage_v": 3900.0,
          "soc_initial": 0.81}, 3900.0 * 0.9),
    ],
)  # fmt: skip
def test_storage_models_give_their_open_circuit_voltage(
    storage: dict[str, Any], emf: float
) -> None:
    (t,) = solve_with_ngspice(storage_line(**storage))["trains"]
    assert t["voltage_v"] == pytest.approx(one_source_voltage(emf, 0.2, 2e6), rel=REL)


@needs_ngspice
def test_storage_converter_idles_between_its_thresholds_and_discharges_below() -> None:
    conv = {"control": {"mode": "converter", "charge_above_v": 3700.0,
                        "discharge_below_v": 3500.0}}  # fmt: skip
    res = solve_with_ngspice(storage_line(**conv, open_circuit_voltage_v=3600.0))
    # the train pulls the line below 3500 V: discharge law i = (3500 - u)/R
    assert res["trains"][0]["voltage_v"] == pytest.approx(
        one_source_voltage(3500.0, 0.2, 2e6), rel=REL
    )
    data = storage_line(**conv, open_circuit_voltage_v=3600.0)
    # the substation holds the line inside the band
    data["power_supply"]["substations"] = [sub("S", 0.0, 3600.0, 0.1)]
    data["trains"][0]["power_w"] = 1e5
    e, s = solve_with_ngspice(data)["storage"][0], solve_with_ngspice(data)["substations"][0]
    assert e["current_a"] == 0.0  # idle
    assert s["current_a"] == pytest.approx(1e5 / s["voltage_v"], rel=REL)


@needs_ngspice
def test_storage_power_and_soc_limits() -> None:
    # discharge power limited to 1 MW: the storage is a constant-power source, V = P / I
    data = storage_line(open_circuit_voltage_v=3650.0, max_discharge_power_w=1e6)
    data["power_supply"]["substations"] = [sub("S", 0.0, 3600.0, 0.1)]
    res = solve_with_ngspice(data)
    assert res["storage"][0]["power_w"] == pytest.approx(1e6, rel=REL)
    # at soc_min it cannot deliver at all: the substation feeds the train alone
    data = storage_line(open_circuit_voltage_v=3650.0, soc_initial=0.1, soc_min=0.1)
    data["power_supply"]["substations"] = [sub("S", 0.0, 3600.0, 0.1)]
    res = solve_with_ngspice(data)
    assert res["storage"][0]["current_a"] == 0.0
    assert res["trains"][0]["voltage_v"] == pytest.approx(
        one_source_voltage(3600.0, 0.1, 2e6), rel=REL
    )
