"""netsim's power solver against an independent circuit simulator (ngspice).

The SPICE export is proven on closed forms in test_spice_netlist.py; here it judges the
solver, on hand-made networks that force each regime and on seeded random networks.

Tolerances: both solvers converge far below them (over 2200 random networks of every kind
the largest deviations were 3e-7 V, 5e-7 A and 7e-4 W on MW powers; ngspice's own
Kirchhoff residual, recomputed in Python, stays below 2e-7 A: docs/power-crosscheck.md).
A modelling difference - a wrong resistance, a missed tie, a wrong diode or curtailment
state - shows up at 1e-3 and above.
"""

from __future__ import annotations

import shutil
from typing import Any

import numpy as np
import pytest

from netsim.power.spice import max_deviations, random_snapshot, solve_with_ngspice
from tests.power.builders import add_track, conductor, snapshot

try:
    from netsim.power.snapshot import solve_snapshot_data
except ImportError as exc:  # the power solver branch is not merged yet
    solve_snapshot_data = None
    IMPORT_PROBLEM = f"netsim.power.snapshot.solve_snapshot_data not importable: {exc}"
else:
    IMPORT_PROBLEM = ""

pytestmark = [
    pytest.mark.service,
    pytest.mark.skipif(shutil.which("ngspice") is None, reason="ngspice not installed"),
    pytest.mark.skipif(solve_snapshot_data is None, reason=IMPORT_PROBLEM),
]

VOLT_TOL_REL = 1e-7  # of the nominal voltage: 0.3 mV at 3 kV
CURRENT_TOL_A = 1e-4
POWER_TOL_REL = 1e-7  # of the largest train power of the case
RANDOM_SEEDS = range(60)
HEAVY_SEEDS = range(1000, 1025)  # load_scale 4: deep into the low-voltage limitation
LIMIT_SEEDS = range(3000, 3040)  # substation current limits
STORAGE_SEEDS = range(4000, 4025)  # storage models, converters, SOC and storage limits
TABLE_SEEDS = range(5000, 5030)  # load_scale 3, per-train limitation tables
INVERTER_SEEDS = range(6000, 6030)  # reversible substations with inverter thresholds
#: networks on which the solver, not ngspice, fails: see test_known_solver_failures. Empty
#: since powerfix (limits seeds 3002, 3014, 3028 and "substation at its current limit" were
#: fixed there; they are regression tests in test_current_limit_branches.py)
Case = tuple[dict[str, Any], dict[str, Any], list[str]]  # snapshot, ngspice result, problems


def tolerance(column: str, data: dict[str, Any]) -> float:
    if column.endswith("voltage_v"):
        return VOLT_TOL_REL * float(data["nominal_voltage_v"])
    if column.endswith("current_a"):
        return CURRENT_TOL_A
    return POWER_TOL_REL * max(abs(float(t["power_w"])) for t in data["trains"])


def disagreements(data: dict[str, Any], spice: dict[str, Any] | None = None) -> list[str]:
    """Every difference between netsim and ngspice on one snapshot, as readable lines."""
    spice = spice or solve_with_ngspice(data)
    ours = solve_snapshot_data(data)
    if not ours["converged"]:
        return [f"netsim did not converge ({ours['status']}: {ours['message']})"]
    out = [f"{col} differs by {dev:.3g}" for col, dev in max_deviations(spice, ours).items()
           if dev > tolerance(col, data)]  # fmt: skip
    for a, b in zip(spice["trains"], ours["trains"], strict=True):
        for key in ("limited", "unfed"):  # an unfed train's "limited" is a convention
            if a[key] != b[key] and not (key == "limited" and a["unfed"]):
                out.append(f"train {a['id']}: {key} {b[key]} (ngspice {a[key]})")
        umax = float(data["power_supply"]["max_voltage_v"])
        if abs(a["voltage_v"] - umax) > 1e-3 and a["binding"] != b["binding"]:
            out.append(f"train {a['id']}: binding {b['binding']} (ngspice {a['binding']})")
    for group in ("substations", "storage"):  # the piece, away from a piece boundary
        for a, b in zip(spice[group], ours[group], strict=True):
            if abs(a["current_a"]) > 1e-3 and a["binding"] != b["binding"]:
                out.append(f"{group} {a['id']}: binding {b['binding']} (ngspice {a['binding']})")
    return out


# --------------------------------------------------------------------- forced regimes


def line(subs: list[dict[str, Any]], trains: list[dict[str, Any]], **extra: Any) -> dict[str, Any]:
    """Track 't1' (20 km); ``subs``: (chainage, E, reversible); ``trains``: (chainage, P);
    ``extra``: power_supply keys."""
    supply = {
        "max_voltage_v": 3900.0, "min_voltage_v": 2000.0, "zero_power_voltage_v": 1000.0,
        "conductors": [conductor("t1", 0.04, 0.01)],
        "substations": [{"id": f"S{k}", "chainage_m": x, "tracks": ["t1"],
                         "no_load_voltage_v": e, "internal_resistance_ohm": 0.1,
                         "type": "reversible" if rev else "diode"}
                        for k, (x, e, rev) in enumerate(subs)],
    } | extra  # fmt: skip
    trains_ = [{"id": f"T{k}", "track": "t1", "chainage_m": x, "power_w": p}
               for k, (x, p) in enumerate(trains)]  # fmt: skip
    return snapshot({"t1": 20e3}, trains=trains_, **supply)


REGIMES = {
    "two substations feed one train": line([(0, 3600, False), (20e3, 3550, False)], [(7e3, 5e6)]),
    "diode blocks, regen to the reversible end": line(
        [(0, 3600, False), (20e3, 3600, True)], [(4e3, -0.8e6)]
    ),
    "surplus regen capped at max voltage": line([(0, 3600, False)], [(5e3, 1e6), (10e3, -5e6)]),
    "regen fully curtailed (line above max)": line([(0, 3950, True)], [(5e3, -2e6)]),
    "low-voltage limitation": line(
        [(0, 3600, False)], [(19e3, 4e6)], min_voltage_v=2950.0, zero_power_voltage_v=1000.0
    ),
    "section gap leaves a train unfed": line(
        [(0, 3600, False)], [(5e3, 1e6), (15e3, 1e6)],
        section_gaps=[{"id": "G", "track": "t1", "chainage_m": 10e3}],
    ),
    "storage absorbs regen, substation blocks": line(
        [(0, 3600, False)], [(12e3, -3e6)],
        storage=[{"id": "E", "chainage_m": 15e3, "tracks": ["t1"], "technology": "thevenin",
                  "open_circuit_voltage_v": 3650.0, "series_resistance_ohm": 0.2}],
    ),
}  # fmt: skip


def double_track_with_posts() -> dict[str, Any]:
    data = line([(0, 3600, False), (20e3, 3620, True)], [(6e3, 3e6), (14e3, -2.5e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.0)
    ps = data["power_supply"]
    for s in ps["substations"]:
        s["tracks"] = ["t1", "t2"]
    data["trains"].append({"id": "U", "track": "t2", "chainage_m": 9e3, "power_w": 2e6})
    ps["paralleling_posts"] = [
        {"id": "P1", "chainage_m": 10e3, "tracks": ["t1", "t2"]},
        {"id": "P2", "chainage_m": 15e3, "tracks": ["t1", "t2"], "resistance_ohm": 0.02,
         "bond_rails": False},
    ]  # fmt: skip
    return data


def separate_tracks(*, bond_rails: bool | None, regen_w: float) -> dict[str, Any]:
    """Track 2 fed by two diode substations of its own; posts (if any) tie catenaries only."""
    data = line([(0, 3600, False)], [(8e3, 2e6)])
    add_track(data, "t2", 20e3, cat=0.04, rail=0.01)
    ps = data["power_supply"]
    ps["substations"] += [
        {"id": f"S2{k}", "chainage_m": x, "tracks": ["t2"], "no_load_voltage_v": e,
         "internal_resistance_ohm": 0.1}
        for k, (x, e) in enumerate([(5e3, 3650.0), (15e3, 3600.0)])
    ]  # fmt: skip
    if bond_rails is not None:
        ps["paralleling_posts"] = [
            {"id": "P", "chainage_m": 10e3, "tracks": ["t1", "t2"], "bond_rails": bond_rails}
        ]
    if regen_w:
        data["trains"].append({"id": "B", "track": "t2", "chainage_m": 12e3,
                               "power_w": -regen_w})  # fmt: skip
    return data


REGIMES["double track, exact and resistive posts"] = double_track_with_posts()
# no load on track 2: its rectifiers carry nothing, the higher no-load voltage sets the level
REGIMES["isolated track without load"] = separate_tracks(bond_rails=None, regen_w=0.0)
# catenaries tied, rails not: track 2's regeneration has no return path and is curtailed
REGIMES["unbonded rails, regen without return"] = separate_tracks(bond_rails=False, regen_w=1e6)
REGIMES["unbonded rails, regen with return"] = separate_tracks(bond_rails=True, regen_w=1e6)
REGIMES["substation at its current limit"] = line([(0, 3600, False)], [(5e3, 4e6)])
REGIMES["substation at its current limit"]["power_supply"]["substations"][0] |= {
    "current_limit_a": 1000.0}  # fmt: skip
REGIMES["return current limit"] = line([(0, 3600, True)], [(5e3, -2e6)])
REGIMES["return current limit"]["power_supply"]["substations"][0] |= {
    "return_current_limit_a": 300.0}  # fmt: skip


def with_storage(trains: list[tuple[float, float]], **unit: Any) -> dict[str, Any]:
    data = line([(0, 3600, False)], trains)
    data["power_supply"]["storage"] = [{"id": "E", "chainage_m": 15e3, "tracks": ["t1"],
                                        "technology": "thevenin",
                                        "series_resistance_ohm": 0.2} | unit]  # fmt: skip
    return data


OCV = {"soc": [0.0, 1.0], "voltage_v": [3400.0, 3800.0]}
CONVERTER = {"control": {"mode": "converter", "charge_above_v": 3700.0,
                         "discharge_below_v": 3500.0},
             "open_circuit_voltage_v": 3600.0}  # fmt: skip
REGIMES |= {
    "battery at 30 % SOC": with_storage([(12e3, 3e6)], technology="battery", capacity_kwh=50.0,
                                        soc_initial=0.3, open_circuit_voltage=OCV),
    "supercapacitor": with_storage([(12e3, -2e6)], technology="supercapacitor",
                                   capacity_kwh=5.0, rated_voltage_v=3900.0, soc_initial=0.7),
    "converter discharging": with_storage([(14e3, 4e6)], **CONVERTER),
    "converter charging": with_storage([(14e3, -4e6)], **CONVERTER),
    "converter idle": with_storage([(3e3, 0.5e6)], **CONVERTER),
    "storage at its discharge power limit": with_storage(
        [(14e3, 4e6)], open_circuit_voltage_v=3700.0, max_discharge_power_w=1e6),
    "storage at its charge current limit": with_storage(
        [(14e3, -4e6)], open_circuit_voltage_v=3600.0, max_charge_current_a=200.0),
    "full storage cannot charge": with_storage(
        [(14e3, -3e6)], open_circuit_voltage_v=3600.0, soc_initial=1.0),
    "empty storage cannot deliver": with_storage(
        [(14e3, 3e6)], open_circuit_voltage_v=3700.0, soc_initial=0.0),
}  # fmt: skip
REGIMES["train on its own limitation table"] = line([(0, 3600, False)], [(19e3, 4e6)])
REGIMES["train on its own limitation table"]["trains"][0]["traction_current_limitation"] = {
    "voltage_v": [1800.0, 2200.0, 3300.0], "power_fraction": [0.0, 0.4, 1.0]}  # fmt: skip
INVERTER = {"inverter_voltage_v": 3700.0}
REGIMES["inverter returns above its threshold"] = line([(0, 3600, True)], [(3e3, -1e6)])
REGIMES["inverter idle between its thresholds"] = line(
    [(0, 3650, False), (10e3, 3600, True)], [(2e3, 0.5e6)]
)
REGIMES["inverter rectifies under traction"] = line([(0, 3600, True)], [(8e3, 3e6)])
for _name in (
    "inverter returns above its threshold",
    "inverter idle between its thresholds",
    "inverter rectifies under traction",
):
    REGIMES[_name]["power_supply"]["substations"][-1] |= INVERTER
REGIMES["on-board storage first"] = line([(0, 3600, False)], [(5e3, 1e6), (10e3, -5e6)])
REGIMES["on-board storage first"]["trains"][1]["onboard_storage_max_w"] = 2e6


def random_case(name: str) -> dict[str, Any]:
    """The random network called ``name`` in the tests ("seed 3", "heavy seed 1001", ...)."""
    kind, seed = name.rsplit(" ", 1)
    opts = {"seed": {}, "heavy seed": {"load_scale": 4.0},
            "limits seed": {"current_limits": True},
            "storage seed": {"storage_variety": True},
            "table seed": {"load_scale": 3.0, "limitation_tables": True},
            "inverter seed": {"inverter_thresholds": True}}[kind]  # fmt: skip
    return random_snapshot(np.random.default_rng(int(seed)), **opts)


@pytest.mark.parametrize("name", list(REGIMES))
def test_forced_regime_agrees_with_ngspice(name: str) -> None:
    assert disagreements(REGIMES[name]) == []


def test_forced_regimes_really_reach_their_regime() -> None:
    res = {name: solve_with_ngspice(data) for name, data in REGIMES.items()}
    assert res["diode blocks, regen to the reversible end"]["substations"][0]["conducting"] is False
    capped = res["surplus regen capped at max voltage"]["trains"][1]
    assert capped["voltage_v"] == pytest.approx(3900.0) and capped["curtailed_w"] > 1e6
    assert res["regen fully curtailed (line above max)"]["trains"][0]["current_a"] == 0.0
    assert res["low-voltage limitation"]["trains"][0]["limited"] is True
    assert res["train on its own limitation table"]["trains"][0]["limited"] is True
    assert res["inverter returns above its threshold"]["substations"][0]["binding"] == "inverting"
    assert res["inverter idle between its thresholds"]["substations"][1]["current_a"] == 0.0
    assert res["inverter rectifies under traction"]["substations"][0]["binding"] == "conducting"
    assert res["section gap leaves a train unfed"]["trains"][1]["unfed"] is True
    pieces = {name: r["storage"][0]["binding"] for name, r in res.items() if r["storage"]}
    assert pieces["converter discharging"] == "discharging"
    assert pieces["storage at its discharge power limit"] == "power_limit"
    assert pieces["storage at its charge current limit"] == "current_limit_in"
    assert res["converter idle"]["storage"][0]["current_a"] == 0.0
    assert res["full storage cannot charge"]["storage"][0]["current_a"] == 0.0
    storage = res["storage absorbs regen, substation blocks"]
    assert storage["storage"][0]["current_a"] < 0 and not storage["substations"][0]["conducting"]


# --------------------------------------------------------------------- random networks


@pytest.fixture(scope="module")
def random_cases() -> dict[str, Case]:
    names = [f"seed {s}" for s in RANDOM_SEEDS] + [f"heavy seed {s}" for s in HEAVY_SEEDS]
    names += [f"limits seed {s}" for s in LIMIT_SEEDS]
    names += [f"storage seed {s}" for s in STORAGE_SEEDS]
    names += [f"table seed {s}" for s in TABLE_SEEDS]
    names += [f"inverter seed {s}" for s in INVERTER_SEEDS]
    cases = {n: random_case(n) for n in names}
    out = {}
    for name, data in cases.items():
        spice = solve_with_ngspice(data)
        out[name] = (data, spice, disagreements(data, spice))
    return out


def test_random_networks_agree_with_ngspice(
    random_cases: dict[str, Case],
) -> None:
    bad = {name: problems for name, (_, _, problems) in random_cases.items() if problems}
    assert bad == {}


def test_random_networks_exercise_every_regime(
    random_cases: dict[str, Case],
) -> None:
    """The random draw is only a cross-check if it reaches the non-smooth regimes."""
    seen = {"blocked": 0, "capped": 0, "limited": 0, "storage": 0, "posts": 0, "limit": 0}
    seen["on own table"] = seen["inverting"] = 0
    for data, res, _ in random_cases.values():
        seen["on own table"] += any(
            t["limited"] and "traction_current_limitation" in d
            for t, d in zip(res["trains"], data["trains"], strict=True)
        )
        seen["inverting"] += any(s["binding"] == "inverting" for s in res["substations"])
        seen["blocked"] += any(not s["conducting"] for s in res["substations"])
        seen["capped"] += any(t["binding"] == "max_voltage" for t in res["trains"])
        seen["limited"] += any(t["limited"] for t in res["trains"])
        seen["storage"] += bool(res["storage"])
        seen["posts"] += bool(data["power_supply"].get("paralleling_posts"))
        seen["limit"] += any(s["binding"].endswith("current_limit") for s in res["substations"])
    # current limits bind rarely at these loads: they are covered mainly by the forced regimes
    # and test_current_limit_branches.py
    assert min(n for k, n in seen.items() if k != "limit") >= 3, seen
    assert seen["limit"] >= 1, seen
