"""Current-limited sources feeding constant-power trains: the branch the solver returns.

A source at its current limit is a current source; with constant-power loads the network
then has two roots (or none on the normal branch). These are the cases the ngspice
cross-check found (docs/power-crosscheck.md): a wrong collapse, a silently wrong fast-path
answer, and the low-voltage branch returned where the high one exists. The closed forms
need no ngspice; the seeded networks are judged by it.
"""

from __future__ import annotations

import shutil
from typing import Any

import numpy as np
import pytest

from netsim.power.snapshot import solve_snapshot_data
from netsim.power.spice import random_snapshot, solve_with_ngspice
from tests.power.test_spice_crosscheck import disagreements, random_case
from tests.power.test_spice_netlist import line, sub, train

METHODS = ("fast", "sparse")


def limited_line(p_w: float) -> dict[str, Any]:
    # E = 3600 V, R = 0.1 ohm, 5 km of 0.04 + 0.01 ohm/km: 0.35 ohm to the train; 1 kA limit
    return line(substations=[dict(sub("S", 0, 3600, 0.1), current_limit_a=1000.0)],
                trains=[train("A", 5e3, p_w)], zero_power_voltage_v=1000.0)  # fmt: skip


@pytest.mark.parametrize("method", METHODS)
def test_current_limit_drives_the_train_into_its_limitation(method: str) -> None:
    # natural current 1.27 kA > 1 kA: at the limit the train must take P lam(V) = V I_max,
    # with lam = (V - 1000)/(2000 - 1000): 4e6 (V - 1000)/1000 = 1000 V -> V = 4000/3 V.
    # Formerly reported as voltage collapse at 81 % (the limit state's Newton landed on the
    # root V = P/I_max = 4000 V, where the diode would block).
    res = solve_snapshot_data(limited_line(4.0e6), method=method)
    assert res["status"] == "ok", res["message"]
    (t,), (s,) = res["trains"], res["substations"]
    assert t["voltage_v"] == pytest.approx(4000.0 / 3.0, rel=1e-9)
    assert s["current_a"] == pytest.approx(1000.0, rel=1e-12)
    assert s["voltage_v"] == pytest.approx(4000.0 / 3.0 + 0.25 * 1000.0, rel=1e-9)
    assert t["limited"] is True


@pytest.mark.parametrize("method", METHODS)
def test_below_the_limit_the_normal_branch_is_kept(method: str) -> None:
    # 3 MW: natural current (E - sqrt(E^2 - 4 R P)) / 2R = 903 A < 1 kA: Thevenin solution, the
    # high root V = (E + sqrt(E^2 - 4 R P)) / 2 (the low root also satisfies every law)
    res = solve_snapshot_data(limited_line(3.0e6), method=method)
    e, r, p = 3600.0, 0.35, 3.0e6
    assert res["status"] == "ok"
    assert res["trains"][0]["voltage_v"] == pytest.approx(
        0.5 * (e + (e * e - 4 * r * p) ** 0.5), rel=1e-9
    )
    assert res["substations"][0]["binding"] == "conducting"


@pytest.mark.parametrize("method", METHODS)
def test_demand_beyond_the_limit_without_limitation_is_a_collapse(method: str) -> None:
    # no low-voltage limitation: at the limit the source voltage E - R I_max = 3500 V bounds the
    # train's at 3500 - 0.25 x 1000 = 3250 V, so at most 3.25 MW of the 4 MW (factor 0.8125)
    data = limited_line(4.0e6)
    del data["power_supply"]["zero_power_voltage_v"]
    data["power_supply"]["low_voltage_limitation"] = False
    res = solve_snapshot_data(data, method=method)
    assert res["status"] == "voltage_collapse"
    assert res["max_load_factor"] == pytest.approx(0.8125, abs=1e-6)
    assert res["trains"][0]["voltage_v"] == pytest.approx(3250.0, rel=1e-6)


needs_ngspice = pytest.mark.skipif(shutil.which("ngspice") is None, reason="ngspice not installed")


@pytest.mark.service
@needs_ngspice
@pytest.mark.parametrize(
    "name",
    [
        "limits seed 3002",  # fast path's answer violated KCL (trains 20 V off)
        "limits seed 3014",  # reported collapse at 96 %
        "limits seed 3028",  # reported collapse at 34 %
        "limits seed 3207",  # fast path reported the limited substation at 3680.0 V
        "limits seed 3232",  # reported collapse
    ],
)
def test_formerly_failing_limit_networks_agree_with_ngspice(name: str) -> None:
    assert disagreements(random_case(name)) == []


def stress_case(seed: int) -> dict[str, Any]:
    """benchmarks/crosscheck_ngspice.py --current-limits --storage-variety --load-scale 2"""
    rng = np.random.default_rng(seed)
    return random_snapshot(rng, load_scale=2.0, current_limits=True, storage_variety=True)


@pytest.mark.service
@needs_ngspice
@pytest.mark.parametrize(
    "seed",
    [
        50036,  # "failed even without traction demand": cycled blocked <-> current limit
        50068,  # false collapse: the bisection's failure depended on its warm start
        50128,  # false collapse (Newton failed)
        50451,  # returned the 2214 V branch; the operated one is at 3481 V
    ],
)
def test_formerly_failing_stress_networks_agree_with_ngspice(seed: int) -> None:
    data = stress_case(seed)
    assert disagreements(data, solve_with_ngspice(data)) == []


@pytest.mark.service
@needs_ngspice
def test_operated_branch_is_the_high_voltage_one() -> None:
    ours = solve_snapshot_data(stress_case(50451))
    assert ours["trains"][0]["voltage_v"] > 3400.0  # not the 2214 V branch
    assert ours["substations"][0]["binding"] == "conducting"


@pytest.mark.parametrize(
    "data",
    [
        stress_case(50435),
        random_snapshot(np.random.default_rng(70112), load_scale=4.0, current_limits=True),
        random_snapshot(np.random.default_rng(70167), load_scale=4.0, current_limits=True),
    ],
    ids=["stress 50435", "limits x4 70112", "limits x4 70167"],
)
def test_one_train_behind_current_limits_is_the_closed_form(data: dict[str, Any]) -> None:
    # one train, every substation at its current limit: the train takes what the
    # limits give, P (V - u0)/(u1 - u0) = V sum(I_max) -> V = P u0 / (P - sum(I_max)(u1 - u0)),
    # whatever the line resistances. ngspice's active set finds no state on these three
    # (docs/power-crosscheck.md); before powerfix netsim reported a collapse
    (t,) = data["trains"]
    ps = data["power_supply"]
    assert not ps["storage"]
    p, i_max = float(t["power_w"]), sum(float(s["current_limit_a"]) for s in ps["substations"])
    u0, u1 = float(ps["zero_power_voltage_v"]), float(ps["min_voltage_v"])
    res = solve_snapshot_data(data)
    assert res["status"] == "ok"
    assert {s["binding"] for s in res["substations"]} == {"current_limit"}
    # (the compensated formulation of a floating section: currents to ~1e-12 relative)
    assert sum(s["current_a"] for s in res["substations"]) == pytest.approx(i_max, rel=1e-11)
    v = p * u0 / (p - i_max * (u1 - u0))
    assert res["trains"][0]["voltage_v"] == pytest.approx(v, rel=1e-9)


@pytest.mark.parametrize("method", ("fast", "sparse"))
def test_stepping_into_and_out_of_the_limit_matches_cold_solves(method: str) -> None:
    # a train's demand ramps 1 -> 4.5 -> 1 MW behind the 1 kA limit, warm-started step by
    # step: every step equals the cold solve of that instant (both closed-form branches:
    # Thevenin below 3.25 MW, V = P lam(V) / I_max above)
    from netsim.power.snapshot import parse_snapshot, solve_snapshot

    snap = parse_snapshot(limited_line(1.0e6))
    solver, _ = solve_snapshot(snap, method=method)
    for p in np.concatenate((np.linspace(1e6, 4.5e6, 15), np.linspace(4.5e6, 1e6, 15))):
        res = solver.solve(np.zeros(1, np.int64), np.array([5e3]), np.array([p]),
                           max_voltage_v=3900.0, min_voltage_v=2000.0,
                           zero_power_voltage_v=1000.0)  # fmt: skip
        cold = solve_snapshot_data(limited_line(float(p)), method="sparse")
        assert res.status == "ok"
        assert res.train_voltage_v[0] == pytest.approx(cold["trains"][0]["voltage_v"], rel=1e-9)
        if p > 3.25e6 * (1.0 + 1e-9):  # beyond (E - R_s I_max) I_max - R_line I_max^2
            assert res.train_voltage_v[0] == pytest.approx(p * 1000.0 / (p - 1e6), rel=1e-9)
        else:  # the high Thevenin root, also on the way down (the low branch exists there too)
            v = 0.5 * (3600.0 + (3600.0**2 - 4 * 0.35 * p) ** 0.5)
            assert res.train_voltage_v[0] == pytest.approx(v, rel=1e-9)


@pytest.mark.parametrize("seed", [3162, 3207])
def test_fast_path_answers_a_lone_source_at_its_limit_itself(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # one substation at its current limit is the only source of its section: its mode leaves
    # the catenary floating (1 - Zss/R = 0). The Woodbury elimination took that 1 x 1 zero
    # for a regular matrix (cond() of a scalar is 1) and returned trains ~1.7 kV off, which
    # only the verification caught; the fast path now hands the mode set to its compensated
    # formulation, whose own answer must pass the independent check
    import netsim.power.solver as solver_module

    rejected: list[str] = []
    verified = solver_module._verified

    def spy(*args: Any) -> bool:
        ok = verified(*args)
        if not ok and args[3] is not None and args[3][0].outcome.converged:
            rejected.append(type(args[2].run).__name__)
        return ok

    monkeypatch.setattr(solver_module, "_verified", spy)
    data = random_snapshot(np.random.default_rng(seed), current_limits=True)
    fast = solve_snapshot_data(data, method="fast")
    assert rejected == []
    sparse = solve_snapshot_data(data, method="sparse")
    for a, b in zip(fast["trains"], sparse["trains"], strict=True):
        assert a["voltage_v"] == pytest.approx(b["voltage_v"], rel=1e-9)
    assert fast["substations"][0]["binding"].endswith("current_limit")


def sweep_case(seed: int) -> dict[str, Any]:
    """The mix of every random option (limits, storage, tables, inverters), as in the ngspice
    sweeps of docs/power-crosscheck.md."""
    rng = np.random.default_rng(seed)
    return random_snapshot(rng, load_scale=(1.0, 2.0, 3.0)[seed % 3], current_limits=True,
                           storage_variety=True, limitation_tables=True,
                           inverter_thresholds=True)  # fmt: skip


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    ("seed", "expected_v"),
    [
        # dead-band substation idle, storage at its discharge power limit: the island was
        # taken as held and the active set cycled idle/inverting (false collapse at 91 %)
        (100224, None),
        # one current-limited substation, two trains on their tables: the valid root at
        # 2.7 kV lies between the invalid high one and a 0.3 kV one (false collapse at 77 %;
        # ngspice: 2688 and 2609 V)
        (100484, (2688.0, 2609.0)),
        # a dead-band substation and a current-limited one: Newton stalled on the state with
        # the limit, the recovery dropped the limit, and the active set cycled (false collapse
        # at 87 %; ngspice: the dead-band one rectifying 978 A, the other at its limit)
        (100853, (3439.0, 3130.0, 3266.0, 3263.0, 1935.0)),
        # four current-limited substations: the fast path's branch continuation took a
        # low start on the way and ended at 167 V where the sparse path and ngspice stay
        # at 2.9 kV (the continuation now follows its branch without low starts)
        (100668, (3627.0, 2920.0, 3659.0, 3011.0, 2850.0, 3634.0)),
        # a dead-band substation at its current limit feeding one train on its table: the
        # sparse Newton stepped onto the table's flat foot, where its section is held by a
        # current source only (a singular Jacobian), and gave up; it now halves that step.
        # The closed-form root is 1376 V
        (101357, (1376.0,)),
        # a current-limited substation and a supercapacitor at 17 % SOC charging at its power
        # limit: the active set cycled between "both at their limits" (whose only root is
        # 4.4 kV, where the substation would not be at its limit) and "the substation
        # conducting"; the valid state has the substation at its limit and the storage on
        # its Thevenin piece, found by the mode search (was a false collapse at 30 %)
        (101263, (1648.0,)),
        # a dead-band substation and two converter storage units: the high-voltage branch
        # folds at 97 % of the demand near the inverter threshold; the valid state is on the
        # low branch, every source delivering, one train limited at 1984 V (was a false
        # collapse at 97 %)
        (101026, (1984.0, 3574.0, 3569.0)),
    ],
)
def test_formerly_collapsing_sweep_networks(
    seed: int, expected_v: tuple[float, ...] | None, method: str
) -> None:
    res = solve_snapshot_data(sweep_case(seed), method=method)
    assert res["status"] == "ok", res["message"]
    if expected_v is not None:
        got = [t["voltage_v"] for t in res["trains"]]
        assert got == pytest.approx(expected_v, abs=1.0)


@pytest.mark.service
@needs_ngspice
@pytest.mark.parametrize("seed", [100110, 100224, 100484, 100668, 100853, 101026, 101263])
def test_formerly_failing_sweep_networks_agree_with_ngspice(seed: int) -> None:
    data = sweep_case(seed)
    assert disagreements(data, solve_with_ngspice(data)) == []


@pytest.mark.parametrize("method", METHODS)
def test_the_continuation_answer_is_kept_only_without_a_lower_voltage(method: str) -> None:
    # every source at its current limit (load x 3 of the mixed sweep, seed 103050): the fast
    # path's active set reached the 1.4 kV state ngspice reports, its branch continuation a
    # valid 0.2-0.6 kV one, and the comparison meant to keep the higher answer took the
    # minimum of each with 0 (so the continuation's always won)
    rng = np.random.default_rng(103050)
    data = random_snapshot(rng, load_scale=3.0, current_limits=True, storage_variety=True,
                           limitation_tables=True, inverter_thresholds=True)  # fmt: skip
    res = solve_snapshot_data(data, method=method)
    assert res["status"] == "ok", res["message"]
    got = [t["voltage_v"] for t in res["trains"]]
    assert got == pytest.approx([1423.0, 1405.0, 1420.0, 1403.0], abs=1.0)
