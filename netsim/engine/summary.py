"""``summary.json``: energy, voltages, punctuality and safety of one run.

Energy owners: the power ledger (``netsim.power.ledger``) owns everything on the line
side — substations, storage, line losses, the pantograph energy as solved (power × dt)
and where accepted regeneration went; the trains' ledger (``netsim.traffic.state``) owns
the wheel side — work of each force, on-board resistors, auxiliaries, conversion losses.
They meet at the pantograph: the trains book the work actually done over the step (mean
effort × distance), the solver the demand held for dt, reckoned at the step's mean speed;
the difference (``traffic_vs_power_pantograph_kwh``) is left by steps whose efforts the
line's answer changed after the solve.
"""

from __future__ import annotations

import hashlib
import math
from typing import Any

import numpy as np

from netsim.engine.loop import Engine
from netsim.engine.sinks import RunOutcome
from netsim.scenario import format_time

__all__ = ["build_summary", "resolved_sha256"]

KWH = 3.6e6


def resolved_sha256(engine: Engine) -> str:
    text = engine.model.scenario.model_dump_json()
    return hashlib.sha256(text.encode()).hexdigest()


def _f(x: float) -> float | None:
    """A finite float for JSON (None where undefined)."""
    x = float(x)
    return round(x, 6) if math.isfinite(x) else None


def _energy(engine: Engine) -> dict[str, Any]:
    e = engine.state.energy
    t = {k: float(v.sum()) / KWH for k, v in e.as_dict().items()}
    out: dict[str, Any] = {
        "traction_at_wheel_kwh": t["traction_wheel_j"],
        "electric_brake_at_wheel_kwh": t["electric_brake_wheel_j"],
        "pneumatic_brake_heat_kwh": t["pneumatic_heat_j"],
        "running_resistance_kwh": t["resistance_j"],
        "gradient_kwh": t["gradient_j"],
        "auxiliaries_kwh": t["auxiliaries_j"],
        "conversion_losses_kwh": t["conversion_loss_j"],
        "onboard_resistors_kwh": t["rheostat_j"],
        "onboard_storage_charged_kwh": t["storage_charge_j"],
        "onboard_storage_discharged_kwh": t["storage_discharge_j"],
        "sumo_speed_correction_kwh": t["correction_j"],
    }
    traffic_net = t["line_traction_j"] - t["regen_accepted_j"]
    led = engine.ledger
    if led is None:
        out.update(
            {
                "traction_at_pantographs_kwh": t["line_traction_j"],
                "regeneration_at_pantographs_kwh": t["regen_accepted_j"],
                "supply": "ideal (nominal voltage, every regeneration accepted)",
            }
        )
        return out
    s = led.summary_kwh()
    out.update(
        {
            "substations_delivered_kwh": s["substation_delivered_kwh"],
            "substations_returned_kwh": s["substation_returned_kwh"],
            "traction_at_pantographs_kwh": s["traction_kwh"],
            "regeneration_at_pantographs_kwh": s["regen_line_kwh"],
            "regeneration_to_other_trains_kwh": s["regen_to_trains_kwh"],
            "regeneration_to_storage_kwh": s["regen_to_storage_kwh"],
            "regeneration_to_grid_kwh": s["regen_to_grid_kwh"],
            "regeneration_to_line_losses_kwh": s["regen_to_losses_kwh"],
            # offered but refused at the voltage limit; the train then burns it in its
            # resistors or brakes pneumatically instead (see onboard_resistors_kwh)
            "regeneration_refused_by_line_kwh": s["regen_burned_kwh"],
            "line_losses_kwh": s["losses_kwh"],
            "line_losses_catenary_kwh": s["losses_catenary_kwh"],
            "line_losses_rail_kwh": s["losses_rail_kwh"],
            "storage_discharged_kwh": s["storage_discharged_kwh"],
            "storage_charged_kwh": s["storage_charged_kwh"],
            "storage_losses_kwh": s["storage_losses_kwh"],
            "unserved_traction_kwh": s["unserved_traction_kwh"],
            "balance_error_kwh": s["closure_error_kwh"],
            "traffic_vs_power_pantograph_kwh": traffic_net
            - (s["traction_kwh"] - s["regen_line_kwh"]),
        }
    )
    return out


def _per_train(engine: Engine) -> dict[str, Any]:
    m, tally, e = engine.model, engine.tally, engine.state.energy
    led = engine.ledger
    out: dict[str, Any] = {}
    for k, tid in enumerate(m.vehicle_ids):
        if math.isnan(tally.entered_s[k]):
            continue
        # a turned trip runs from its unit's arrival, but departs when its first stop ends
        first_left = engine.stops.left_s[k][0]
        departed = tally.entered_s[k] if math.isnan(first_left) else first_left
        row: dict[str, Any] = {
            "departed": format_time(departed),
            "arrived": None if math.isnan(tally.left_s[k]) else format_time(tally.left_s[k]),
            "traction_at_wheel_kwh": _f(e.traction_wheel_j[k] / KWH),
            "pantograph_drawn_kwh": _f(e.line_traction_j[k] / KWH),
            "regeneration_accepted_kwh": _f(e.regen_accepted_j[k] / KWH),
            "onboard_resistors_kwh": _f(e.rheostat_j[k] / KWH),
            "pneumatic_brake_heat_kwh": _f(e.pneumatic_heat_j[k] / KWH),
        }
        if led is not None:
            acc = led.trains
            row["min_pantograph_voltage_v"] = _f(acc.min_voltage_v[k])
            row["mean_useful_voltage_v"] = _f(acc.mean_useful_voltage_v[k])
            row["regeneration_to_other_trains_kwh"] = _f(acc.regen_to_trains_j[k] / KWH)
        if engine.unit_of.get(tid) is not None:
            row["unit"] = engine.unit_of[tid]
        out[tid] = row
    return out


_UNIT_SUMS = (
    "traction_at_wheel_kwh",
    "pantograph_drawn_kwh",
    "regeneration_accepted_kwh",
    "onboard_resistors_kwh",
    "pneumatic_brake_heat_kwh",
)


def _per_unit(engine: Engine, per_train: dict[str, Any]) -> dict[str, Any]:
    """Per circulation: its trips that ran, in order, their energy summed, and how late
    each turned trip left its first stop, where its unit stood through the turn, against
    its timetable (a late arrival and the minimum turnaround can delay it; the engine sees
    a stop end at the end of the step in which it ends, hence the step subtracted)."""
    m = engine.model
    slot_of = engine.slots.slot_of
    departure = {t.id: t.departure_s for t in m.trips}
    out: dict[str, Any] = {}
    for turn in m.turns:
        unit = out.setdefault(turn.unit, {"trips": [], "turn_departure_delay_s": {}})
        for tid in (turn.arriving, turn.departing):
            if tid in per_train and tid not in unit["trips"]:
                unit["trips"].append(tid)
        left = engine.stops.left_s[slot_of[turn.departing]][0]
        if not math.isnan(left):
            late = left - m.step_s - departure[turn.departing]
            unit["turn_departure_delay_s"][turn.departing] = _f(late)
    for unit in out.values():
        for key in _UNIT_SUMS:
            unit[key] = _f(sum(per_train[t][key] or 0.0 for t in unit["trips"]))
    return {k: v for k, v in out.items() if v["trips"]}


def _voltage(engine: Engine) -> dict[str, Any]:
    led, tally = engine.ledger, engine.tally
    if led is None:
        return {"supply": "ideal"}
    acc = led.trains
    ran = ~np.isnan(tally.entered_s)
    t = acc.traction_time_s
    line_muv = float(acc.useful_voltage_vs.sum() / t.sum()) if t.sum() > 0 else float("nan")
    ids = engine.model.vehicle_ids
    worst = int(np.argmin(np.where(ran, acc.min_voltage_v, np.inf))) if ran.any() else -1
    return {
        "umin1_v": engine.model.umin1_v,
        "umax2_v": engine.model.umax2_v,
        "min_pantograph_voltage_v": _f(np.min(acc.min_voltage_v[ran], initial=np.inf)),
        "min_pantograph_voltage_train": ids[worst] if worst >= 0 else None,
        "max_pantograph_voltage_v": _f(tally.max_voltage_v),
        "mean_useful_voltage_line_v": _f(line_muv),
        "below_umin1_s": _f(tally.below_s.sum()),
        "below_umin1_count": int(tally.below_count.sum()),
        "above_umax2_s": _f(tally.above_s.sum()),
        "above_umax2_count": int(tally.above_count.sum()),
        "collapse_steps": engine.collapse_steps,
        "not_converged_steps": engine.nonconverged_steps,
    }


def _punctuality(engine: Engine) -> dict[str, Any]:
    plan = engine.stops
    delays: list[float] = []
    missing = after_end = 0
    per_stop: list[dict[str, Any]] = []
    for k, tid in enumerate(engine.model.vehicle_ids):
        if math.isnan(engine.tally.entered_s[k]):
            continue
        for i, st in enumerate(plan.station[k]):
            sched = plan.arrival_s[k][i]
            if math.isnan(sched):
                continue
            actual = plan.arrived_s[k][i]
            if math.isnan(actual):
                # due after the run ended: not a missed stop
                if sched >= engine.time_s:
                    after_end += 1
                    continue
                missing += 1
                per_stop.append({"train": tid, "station": st, "delay_s": None})
                continue
            delays.append(actual - sched)
            per_stop.append({"train": tid, "station": st, "delay_s": _f(actual - sched)})
    arr = np.array(delays)
    return {
        "stops": len(per_stop),
        "not_reached": missing,
        "due_after_end": after_end,
        "mean_delay_s": _f(arr.mean()) if arr.size else None,
        "max_delay_s": _f(arr.max()) if arr.size else None,
        "min_delay_s": _f(arr.min()) if arr.size else None,
        "within_60_s": int(np.sum(np.abs(arr) <= 60.0)),
        "arrivals": per_stop,
    }


def _sources(engine: Engine) -> tuple[dict[str, Any], dict[str, Any]]:
    """Per substation and storage unit, by id (accounts survive live recompiles)."""
    led, power = engine.ledger, engine.model.power
    if led is None or power is None:
        return {}, {}
    acc, duration = engine.source_accounts(), led.substations.duration_s
    subs = {}
    for sid in power.substation_ids:
        delivered, returned, peak_i, _, peak_p, i2 = acc[sid]
        subs[sid] = {
            "delivered_kwh": _f(delivered / KWH),
            "returned_kwh": _f(returned / KWH),
            "peak_current_a": _f(peak_i),
            "peak_power_w": _f(peak_p),
            "rms_current_a": _f(math.sqrt(i2 / duration) if duration > 0 else 0.0),
        }
    soc = engine.storage_soc()
    sto = {}
    for k, sid in enumerate(power.storage_ids):
        discharged, charged, losses, _ = acc[sid]
        sto[sid] = {
            "discharged_kwh": _f(discharged / KWH),
            "charged_kwh": _f(charged / KWH),
            "losses_kwh": _f(losses / KWH),
            "final_soc": _f(soc[k]),
        }
    return subs, sto


def build_summary(engine: Engine, outcome: RunOutcome, *, wall_time_s: float) -> dict[str, Any]:
    m = engine.model
    simulated = max(engine.time_s - m.start_s, 0.0)
    subs, sto = _sources(engine)
    per_train = _per_train(engine)
    safety = engine.traffic.safety()
    return {
        "scenario": {"name": m.scenario.name, "sha256": resolved_sha256(engine)},
        "span": {"from": format_time(m.start_s), "until": format_time(engine.time_s)},
        "outcome": {"status": outcome.status, "message": outcome.message},
        "step_s": m.step_s,
        "steps": engine.steps,
        "trains": int(np.sum(~np.isnan(engine.tally.entered_s))),
        "power": "network" if m.power is not None else "ideal",
        "out_of_service": list(m.power.out_of_service) if m.power else [],
        "wall_time_s": round(wall_time_s, 3),
        "realtime_factor": round(simulated / wall_time_s, 1) if wall_time_s > 0 else None,
        "energy_kwh": {k: _f(v) if isinstance(v, float) else v for k, v in _energy(engine).items()},
        "voltage": _voltage(engine),
        "punctuality": _punctuality(engine),
        "safety": {
            "collisions": safety.collisions,
            "emergency_braking": safety.emergency_braking,
            "teleports": safety.teleports,
        },
        "per_train": per_train,
        "per_unit": _per_unit(engine, per_train),
        "per_substation": subs,
        "per_storage": sto,
    }
