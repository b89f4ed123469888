"""Seed 000's braking manoeuvre: one train, imposed commands, the line solved every step.

The train starts at standstill at ``start_m`` on ``track``, takes full traction until
``target_speed_m_per_s``, coasts, and from the chainage ``span_from + position × (span_to
− span_from)`` brakes with ``request`` (a fraction of the maximum — emergency — braking
effort, the blending of the rolling stock) until standstill. Every step goes through
:func:`netsim.traffic.simulate.step` with ``line=`` a :class:`PowerSolver` compiled from
the scenario's supply (every substation as in the scenario), as the engine couples them
(``netsim.engine.loop``); no SUMO, no driver.

The braking phase's energy (from the onset to standstill), with no storage on board::

    E_kinetic(onset) = pneumatic + resistance (Davis + curve + gradient, signed)
                       + electric brake at the wheel
    electric brake   = to the line (accepted) + on-board resistors (refused / curtailed)
                       + conversion losses + auxiliaries fed by the brake (net of any
                       line draw while braking)

so the shares add up to the kinetic energy at the onset (``energy_closure_error``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from netsim.errors import NetsimError

if TYPE_CHECKING:
    from netsim.scenario import Scenario
    from netsim.traffic.efforts import EffortPlan
    from netsim.traffic.state import TrainState

__all__ = ["Manoeuvre", "run_manoeuvre"]

KWH_J = 3.6e6
#: the study's two parameters (not fields of the scenario: the sweep passes them through)
REQUEST, POSITION = "braking_request", "braking_position"


@dataclass(frozen=True)
class Manoeuvre:
    rolling_stock: str
    track: str
    span_from_m: float
    span_to_m: float
    start_m: float
    target_speed_m_per_s: float = 70.0
    step_s: float = 0.5
    max_duration_s: float = 3600.0
    #: seed 000's substations are "real voltage generators": they take regeneration back
    #: (type reversible); false: the scenario's own (the Direttissima's are diode)
    reversible_substations: bool = True

    def brake_at_m(self, position: float) -> float:
        return self.span_from_m + position * (self.span_to_m - self.span_from_m)


def _ledger(state: TrainState) -> dict[str, float]:
    return {k: float(v[0]) for k, v in state.energy.as_dict().items()}


def run_manoeuvre(
    scenario: Scenario, spec: Manoeuvre, *, request: float, position: float
) -> dict[str, Any]:
    """Run one manoeuvre; the row of ``runs.parquet`` (energies in kWh, shares of the
    kinetic energy at the brake onset)."""
    from netsim.power.from_scenario import network_tables, train_limitation, train_max_voltage
    from netsim.power.solver import PowerSolver, compile_network
    from netsim.traffic.fleet import compile_fleet
    from netsim.traffic.line_profile import profile_from_line
    from netsim.traffic.simulate import step
    from netsim.traffic.state import Commands, new_state

    if not 0.0 < request <= 1.0 or not 0.0 <= position <= 1.0:
        raise NetsimError(f"braking_request in (0, 1] and braking_position in [0, 1], got "
                          f"{request!r}, {position!r}")  # fmt: skip
    stock = scenario.rolling_stock[spec.rolling_stock]
    fleet = compile_fleet([stock])
    profile = profile_from_line(scenario.line, track=spec.track)
    direction = 1.0 if spec.span_to_m >= spec.span_from_m else -1.0
    supply = scenario.power_supply
    if spec.reversible_substations:
        subs = [s.model_copy(update={"type": "reversible"}) for s in supply.substations]
        supply = supply.model_copy(update={"substations": subs})
    net = network_tables(scenario.line, supply)
    solver = PowerSolver(compile_network(net.tables))
    cond = np.array([net.conductor_of_track[spec.track]], np.int64)
    vmax = train_max_voltage([stock.max_regen_voltage_v], net)
    lim = train_limitation([stock.traction_current_limitation], net)
    nominal = scenario.line.electrification.nominal_voltage_v
    state = new_state(
        fleet, position_m=np.array([spec.start_m]), direction=np.array([direction]),
        pantograph_voltage_v=nominal,
    )  # fmt: skip
    peak = {"v": 0.0, "braking": False, "curtailed_j": 0.0}

    def line(plan: EffortPlan, st: TrainState) -> tuple[np.ndarray, ...]:
        elec = plan.electrical
        demand = elec.line_draw_w - elec.regen_offered_w
        res = solver.solve(cond, st.position_m, demand, max_voltage_v=vmax, limitation=lim)
        if not res.converged:
            raise NetsimError(f"the power solve did not converge at t = {st.time_s:g} s")
        solver.advance(res, spec.step_s)
        p = res.train_power_w
        if peak["braking"]:
            peak["v"] = max(peak["v"], float(res.train_voltage_v[0]))
            peak["curtailed_j"] += float(res.train_curtailed_w[0]) * spec.step_s
        return res.train_voltage_v, np.maximum(-p, 0.0), np.maximum(p, 0.0)

    cmd = Commands.zeros(1)
    cmd.emergency[0] = True  # the request is a fraction of the maximum braking effort
    brake_at = spec.brake_at_m(position)
    onset: dict[str, float] | None = None
    t_onset = x_onset = v_onset = ke_onset = 0.0
    reached = False
    for _ in range(math.ceil(spec.max_duration_s / spec.step_s)):
        x, v = float(state.position_m[0]), float(state.speed_m_per_s[0])
        if onset is None and (x - brake_at) * direction >= 0.0:
            if not reached:
                raise NetsimError(
                    f"the train reaches the braking point ({brake_at:.0f} m) at {v:.1f} m/s, "
                    f"before {spec.target_speed_m_per_s:g} m/s: start farther back (start_m)"
                )
            onset = _ledger(state)
            t_onset, x_onset, v_onset = state.time_s, x, v
            ke_onset = float(state.kinetic_energy_j(fleet)[0])
            peak["braking"] = True
        reached = reached or v >= spec.target_speed_m_per_s
        cmd.fractions[0, 0] = 0.0 if (reached or onset is not None) else 1.0
        cmd.fractions[1, 0] = request if onset is not None else 0.0
        step(fleet, state, profile, dt_s=spec.step_s, commands=cmd, line=line)
        if onset is not None and state.speed_m_per_s[0] <= 0.0:
            break
    else:
        raise NetsimError(f"the manoeuvre did not end within {spec.max_duration_s:g} s")
    assert onset is not None
    end = _ledger(state)
    d = {k: end[k] - onset[k] for k in end}
    parts = {
        "regen_to_line": d["regen_accepted_j"],
        "onboard_resistors": d["rheostat_j"],
        "pneumatic": d["pneumatic_heat_j"],
        "resistance": d["resistance_j"] + d["gradient_j"],
        "conversion_loss": d["conversion_loss_j"],
        "auxiliaries": d["auxiliaries_j"] - d["line_traction_j"],
    }
    row: dict[str, Any] = {
        "braking_request": request,
        "braking_position": position,
        "brake_onset_m": round(x_onset, 3),
        "brake_onset_speed_m_per_s": round(v_onset, 4),
        "braking_distance_m": round(abs(float(state.position_m[0]) - x_onset), 3),
        "braking_time_s": round(state.time_s - t_onset, 3),
        "kinetic_at_onset_kwh": ke_onset / KWH_J,
        "max_pantograph_voltage_v": round(peak["v"], 3),
        "regen_voltage_limit_v": float(vmax[0]),
        "curtailed_kwh": peak["curtailed_j"] / KWH_J,
        "electric_brake_wheel_kwh": d["electric_brake_wheel_j"] / KWH_J,
    }
    for name, joules in parts.items():
        row[f"{name}_kwh"] = joules / KWH_J
        row[f"{name}_share"] = joules / ke_onset
    row["energy_closure_error"] = (sum(parts.values()) - ke_onset) / ke_onset
    return row
