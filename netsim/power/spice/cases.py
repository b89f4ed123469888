"""Seeded random snapshots and the comparison of two results, for cross-checks."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["COMPARED", "max_deviations", "random_snapshot"]


def random_snapshot(
    rng: np.random.Generator,
    *,
    load_scale: float = 1.0,
    current_limits: bool = False,
    storage_variety: bool = False,
    limitation_tables: bool = False,
    inverter_thresholds: bool = False,
) -> dict[str, Any]:
    """A random 3 kV snapshot for cross-checks (every conductor fed by a substation).

    1-3 conductors, 1-4 substations (diode or reversible), 0-3 paralleling posts, 0-2
    storage units, 1-8 trains consuming or regenerating 0.3-3 MW (times ``load_scale``;
    2-3 reaches the low-voltage limitation); max_voltage_v is drawn low enough that regen
    curtailment and blocking diodes both occur in a fair share of the cases. With
    ``current_limits`` (drawn last, so the rest of a seed's network is unchanged) half of
    the substations get a current_limit_a of 300-1500 A and half of the reversible ones a
    return_current_limit_a of 100-800 A. With ``storage_variety`` (drawn after that) each
    storage unit gets a random model (Thevenin, battery, supercapacitor), control (passive
    or converter), SOC and SOC limits, and current or power limits. With
    ``limitation_tables`` (drawn after that) half of the trains get their own random
    ``traction_current_limitation`` table (2-4 points between 1.2 and 3 kV, at least 50 V
    apart, the first fraction 0 or up to 0.3). With ``inverter_thresholds`` (drawn after that) every
    reversible substation and half of the others become reversible with an
    ``inverter_voltage_v`` 20-200 V above their no-load voltage.
    """
    n_cond = int(rng.integers(1, 4))
    line_m = float(rng.uniform(10e3, 40e3))
    conductors: list[dict[str, Any]] = [
        {"id": f"track{c + 1}", "length_m": line_m * (1 if c == 0 else float(rng.uniform(0.6, 1))),
         "cat": float(rng.uniform(0.03, 0.06)),
         "rail": 0.0 if rng.random() < 0.25 else float(rng.uniform(0.008, 0.02))}
        for c in range(n_cond)
    ]  # fmt: skip
    short_m = float(min(c["length_m"] for c in conductors))

    def subset(pos: float, at_least: int) -> list[str]:
        ids = [c["id"] for c in conductors if c["length_m"] >= pos]
        k = int(rng.integers(min(at_least, len(ids)), len(ids) + 1))
        return sorted(rng.choice(ids, size=max(k, 1), replace=False).tolist())

    subs: list[dict[str, Any]] = []
    n_subs = int(rng.integers(1, 5))
    for i in range(n_subs):  # spread along the line, so that most cases are feasible
        pos = float(rng.uniform(i, i + 1) * (short_m if i == 0 else line_m) / n_subs)
        subs.append({"id": f"SS{i + 1}", "chainage_m": pos, "tracks": subset(pos, 1),
                     "no_load_voltage_v": float(rng.uniform(3500, 3700)),
                     "internal_resistance_ohm": float(rng.uniform(0.05, 0.15)),
                     "type": "reversible" if rng.random() < 0.35 else "diode"})  # fmt: skip
    for c in conductors:  # every conductor fed by at least one substation
        if not any(c["id"] in s["tracks"] for s in subs):
            s = next(s for s in subs if s["chainage_m"] <= c["length_m"])
            s["tracks"] = sorted([*s["tracks"], c["id"]])
    posts: list[dict[str, Any]] = []
    for i in range(int(rng.integers(0, 4)) if n_cond > 1 else 0):
        pos = float(rng.uniform(0, short_m))
        posts.append({"id": f"PP{i + 1}", "chainage_m": pos, "tracks": subset(pos, 2)})
    storage: list[dict[str, Any]] = []
    for i in range(int(rng.integers(0, 3))):
        pos = float(rng.uniform(0, line_m))
        storage.append({"id": f"ESS{i + 1}", "chainage_m": pos, "tracks": subset(pos, 1),
                        "open_circuit_voltage_v": float(rng.uniform(3550, 3750)),
                        "series_resistance_ohm": float(rng.uniform(0.1, 0.5))})  # fmt: skip
    trains: list[dict[str, Any]] = []
    for i in range(int(rng.integers(1, 9))):
        c = conductors[int(rng.integers(n_cond))]
        power_w = load_scale * float(rng.uniform(0.3e6, 3.0e6))
        trains.append({"id": f"T{i + 1}", "track": c["id"],
                       "chainage_m": float(rng.uniform(0, c["length_m"])),
                       "power_w": power_w if rng.random() < 0.55 else -power_w})  # fmt: skip
    for sub in subs if current_limits else []:
        if rng.random() < 0.5:
            sub["current_limit_a"] = float(rng.uniform(300, 1500))
        if sub["type"] == "reversible" and rng.random() < 0.5:
            sub["return_current_limit_a"] = float(rng.uniform(100, 800))
    for unit in storage if storage_variety else []:
        unit.update(_storage_variety(rng))
    for t in trains if limitation_tables else []:
        if rng.random() < 0.5:
            t["traction_current_limitation"] = _limitation_table(rng)
    for sub in subs if inverter_thresholds else []:
        if sub["type"] == "reversible" or rng.random() < 0.5:
            sub["type"] = "reversible"
            sub["inverter_voltage_v"] = sub["no_load_voltage_v"] + float(rng.uniform(20, 200))
    supply = {"max_voltage_v": float(rng.uniform(3760, 3900)), "min_voltage_v": 2000.0,
              "zero_power_voltage_v": 1000.0, "low_voltage_limitation": True,
              "conductors": [{"track": c["id"], "catenary_resistance_ohm_per_km": c["cat"],
                              "rail_resistance_ohm_per_km": c["rail"]} for c in conductors],
              "substations": subs, "paralleling_posts": posts,
              "storage": [_storage_entry(u) for u in storage]}  # fmt: skip
    return {"nominal_voltage_v": 3000.0,
            "tracks": [{"id": c["id"], "length_m": c["length_m"]} for c in conductors],
            "power_supply": supply, "trains": trains}  # fmt: skip


def _storage_entry(unit: dict[str, Any]) -> dict[str, Any]:
    """A drawn storage unit in the power_supply schema (SOC window 0-1 unless drawn)."""
    out = {k: unit[k] for k in ("id", "chainage_m", "tracks", "series_resistance_ohm")}
    out |= {"soc_min": unit.get("soc_min", 0.0), "soc_max": unit.get("soc_max", 1.0),
            "soc_initial": unit.get("initial_soc", 0.5)}  # fmt: skip
    model = unit.get("model", "thevenin")
    out["technology"] = model
    if model == "battery":
        points = unit["ocv_table"]
        out["open_circuit_voltage"] = {"soc": [p["soc"] for p in points],
                                       "voltage_v": [p["voltage_v"] for p in points]}  # fmt: skip
    elif model == "supercapacitor":
        out["rated_voltage_v"] = unit["max_voltage_v"]
    else:
        out["open_circuit_voltage_v"] = unit["open_circuit_voltage_v"]
    if model != "thevenin":
        out["capacity_kwh"] = unit["capacity_kwh"]
    if unit.get("control") == "converter":
        out["control"] = {"mode": "converter", "charge_above_v": unit["charge_above_v"],
                          "discharge_below_v": unit["discharge_below_v"]}  # fmt: skip
    for key in ("max_discharge_current_a", "max_charge_current_a", "max_discharge_power_w",
                "max_charge_power_w"):  # fmt: skip
        if key in unit:
            out[key] = unit[key]
    return out


def _limitation_table(rng: np.random.Generator) -> dict[str, list[float]]:
    k = int(rng.integers(2, 5))
    volts = np.sort(rng.uniform(1200.0, 3000.0, k))
    fractions = np.sort(rng.uniform(0.0, 1.0, k))
    fractions[0] = 0.0 if rng.random() < 0.6 else float(rng.uniform(0.0, 0.3))
    fractions[-1] = 1.0
    volts = np.round(volts, 1)
    for j in range(1, k):  # at least 50 V apart: rolling stock has no near-vertical ramps
        volts[j] = max(volts[j], round(volts[j - 1] + 50.0, 1))
    return {"voltage_v": [float(v) for v in volts],
            "power_fraction": [float(f) for f in np.maximum.accumulate(fractions)]}  # fmt: skip


def _storage_variety(rng: np.random.Generator) -> dict[str, Any]:
    out: dict[str, Any] = {"initial_soc": float(rng.uniform(0, 1)), "capacity_kwh": 50.0}
    model = ("thevenin", "battery", "supercapacitor")[int(rng.integers(3))]
    out["model"] = model
    if model == "battery":
        lo = float(rng.uniform(3300, 3600))
        out["ocv_table"] = [{"soc": 0.0, "voltage_v": lo}, {"soc": 0.5, "voltage_v": lo + 150},
                            {"soc": 1.0, "voltage_v": lo + 250}]  # fmt: skip
    elif model == "supercapacitor":
        out["max_voltage_v"] = float(rng.uniform(3700, 3900))
    if rng.random() < 0.3:
        low = float(rng.uniform(3400, 3600))
        out |= {"control": "converter", "discharge_below_v": low,
                "charge_above_v": low + float(rng.uniform(50, 250))}  # fmt: skip
    if rng.random() < 0.3:
        out |= {"soc_min": 0.2, "soc_max": 0.8}
    for key, lo, hi in (
        ("max_discharge_current_a", 100, 600),
        ("max_charge_current_a", 100, 600),
        ("max_discharge_power_w", 0.3e6, 2e6),
        ("max_charge_power_w", 0.3e6, 2e6),
    ):
        if rng.random() < 0.25:
            out[key] = float(rng.uniform(lo, hi))
    return out


#: result columns compared by :func:`max_deviations`, per element group
COMPARED = {
    "trains": ("voltage_v", "current_a", "power_w", "curtailed_w", "onboard_storage_w"),
    "substations": ("voltage_v", "current_a"),
    "storage": ("voltage_v", "current_a"),
}


def max_deviations(reference: dict[str, Any], other: dict[str, Any]) -> dict[str, float]:
    """Largest absolute difference per ``group.column`` between two results of one snapshot.

    Unfed trains and the busbar voltage of a rectifier that nothing else touches are
    undefined (NaN) in one result or the other and are skipped.
    """
    out: dict[str, float] = {}
    for group, columns in COMPARED.items():
        rows = zip(reference[group], other[group], strict=True)
        for a, b in rows:
            if a["id"] != b["id"]:
                raise ValueError(f"{group}: {a['id']!r} compared with {b['id']!r}")
            for col in columns:
                d = abs(float(a[col]) - float(b[col]))
                key = f"{group}.{col}"
                out[key] = max(out.get(key, 0.0), 0.0 if math.isnan(d) else d)
    return out
