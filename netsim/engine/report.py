"""The readable end-of-run table and the progress bar of ``netsim run``."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from netsim.scenario import format_time
from netsim.text import fixed

if TYPE_CHECKING:
    from netsim.engine.loop import Engine
    from netsim.engine.run import RunOptions
    from netsim.scenario import Scenario

__all__ = ["ProgressBar", "format_summary", "progress_bar"]


class ProgressBar:
    """tqdm over simulated seconds, with the real-time factor; updated every ~0.2 s."""

    def __init__(self, start_s: float, end_s: float) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=round(end_s - start_s), unit="sim s", unit_scale=True)
        self.start_s = start_s
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.done = 0

    def __call__(self, engine: Engine) -> None:
        now = time.perf_counter()
        if now - self.last < 0.2:
            return
        self.last = now
        done = round(engine.time_s - self.start_s)
        self.bar.update(done - self.done)
        self.done = done
        rtf = done / max(now - self.t0, 1e-9)
        self.bar.set_postfix_str(
            f"{format_time(engine.time_s)} {rtf:,.0f}x real time, "
            f"{engine.slots.active.size} trains",
            refresh=False,
        )

    def close(self) -> None:
        self.bar.close()


def progress_bar(scenario: Scenario, options: RunOptions) -> ProgressBar:
    sim = scenario.simulation
    start = sim.start if options.start_s is None else options.start_s
    end = sim.end if options.end_s is None else options.end_s
    return ProgressBar(start, end)


def _row(label: str, value: Any, unit: str = "") -> str:
    if value is None:
        text = "-"
    elif isinstance(value, float):
        text = fixed(value, 1, grouping=True)
    else:
        text = str(value)
    return f"  {label:<44} {text:>14} {unit}"


def _turns(units: dict[str, Any]) -> list[str]:
    """Circulations: how many turned trips left late against their timetable."""
    delays = [d for u in units.values() for d in u["turn_departure_delay_s"].values()]
    if not delays:
        return []
    late = sum(1 for d in delays if d is not None and d > 60.0)
    worst = max((d for d in delays if d is not None), default=None)
    return [
        _row(f"turns of {len(units)} units, leaving > 60 s late", f"{late} of {len(delays)}"),
        _row("most late turn", worst, "s"),
    ]


def format_summary(s: dict[str, Any]) -> str:
    e, v, p, safety = s["energy_kwh"], s["voltage"], s["punctuality"], s["safety"]
    lines = [
        f"{s['scenario']['name']}: {s['span']['from']}–{s['span']['until']}, step {s['step_s']} s,"
        f" {s['trains']} trains, supply: {s['power']} — {s['outcome']['status']}",
        f"  wall time {s['wall_time_s']:.1f} s, {s['realtime_factor']}x real time",
        "energy (kWh)",
    ]
    keys = [
        ("substations delivered", "substations_delivered_kwh"),
        ("substations returned (reversible)", "substations_returned_kwh"),
        ("traction at pantographs", "traction_at_pantographs_kwh"),
        ("regeneration accepted at pantographs", "regeneration_at_pantographs_kwh"),
        ("  to other trains", "regeneration_to_other_trains_kwh"),
        ("  to storage", "regeneration_to_storage_kwh"),
        ("  to the grid", "regeneration_to_grid_kwh"),
        ("  to line losses", "regeneration_to_line_losses_kwh"),
        ("regeneration refused by the line (limit)", "regeneration_refused_by_line_kwh"),
        ("on-board resistors", "onboard_resistors_kwh"),
        ("pneumatic brake heat", "pneumatic_brake_heat_kwh"),
        ("line losses", "line_losses_kwh"),
        ("storage discharged", "storage_discharged_kwh"),
        ("storage charged", "storage_charged_kwh"),
        ("auxiliaries", "auxiliaries_kwh"),
        ("traction demand not served", "unserved_traction_kwh"),
        ("balance error", "balance_error_kwh"),
        ("trains vs power ledger at pantographs", "traffic_vs_power_pantograph_kwh"),
    ]
    lines += [_row(label, e.get(key)) for label, key in keys if key in e]
    if "min_pantograph_voltage_v" in v:
        lines += [
            "voltage (V)",
            _row("lowest pantograph voltage", v["min_pantograph_voltage_v"], "V"),
            _row("highest pantograph voltage", v["max_pantograph_voltage_v"], "V"),
            _row("mean useful voltage (EN 50388), line", v["mean_useful_voltage_line_v"], "V"),
            _row(f"time below Umin1 ({v['umin1_v']:g} V)", v["below_umin1_s"], "s"),
            _row(f"time above Umax2 ({v['umax2_v']:g} V)", v["above_umax2_s"], "s"),
            _row("steps with voltage collapse", v["collapse_steps"]),
        ]
    lines += [
        "punctuality",
        _row("scheduled arrivals", p["stops"]),
        _row("mean delay", p["mean_delay_s"], "s"),
        _row("max delay", p["max_delay_s"], "s"),
        _row("arrivals within 60 s", p["within_60_s"]),
        _row("stops not reached", p["not_reached"]),
        *_turns(s.get("per_unit", {})),
        "safety (SUMO)",
        _row("collisions / emergency braking / teleports",
             f"{safety['collisions']} / {safety['emergency_braking']} / {safety['teleports']}"),
    ]  # fmt: skip
    return "\n".join(lines)
