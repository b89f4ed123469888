"""From the state and the driver's requests to the efforts and electrical power of one step.

``observe`` evaluates everything that depends only on the state at the start of the
step (limits at the current speed, resistance, gradient); the driver reads it, then
``prepare_efforts`` turns requests into applied efforts through the first-order lag,
blends the braking effort and computes what each train asks of the line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from netsim.traffic.fleet import Fleet, SpeedColumn
from netsim.traffic.forces import davis_resistance_n, grid_lookup
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.state import Commands, TrainState

__all__ = [
    "EffortPlan",
    "ElectricalSplit",
    "StepContext",
    "blend_brake",
    "electrical_split",
    "observe",
    "prepare_efforts",
]

FloatArray = NDArray[np.float64]
_EMERGENCY = int(SpeedColumn.BRAKE_MAX_EMERGENCY_N)
_ELECTRIC = int(SpeedColumn.ELECTRIC_BRAKE_MAX_N)
_MECHANICAL = int(SpeedColumn.MECHANICAL_EFFICIENCY)


@dataclass(slots=True)
class StepContext:
    """Start-of-step quantities shared by the driver and the physics (all N or W per train)."""

    speed_m_per_s: FloatArray
    effort_max_n: FloatArray  # shape (2, n): traction maximum, service braking maximum
    brake_max_emergency_n: FloatArray
    electric_brake_max_n: FloatArray
    mechanical_efficiency: FloatArray
    resistance_n: FloatArray  # Davis at the start speed
    grade_force_n: FloatArray  # m·g·i_mean, > 0 uphill
    curve_force_n: FloatArray  # m·g·c_mean, ≥ 0
    passive_n: FloatArray  # resistance + grade + curve: what decelerates a coasting train
    mean_elevation_m: FloatArray

    @property
    def traction_max_n(self) -> FloatArray:
        out: FloatArray = self.effort_max_n[0]
        return out

    @property
    def brake_max_service_n(self) -> FloatArray:
        out: FloatArray = self.effort_max_n[1]
        return out

    def effort_max_for(self, emergency: NDArray[np.bool_]) -> FloatArray:
        """(2, n) maxima with the emergency braking maximum where ``emergency``."""
        if not emergency.any():
            return self.effort_max_n
        out = self.effort_max_n.copy()
        out[1] = np.where(emergency, self.brake_max_emergency_n, out[1])
        return out


def observe(
    fleet: Fleet, state: TrainState, profile: LineProfile, *, dt_s: float = 0.0
) -> StepContext:
    """Start-of-step limits and forces. The gradient and curve terms are read with the
    head at the mid-step position predicted from the current speed (x + d·v·dt/2), which
    makes the gradient work second-order accurate across gradient changes; ``dt_s = 0``
    reads them where the train is. Speed-dependent limits (P/v, adhesion) are read at the
    mid-step speed extrapolated with the last step's acceleration, for the same reason."""
    v = state.speed_m_per_s
    v_mid = v + state.acceleration_m_per_s2 * (0.5 * dt_s)
    tab = grid_lookup(
        fleet.speed_tables, fleet.speed_row_offset, fleet.n_speed, fleet.speed_step_m_per_s, v_mid
    )
    # rows 0, 1 (traction, service brake) as a (2, n) view: see SpeedColumn
    maxima = tab[:2]
    head = state.position_m + state.direction * v * (0.5 * dt_s)
    tail = head - state.direction * fleet.length_m
    grade_n, curve_n, mean_h = profile.train_forces(head, tail, fleet.weight_per_length_n_per_m)
    resistance = davis_resistance_n(
        v, fleet.davis_a_n, fleet.davis_b_n_per_m_per_s, fleet.davis_c_n_per_m_per_s2
    )
    return StepContext(
        speed_m_per_s=v,
        effort_max_n=maxima,
        brake_max_emergency_n=tab[_EMERGENCY],
        electric_brake_max_n=tab[_ELECTRIC],
        mechanical_efficiency=tab[_MECHANICAL],
        resistance_n=resistance,
        grade_force_n=grade_n,
        curve_force_n=curve_n,
        passive_n=resistance + grade_n + curve_n,
        mean_elevation_m=mean_h,
    )


def blend_brake(
    fleet: Fleet, brake_n: FloatArray, electric_max_n: FloatArray, pneumatic_max_n: FloatArray
) -> FloatArray:
    """Electric share of a total braking effort.

    electric_first: all electric up to its effort/power limit, the rest pneumatic;
    proportional: both brakes at the same fraction of their own maximum;
    pneumatic_only: compiled with a zero electric limit, so zero regeneration.
    """
    first = np.minimum(brake_n, electric_max_n)
    if not fleet.any_proportional:
        return first
    total = electric_max_n + pneumatic_max_n
    share = np.divide(electric_max_n, total, out=np.zeros_like(total), where=total > 0)
    out: FloatArray = np.where(
        fleet.proportional_blending, np.minimum(brake_n * share, electric_max_n), first
    )
    return out


@dataclass(slots=True)
class ElectricalSplit:
    """Electrical powers of one step, W (all ≥ 0 except ``storage_w``: > 0 discharging)."""

    motor_w: FloatArray  # drawn by the traction converters
    generated_w: FloatArray  # returned by the converters while braking electrically
    storage_w: FloatArray
    line_draw_w: FloatArray
    regen_offered_w: FloatArray
    electrical_efficiency_traction: FloatArray
    electrical_efficiency_brake: FloatArray
    traction_chain: FloatArray  # 1/(η_m·η_e): pantograph per wheel energy in traction
    brake_chain: FloatArray  # η_m·η_e: pantograph per wheel energy in electric braking


def _electrical_efficiency(fleet: Fleet, current_a: FloatArray) -> FloatArray:
    return grid_lookup(
        fleet.electrical_efficiency,
        fleet.current_row_offset,
        fleet.n_current,
        fleet.current_step_a,
        current_a,
    )


def electrical_split(
    fleet: Fleet,
    state: TrainState,
    *,
    wheel_traction_w: FloatArray,
    wheel_electric_brake_w: FloatArray,
    mechanical_efficiency: FloatArray,
    dt_s: float,
) -> ElectricalSplit:
    """Seed 000 eq. 6, W_e = W_aux + W_storage + W_line, with the efficiency chain
    P_motor = P_wheel/(η_m·η_e) in traction and P_gen = P_wheel·η_m·η_e in braking.

    η_e is read at the converter current estimated from the last pantograph voltage
    (P_wheel/η_m/V), one evaluation, not iterated.
    """
    eta_m = mechanical_efficiency
    if fleet.electrical_efficiency_constant is not None:
        eta_t = eta_b = fleet.electrical_efficiency_constant
    else:
        voltage = np.maximum(state.pantograph_voltage_v, 1.0)
        eta_t = _electrical_efficiency(fleet, wheel_traction_w / (eta_m * voltage))
        eta_b = _electrical_efficiency(fleet, wheel_electric_brake_w * eta_m / voltage)
    traction_chain = 1.0 / (eta_m * eta_t)
    brake_chain = eta_m * eta_b
    motor = wheel_traction_w * traction_chain
    generated = wheel_electric_brake_w * brake_chain
    net = motor - generated + fleet.auxiliary_power_w
    if fleet.has_storage:
        storage = _storage_power(fleet, state, net, dt_s)
        net = net - storage
    else:
        storage = np.zeros_like(net)
    return ElectricalSplit(
        motor_w=motor,
        generated_w=generated,
        storage_w=storage,
        line_draw_w=np.maximum(net, 0.0),
        regen_offered_w=np.maximum(-net, 0.0),
        electrical_efficiency_traction=eta_t,
        electrical_efficiency_brake=eta_b,
        traction_chain=traction_chain,
        brake_chain=brake_chain,
    )


def _storage_power(fleet: Fleet, state: TrainState, net_w: FloatArray, dt_s: float) -> FloatArray:
    """On-board storage first: it covers demand (discharge) and takes surplus (charge)
    within its power and state-of-charge limits; > 0 discharging."""
    cap = fleet.storage_capacity_j
    eff = fleet.storage_efficiency
    available_w = np.maximum(state.storage_soc - fleet.storage_soc_min, 0.0) * cap * eff / dt_s
    room_w = np.maximum(fleet.storage_soc_max - state.storage_soc, 0.0) * cap / eff / dt_s
    limit = fleet.storage_max_power_w
    discharge = np.minimum(np.minimum(np.maximum(net_w, 0.0), limit), available_w)
    charge = np.minimum(np.minimum(np.maximum(-net_w, 0.0), limit), room_w)
    out: FloatArray = discharge - charge
    return out


@dataclass(slots=True)
class EffortPlan:
    """Efforts of one step (means over the step and end values after the lag), and the
    electrical demand; ``apply_line_response`` may reduce traction and electric braking."""

    dt_s: float
    efforts_mean_n: FloatArray  # shape (2, n): traction, total brake — means over the step
    efforts_end_n: FloatArray  # shape (2, n): the same at the end of the step
    electric_brake_mean_n: FloatArray
    pneumatic_brake_mean_n: FloatArray
    pneumatic_max_n: FloatArray
    electrical: ElectricalSplit
    accepted_regen_w: FloatArray  # what the line takes at most (inf: ideal line)
    line_limited: bool = False  # set by apply_line_response

    @property
    def traction_mean_n(self) -> FloatArray:
        out: FloatArray = self.efforts_mean_n[0]
        return out

    @property
    def brake_mean_n(self) -> FloatArray:
        out: FloatArray = self.efforts_mean_n[1]
        return out


def prepare_efforts(
    fleet: Fleet, state: TrainState, ctx: StepContext, commands: Commands, *, dt_s: float
) -> EffortPlan:
    """Requested fractions → effort targets → lagged efforts → blending → electrical demand.

    Traction and braking efforts follow their targets with the first-order lag of
    time constant τ (seed 000), integrated exactly over the step.
    """
    alpha, phi, _gain = fleet.lag_coefficients(dt_s)
    emergency = commands.emergency
    any_emergency = bool(emergency.any())
    maxima = ctx.effort_max_for(emergency) if any_emergency else ctx.effort_max_n
    if commands.in_range:
        target = commands.fractions * maxima
    else:
        target = np.minimum(np.maximum(commands.fractions, 0.0), 1.0)
        target *= maxima
    # first-order lag, traction and brake together: mean and end value over the step;
    # the applied effort never exceeds the limit at this speed (adhesion, P/v, table)
    diff = state.efforts_n - target
    mean = np.minimum(target + diff * phi, maxima)
    end = np.minimum(target + diff * alpha, maxima)
    if any_emergency:
        pn_max = np.where(emergency, fleet.pneumatic_emergency_n, fleet.pneumatic_service_n)
    else:
        pn_max = fleet.pneumatic_service_n
    b_mean = mean[1]
    electric = blend_brake(fleet, b_mean, ctx.electric_brake_max_n, pn_max)
    v = ctx.speed_m_per_s
    split = electrical_split(
        fleet,
        state,
        wheel_traction_w=mean[0] * v,
        wheel_electric_brake_w=electric * v,
        mechanical_efficiency=ctx.mechanical_efficiency,
        dt_s=dt_s,
    )
    n = fleet.n
    return EffortPlan(
        dt_s=dt_s,
        efforts_mean_n=mean,
        efforts_end_n=end,
        electric_brake_mean_n=electric,
        pneumatic_brake_mean_n=b_mean - electric,
        pneumatic_max_n=pn_max,
        electrical=split,
        accepted_regen_w=np.full(n, np.inf),
    )
