"""Property tests on random networks: both paths agree, physics holds, order does not matter."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.power.builders import conductor, snapshot, solve_both


def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Values on a grid (1 m for positions; positions closer than 1 mm are one point anyway)."""
    step = 1.0 if hi >= 1000.0 else (hi - lo) / 1000.0
    return st.integers(0, int((hi - lo) / step)).map(lambda k: lo + k * step)


# derandomized: the same 40 networks every run (CI must be reproducible); other seeds are
# explored by hand, see docs/power.md "Known limitations"
SETTINGS = settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


@st.composite
def networks(draw: st.DrawFn) -> dict[str, Any]:
    n_c = draw(st.integers(1, 3))
    lengths = [draw(_floats(5000.0, 50000.0)) for _ in range(n_c)]
    conductors = [
        {
            "id": f"C{k}",
            "length_m": lengths[k],
            "cat": draw(_floats(0.02, 0.2)),
            "rail": draw(st.sampled_from([0.0, 0.011, draw(_floats(0.005, 0.05))])),
        }
        for k in range(n_c)
    ]

    def where() -> tuple[list[str], float]:
        ks = draw(st.lists(st.integers(0, n_c - 1), min_size=1, max_size=n_c, unique=True))
        x = draw(_floats(0.0, min(lengths[k] for k in ks)))
        return [f"C{k}" for k in ks], x

    subs = []
    for k in range(draw(st.integers(1, 4))):
        conds, x = where()
        s = {
            "id": f"S{k}",
            "position_m": x,
            "conductors": conds,
            "no_load_voltage_v": draw(_floats(3400.0, 3700.0)),
            "internal_resistance_ohm": draw(_floats(0.03, 0.2)),
            "reversible": draw(st.booleans()),
        }
        if draw(st.booleans()):
            s["max_current_a"] = draw(_floats(1500.0, 6000.0))
        if s["reversible"] and draw(st.booleans()):
            s["inverter_voltage_v"] = s["no_load_voltage_v"] + draw(_floats(10.0, 250.0))
        subs.append(s)
    posts = []
    for k in range(draw(st.integers(0, 3))):
        conds, x = where()
        posts.append(
            {
                "id": f"P{k}",
                "position_m": x,
                "conductors": conds,
                "resistance_ohm": draw(st.sampled_from([0.0, 0.01])),
            }
        )
    storage = []
    for k in range(draw(st.integers(0, 2))):
        conds, x = where()
        e = {
            "id": f"E{k}",
            "position_m": x,
            "conductors": conds,
            "series_resistance_ohm": draw(_floats(0.02, 0.2)),
        }
        if draw(st.booleans()):
            e.update(
                control="converter",
                charge_above_v=draw(_floats(3650.0, 3800.0)),
                discharge_below_v=draw(_floats(3200.0, 3500.0)),
                max_charge_power_w=draw(_floats(5e5, 3e6)),
                max_discharge_power_w=draw(_floats(5e5, 3e6)),
            )
        else:
            e["open_circuit_voltage_v"] = draw(_floats(3400.0, 3700.0))
        storage.append(e)
    gaps = []
    if draw(st.booleans()):
        k = draw(st.integers(0, n_c - 1))
        gaps.append({"conductor": f"C{k}", "position_m": draw(_floats(0.0, lengths[k]))})
    trains = []
    for k in range(draw(st.integers(0, 8))):
        c = draw(st.integers(0, n_c - 1))
        trains.append(
            {
                "id": f"T{k}",
                "conductor": f"C{c}",
                "position_m": draw(_floats(0.0, lengths[c])),
                "power_w": draw(_floats(-6e6, 8e6)),
            }
        )
        if draw(st.integers(0, 3)) == 0:  # a train's own limitation table
            volts = sorted(set(draw(st.lists(_floats(800.0, 3200.0), min_size=2, max_size=4))))
            if len(volts) >= 2:
                fracs = sorted(draw(st.lists(_floats(0.0, 1.0), min_size=len(volts),
                                             max_size=len(volts))))  # fmt: skip
                trains[-1]["traction_current_limitation"] = {
                    "voltage_v": volts, "power_fraction": fracs}  # fmt: skip
    limitation = draw(st.booleans())
    for t in trains if not limitation else []:  # tables need the limitation on
        t.pop("traction_current_limitation", None)
    elements = {"subs": subs, "posts": posts, "storage": storage, "gaps": gaps}
    return _snapshot(conductors, elements, trains, limitation=limitation)


def _sited(item: dict[str, Any]) -> dict[str, Any]:
    """A drawn element (position, conductors) in the power_supply schema (chainage, tracks)."""
    out = {k: v for k, v in item.items() if k not in ("position_m", "conductors")}
    return out | {"chainage_m": item["position_m"], "tracks": item["conductors"]}


def _snapshot(
    conductors: list[dict[str, Any]],
    elements: dict[str, list[dict[str, Any]]],
    trains: list[dict[str, Any]],
    *,
    limitation: bool,
) -> dict[str, Any]:
    subs, posts, storage = elements["subs"], elements["posts"], elements["storage"]
    for s in subs:
        s["type"] = "reversible" if s.pop("reversible") else "diode"
        if "max_current_a" in s:
            s["current_limit_a"] = s.pop("max_current_a")
    for e in storage:
        e |= {"technology": "thevenin", "soc_min": 0.0, "soc_max": 1.0}
        if e.get("control") == "converter":
            e["control"] = {"mode": "converter", "charge_above_v": e.pop("charge_above_v"),
                            "discharge_below_v": e.pop("discharge_below_v")}  # fmt: skip
    supply = {
        "max_voltage_v": 3900,
        "min_voltage_v": 2000,
        "low_voltage_limitation": limitation,
        "conductors": [conductor(c["id"], c["cat"], c["rail"]) for c in conductors],
        "substations": [_sited(s) for s in subs],
        # a post on one track ties nothing: left out (the schema wants two)
        "paralleling_posts": [_sited(p) for p in posts if len(p["conductors"]) > 1],
        "storage": [_sited(e) for e in storage],
        "section_gaps": [
            {"id": f"G{k}", "track": g["conductor"], "chainage_m": g["position_m"]}
            for k, g in enumerate(elements["gaps"])
        ],
    }
    tracks = {c["id"]: c["length_m"] for c in conductors}
    moved = [
        {k: v for k, v in t.items() if k not in ("conductor", "position_m")}
        | {"track": t["conductor"], "chainage_m": t["position_m"]}
        for t in trains
    ]
    return snapshot(tracks, nominal_v=3000, trains=moved, **supply)


@SETTINGS
@given(networks())
def test_paths_agree_and_physics_holds(data: dict[str, Any]) -> None:
    res = solve_both(data)  # asserts KCL, balance, finiteness and agreement of the two paths
    assert res.status in ("ok", "voltage_collapse")
    if res.status == "voltage_collapse":
        assert 0.0 <= res.max_load_factor < 1.0
    assert np.all(res.train_curtailed_w >= -1e-6)


@SETTINGS
@given(networks(), st.randoms(use_true_random=False))
def test_results_do_not_depend_on_element_order(data: dict[str, Any], rnd: Any) -> None:
    base = solve_both(data)
    shuffled = dict(data, power_supply=dict(data["power_supply"]))
    for key in ("trains", "substations", "paralleling_posts", "storage"):
        where = data if key == "trains" else data["power_supply"]
        items = list(where[key])
        rnd.shuffle(items)
        (shuffled if key == "trains" else shuffled["power_supply"])[key] = items
    res = solve_both(shuffled)
    assert res.status == base.status
    if base.status != "ok":
        return

    def by_id(items: list[dict[str, Any]], values: np.ndarray) -> dict[str, float]:
        return {it["id"]: float(v) for it, v in zip(items, values, strict=True)}

    scale = 3900.0 * 1e-9
    a = by_id(data["trains"], base.train_voltage_v)
    b = by_id(shuffled["trains"], res.train_voltage_v)
    assert all(abs(a[k] - b[k]) <= scale for k in a)
    subs = data["power_supply"]["substations"]
    shuffled_subs = shuffled["power_supply"]["substations"]
    ns = len(subs)
    a = by_id(subs, base.source_current_a[:ns])
    b = by_id(shuffled_subs, res.source_current_a[:ns])
    assert all(abs(a[k] - b[k]) <= 1e-9 * max(1.0, abs(a[k])) + 1e-6 for k in a)
