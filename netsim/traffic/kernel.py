"""Compiled (numba) per-step physics of the trains: one loop over trains per stage.

This is the implementation of every per-step rule of ``netsim.traffic`` (start-of-step
limits and forces, the effort lag, blending, the power chain, on-board storage, the line's
answer, the integrator and the energy ledger); the public functions in ``efforts``,
``motion``, ``line_coupling`` and ``state`` are thin wrappers that hand it their arrays.
The driver's kernel is ``driver_kernel``. Per step a wrapper costs a few microseconds
of call overhead (mostly one per array argument) instead of hundreds of small numpy
operations, so the per-train data are packed: the fleet's per-train constants in one
(k, n) block (``FLEET_ROWS``), the start-of-step context (``CTX_ROWS``), the effort plan
(``PLAN_ROWS``) and the energy ledger (``LEDGER_ROWS``) likewise. The row layouts are
defined here, next to the code that reads them, because numba's cache only notices
changes to the file of the compiled function; every ``@njit`` function this module
calls is in this module for the same reason.

Arithmetic is written in the order of the numpy version it replaced, so results agree
with it to the last bits; the tests check it against closed forms and energy closure.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any

import numpy as np

from netsim.jit import njit

__all__ = [
    "CTX_ROWS",
    "FLEET_ROWS",
    "LAG_ROWS",
    "LEDGER_ROWS",
    "PLAN_ROWS",
    "ROW_OFFSETS",
    "STATE_ROWS",
    "SpeedColumn",
    "advance",
    "davis_all",
    "grid_lookup_all",
    "line_response",
    "observe",
    "prepare",
    "sync",
    "train_forces_all",
]


class SpeedColumn(IntEnum):
    """Rows of ``Fleet.speed_tables``; also the first rows of the step context."""

    TRACTION_MAX_N = 0  # min(table, P/v, k_m·m·g·μ)
    BRAKE_MAX_SERVICE_N = 1  # min(m·g·μ, electric max + pneumatic service)
    BRAKE_MAX_EMERGENCY_N = 2  # min(m·g·μ, electric max + pneumatic emergency)
    ELECTRIC_BRAKE_MAX_N = 3  # min(table, P/v)
    MECHANICAL_EFFICIENCY = 4


FLEET_ROWS = tuple(
    "mass_kg inertial_mass_kg length_m max_speed_m_per_s davis_a_n davis_b_n_per_m_per_s "  # noqa: SIM905
    "davis_c_n_per_m_per_s2 effort_time_constant_s auxiliary_power_w pneumatic_service_n "
    "pneumatic_emergency_n planning_deceleration_m_per_s2 planning_deceleration_2_m_per_s2 "
    "gravity_share_2g weight_n weight_per_length_n_per_m rheostat_max_power_w "
    "max_regen_voltage_v storage_capacity_j storage_max_power_w storage_efficiency "
    "storage_soc_min storage_soc_max storage_soc_initial proportional_blending "
    "electrical_efficiency_constant".split()
)
ROW_OFFSETS = ("speed_row_offset", "current_row_offset")
#: ``Fleet.lag_coefficients``: α = e^(−dt/τ), φ = τ/dt·(1 − α), 1/(1 − φ), 1/(dt + τ)
LAG_ROWS = ("alpha", "phi", "gain", "approach_rate")
CTX_ROWS = (
    *(c.name.lower() for c in SpeedColumn),
    "speed_m_per_s",
    "resistance_n",
    "grade_force_n",
    "curve_force_n",
    "passive_n",
    "mean_elevation_m",
)
PLAN_ROWS = tuple(
    "traction_mean_n brake_mean_n traction_end_n brake_end_n electric_brake_mean_n "  # noqa: SIM905
    "pneumatic_brake_mean_n pneumatic_max_n accepted_regen_w motor_w generated_w storage_w "
    "line_draw_w regen_offered_w electrical_efficiency_traction electrical_efficiency_brake "
    "traction_chain brake_chain step_speed_m_per_s".split()
)
STATE_ROWS = tuple(
    "position_m direction speed_m_per_s acceleration_m_per_s2 traction_n brake_n "  # noqa: SIM905
    "electric_brake_n pneumatic_brake_n storage_soc pantograph_voltage_v kinetic_initial_j".split()
)
LEDGER_ROWS = tuple(
    "traction_wheel_j electric_brake_wheel_j pneumatic_heat_j resistance_j gradient_j "  # noqa: SIM905
    "correction_j line_traction_j regen_offered_j regen_accepted_j rheostat_j auxiliaries_j "
    "conversion_loss_j storage_charge_j storage_discharge_j".split()
)
# module-level ints: numba compiles them in as constants
_F = {name: i for i, name in enumerate(FLEET_ROWS)}
_MASS_I, _LENGTH, _AUX = _F["inertial_mass_kg"], _F["length_m"], _F["auxiliary_power_w"]
_DAVIS_A, _DAVIS_B, _DAVIS_C = (
    _F["davis_a_n"],
    _F["davis_b_n_per_m_per_s"],
    _F["davis_c_n_per_m_per_s2"],
)
_PN_SERVICE, _PN_EMERGENCY = _F["pneumatic_service_n"], _F["pneumatic_emergency_n"]
_WPL, _RHEOSTAT = _F["weight_per_length_n_per_m"], _F["rheostat_max_power_w"]
_CAP, _S_POWER, _S_EFF = (
    _F["storage_capacity_j"],
    _F["storage_max_power_w"],
    _F["storage_efficiency"],
)
_SOC_MIN, _SOC_MAX = _F["storage_soc_min"], _F["storage_soc_max"]
_PROPORTIONAL, _ETA_CONST = _F["proportional_blending"], _F["electrical_efficiency_constant"]
_S = {name: i for i, name in enumerate(STATE_ROWS)}
_X, _DIR, _SPEED, _ACC = (
    _S["position_m"],
    _S["direction"],
    _S["speed_m_per_s"],
    _S["acceleration_m_per_s2"],
)
_TRACTION, _BRAKE = _S["traction_n"], _S["brake_n"]
_ELECTRIC, _PNEUMATIC = _S["electric_brake_n"], _S["pneumatic_brake_n"]
_SOC, _VOLTAGE = _S["storage_soc"], _S["pantograph_voltage_v"]
_SPEED_OFF, _CURRENT_OFF = 0, 1
_N_COLUMNS = len(SpeedColumn)
_C = {name: i for i, name in enumerate(CTX_ROWS)}
_T_MAX, _S_MAX, _EM_MAX = (
    _C["traction_max_n"],
    _C["brake_max_service_n"],
    _C["brake_max_emergency_n"],
)
_EL_MAX, _ETA_M, _V = _C["electric_brake_max_n"], _C["mechanical_efficiency"], _C["speed_m_per_s"]
_RES, _GRADE, _CURVE = _C["resistance_n"], _C["grade_force_n"], _C["curve_force_n"]
_PASSIVE, _MEAN_H = _C["passive_n"], _C["mean_elevation_m"]
_P = {name: i for i, name in enumerate(PLAN_ROWS)}
_T_MEAN, _B_MEAN, _T_END, _B_END = 0, 1, 2, 3
_EL_MEAN, _PN_MEAN, _PN_MAX = (
    _P["electric_brake_mean_n"],
    _P["pneumatic_brake_mean_n"],
    _P["pneumatic_max_n"],
)
_ACCEPTED, _MOTOR, _GENERATED = _P["accepted_regen_w"], _P["motor_w"], _P["generated_w"]
_STORAGE, _DRAW, _OFFERED = _P["storage_w"], _P["line_draw_w"], _P["regen_offered_w"]
_ETA_T, _ETA_B = _P["electrical_efficiency_traction"], _P["electrical_efficiency_brake"]
_CHAIN_T, _CHAIN_B = _P["traction_chain"], _P["brake_chain"]
_V_STEP = _P["step_speed_m_per_s"]
_L = {name: i for i, name in enumerate(LEDGER_ROWS)}
_J_TRACTION_WHEEL = _L["traction_wheel_j"]
_J_ELECTRIC_BRAKE_WHEEL = _L["electric_brake_wheel_j"]
_J_PNEUMATIC_HEAT = _L["pneumatic_heat_j"]
_J_RESISTANCE = _L["resistance_j"]
_J_GRADIENT = _L["gradient_j"]
_J_STORAGE_DISCHARGE = _L["storage_discharge_j"]
_J_STORAGE_CHARGE = _L["storage_charge_j"]
_J_LINE_TRACTION = _L["line_traction_j"]
_J_REGEN_OFFERED = _L["regen_offered_j"]
_J_REGEN_ACCEPTED = _L["regen_accepted_j"]
_J_RHEOSTAT = _L["rheostat_j"]
_J_AUXILIARIES = _L["auxiliaries_j"]
_J_CONVERSION_LOSS = _L["conversion_loss_j"]
_J_CORRECTION = _L["correction_j"]
_ALPHA, _PHI = LAG_ROWS.index("alpha"), LAG_ROWS.index("phi")


# ---- the rules, per train --------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _node(x: float, inv_step: float, shift: float, n_points: int, offset: int) -> int:
    """Nearest node of a uniform grid (clamped to its ends), plus the row offset."""
    pos = min(max(x * inv_step + shift, 0.0), float(n_points - 1))
    return int(pos) + offset


@njit(cache=True, error_model="numpy")
def _segment(x: float, table: Any) -> int:
    """Segment j of a (knots, values, slopes) table with knots[j] ≤ x < knots[j+1]."""
    lo, hi = 0, table.shape[1] - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if table[0, mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy")
def _interp(x: float, table: Any, j: int) -> tuple[float, int]:
    """``np.interp`` for one value (the same arithmetic, with numpy's own slopes), from a
    guess ``j`` of its segment (walked from there); (value, segment)."""
    last = table.shape[1] - 1
    while j > 0 and x < table[0, j]:
        j -= 1
    while j < last - 1 and x >= table[0, j + 1]:
        j += 1
    if x < table[0, 0]:
        return table[1, 0], j
    if x >= table[0, last]:
        return table[1, last], j
    return table[2, j] * (x - table[0, j]) + table[1, j], j


@njit(cache=True, error_model="numpy")
def _davis(v: float, a: float, b: float, c: float) -> float:
    """Davis running resistance A + B·v + C·v² (N)."""
    return (c * v + b) * v + a


@njit(cache=True, error_model="numpy")
def _train_forces(  # noqa: PLR0917 (numba: positional)
    head: float, tail: float, wpl: float, elevation: Any, curve: Any, curves: bool
) -> tuple[float, float, float]:
    """(m·g·i_mean, m·g·c_mean, mean elevation) from the cumulative elevation and curve
    integrals at head and tail (tables of ``LineProfile.kernel_tables``)."""
    h_head, j = _interp(head, elevation, _segment(head, elevation))
    h_tail, _ = _interp(tail, elevation, j)
    c_mean = 0.0
    if curves:
        k_head, j = _interp(head, curve, _segment(head, curve))
        k_tail, _ = _interp(tail, curve, j)
        c_mean = abs(k_head - k_tail) * wpl
    return (h_head - h_tail) * wpl, c_mean, 0.5 * (h_head + h_tail)


@njit(cache=True, error_model="numpy")
def _lagged(target: float, start: float, limit: float, alpha: float, phi: float) -> Any:
    """First-order lag over the step: (mean, end value), neither above the limit."""
    diff = start - target
    return min(target + diff * phi, limit), min(target + diff * alpha, limit)


@njit(cache=True, error_model="numpy")
def _blend(brake: float, electric_max: float, pneumatic_max: float, proportional: bool) -> float:
    """Electric share of a braking effort: electric first up to its limit, or (proportional)
    both brakes at the same fraction of their maximum; pneumatic_only has electric_max 0."""
    if not proportional:
        return min(brake, electric_max)
    total = electric_max + pneumatic_max
    share = electric_max / total if total > 0.0 else 0.0
    return min(brake * share, electric_max)


@njit(cache=True, error_model="numpy")
def _storage_room(soc: float, fleet: Any, i: int) -> tuple[float, float]:
    """(energy the storage can give, energy it can take), J on the electrical side."""
    cap, eff = fleet[_CAP, i], fleet[_S_EFF, i]
    available = max(soc - fleet[_SOC_MIN, i], 0.0) * cap * eff
    room = max(fleet[_SOC_MAX, i] - soc, 0.0) * cap / eff
    return available, room


@njit(cache=True, error_model="numpy")
def _exchange(net: float, limit: float, available: float, room: float) -> tuple[float, float]:
    """Storage first: (discharge, charge) covering demand / taking surplus within limits."""
    discharge = min(max(net, 0.0), limit, available)
    charge = min(max(-net, 0.0), limit, room)
    return discharge, charge


@njit(cache=True, error_model="numpy")
def _electrical(  # noqa: PLR0917 (numba: positional)
    plan: Any, i: int, wheel_t: float, wheel_b: float, eta_m: float, voltage: float, soc: float,
    fleet: Any, eff_table: Any, offset: int, n_current: int, inv_current_step: float,
    has_const: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """Seed 000 eq. 6, W_e = W_aux + W_storage + W_line, with P_motor = P_wheel/(η_m·η_e)
    in traction and P_gen = P_wheel·η_m·η_e in braking; η_e at the converter current
    estimated from the last pantograph voltage (P_wheel/η_m/V), not iterated."""
    if has_const:
        eta_t = eta_b = fleet[_ETA_CONST, i]
    else:
        u = max(voltage, 1.0)
        eta_t = eff_table[_node(wheel_t / (eta_m * u), inv_current_step, 0.5, n_current, offset)]
        eta_b = eff_table[_node(wheel_b * eta_m / u, inv_current_step, 0.5, n_current, offset)]
    chain_t = 1.0 / (eta_m * eta_t)
    chain_b = eta_m * eta_b
    motor = wheel_t * chain_t
    generated = wheel_b * chain_b
    net = motor - generated + fleet[_AUX, i]
    storage = 0.0
    if has_storage:
        available, room = _storage_room(soc, fleet, i)
        discharge, charge = _exchange(net, fleet[_S_POWER, i], available / dt, room / dt)
        storage = discharge - charge
        net = net - storage
    plan[_MOTOR, i] = motor
    plan[_GENERATED, i] = generated
    plan[_STORAGE, i] = storage
    plan[_DRAW, i] = max(net, 0.0)
    plan[_OFFERED, i] = max(-net, 0.0)
    plan[_ETA_T, i] = eta_t
    plan[_ETA_B, i] = eta_b
    plan[_CHAIN_T, i] = chain_t
    plan[_CHAIN_B, i] = chain_b


# ---- the stages ------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def observe(  # noqa: PLR0917 (numba: positional)
    ctx: Any, trains: Any, st: Any, dt: float, fleet: Any, tables: Any, offsets: Any,
    n_speed: int, inv_speed_step: float, elevation: Any, curve: Any, curves: bool,
) -> None:  # fmt: skip
    """Start-of-step context of ``trains`` (slots): limits at the mid-step speed, forces at
    the mid-step position."""
    half = 0.5 * dt
    for k in range(trains.shape[0]):
        i = trains[k]
        v = st[_SPEED, i]
        v_mid = v + st[_ACC, i] * half
        node = _node(v_mid, inv_speed_step, 0.5, n_speed, offsets[_SPEED_OFF, i])
        for r in range(_N_COLUMNS):
            ctx[r, i] = tables[r, node]
        d = st[_DIR, i]
        head = st[_X, i] + d * v * half
        tail = head - d * fleet[_LENGTH, i]
        grade, c_mean, mean_h = _train_forces(head, tail, fleet[_WPL, i], elevation, curve, curves)
        resistance = _davis(v, fleet[_DAVIS_A, i], fleet[_DAVIS_B, i], fleet[_DAVIS_C, i])
        ctx[_V, i] = v
        ctx[_RES, i] = resistance
        ctx[_GRADE, i] = grade
        ctx[_CURVE, i] = c_mean
        ctx[_PASSIVE, i] = resistance + grade + c_mean
        ctx[_MEAN_H, i] = mean_h


@njit(cache=True, error_model="numpy")
def _integrate(  # noqa: PLR0917 (numba: positional)
    v0: float, fixed: float, r0: float, m: float, da: float, db: float, dc: float, dt: float
) -> tuple[float, float, float, float]:
    """One step of the motion (Heun for the Davis resistance, ``fixed`` = the step means of
    the other forces): (v1, r_mean, a_mean, distance). A train that would reverse stops
    inside the step, at v0/(−a_mean)."""
    v_pred = max(v0 + (fixed - r0) / m * dt, 0.0)
    r_mean = 0.5 * (r0 + _davis(v_pred, da, db, dc))
    a_mean = (fixed - r_mean) / m
    v1 = v0 + a_mean * dt
    t_move = v0 / max(-a_mean, 1e-12) if v1 < 0.0 else dt
    v1 = max(v1, 0.0)
    return v1, r_mean, a_mean, 0.5 * (v0 + v1) * t_move


@njit(cache=True, error_model="numpy")
def _step_speed(plan: Any, ctx: Any, fleet: Any, i: int, dt: float) -> float:
    """The mean speed over the step the plan's efforts give (distance / dt): the speed at
    which the wheel powers, and so the demand at the pantograph, are reckoned, so that the
    power the line is asked for is the work the train then does over the step."""
    fixed = plan[_T_MEAN, i] - plan[_B_MEAN, i] - ctx[_GRADE, i] - ctx[_CURVE, i]
    ds = _integrate(
        ctx[_V, i], fixed, ctx[_RES, i], fleet[_MASS_I, i], fleet[_DAVIS_A, i],
        fleet[_DAVIS_B, i], fleet[_DAVIS_C, i], dt,
    )[3]  # fmt: skip
    v = ds / dt
    plan[_V_STEP, i] = v
    return v


@njit(cache=True, error_model="numpy")
def prepare(  # noqa: PLR0917 (numba: positional)
    plan: Any, trains: Any, ctx: Any, fractions: Any, emergency: Any, st: Any, fleet: Any,
    lag: Any, eff_table: Any, offsets: Any, n_current: int, inv_current_step: float,
    has_const: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """Requests (clipped to 0..1) → targets → lagged efforts → blending → electrical demand,
    for ``trains`` (slots)."""
    for k in range(trains.shape[0]):
        i = trains[k]
        em = emergency[i]
        t_max = ctx[_T_MAX, i]
        b_max = ctx[_EM_MAX, i] if em else ctx[_S_MAX, i]
        alpha, phi = lag[_ALPHA, i], lag[_PHI, i]
        t_target = min(max(fractions[0, i], 0.0), 1.0) * t_max
        b_target = min(max(fractions[1, i], 0.0), 1.0) * b_max
        t_mean, t_end = _lagged(t_target, st[_TRACTION, i], t_max, alpha, phi)
        b_mean, b_end = _lagged(b_target, st[_BRAKE, i], b_max, alpha, phi)
        pn_max = fleet[_PN_EMERGENCY, i] if em else fleet[_PN_SERVICE, i]
        electric = _blend(b_mean, ctx[_EL_MAX, i], pn_max, fleet[_PROPORTIONAL, i] > 0.0)
        plan[_T_MEAN, i] = t_mean
        plan[_B_MEAN, i] = b_mean
        plan[_T_END, i] = t_end
        plan[_B_END, i] = b_end
        plan[_EL_MEAN, i] = electric
        plan[_PN_MEAN, i] = b_mean - electric
        plan[_PN_MAX, i] = pn_max
        plan[_ACCEPTED, i] = np.inf
        v = _step_speed(plan, ctx, fleet, i, dt)
        _electrical(
            plan, i, t_mean * v, electric * v, ctx[_ETA_M, i], st[_VOLTAGE, i], st[_SOC, i],
            fleet, eff_table, offsets[_CURRENT_OFF, i], n_current, inv_current_step, has_const,
            has_storage, dt,
        )  # fmt: skip


@njit(cache=True, error_model="numpy")
def line_response(  # noqa: PLR0917 (numba: positional)
    burned_w: Any, trains: Any, plan: Any, ctx: Any, st: Any, voltage: Any, accepted_w: Any,
    delivered_w: Any, has_delivered: bool, fleet: Any, offsets: Any, eff_table: Any,
    n_current: int, inv_current_step: float, has_const: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """Traction cut to what was delivered (the shortfall from the motors alone; the
    low-voltage limitation is the power solver's, already in what it delivered); refused
    regeneration burned up to the rheostat's rating, beyond it the electric brake cut and
    the pneumatic brake topping up. ``voltage``, ``accepted_w``, ``delivered_w`` and
    ``burned_w`` are per entry of ``trains`` (slots): entry k belongs to slot trains[k]."""
    for k in range(trains.shape[0]):
        i = trains[k]
        u, accepted_in = voltage[k], accepted_w[k]  # read before writing: inputs may alias
        delivered = delivered_w[k] if has_delivered else 0.0
        st[_VOLTAGE, i] = u
        share = 1.0
        if has_delivered:
            motor = plan[_MOTOR, i]
            shortfall = max(plan[_DRAW, i] - delivered, 0.0)
            ratio = (motor - shortfall) / motor if motor > 0.0 else 1.0
            share = min(max(ratio, 0.0), 1.0)
        plan[_T_MEAN, i] *= share
        plan[_T_END, i] *= share
        offered = plan[_OFFERED, i]
        accepted = min(max(accepted_in, 0.0), offered)
        refused = offered - accepted
        burned = min(refused, fleet[_RHEOSTAT, i])
        cut_w = refused - burned
        v, eta_m = plan[_V_STEP, i], ctx[_ETA_M, i]
        per_newton_w = v * eta_m * plan[_ETA_B, i]
        cut_n = min(cut_w / per_newton_w if per_newton_w > 0.0 else 0.0, plan[_EL_MEAN, i])
        room_n = max(plan[_PN_MAX, i] - plan[_PN_MEAN, i], 0.0)
        electric = plan[_EL_MEAN, i] - cut_n
        pneumatic = plan[_PN_MEAN, i] + min(cut_n, room_n)
        plan[_EL_MEAN, i] = electric
        plan[_PN_MEAN, i] = pneumatic
        plan[_B_MEAN, i] = electric + pneumatic
        plan[_ACCEPTED, i] = accepted
        burned_w[k] = burned
        v = _step_speed(plan, ctx, fleet, i, dt)
        _electrical(
            plan, i, plan[_T_MEAN, i] * v, electric * v, eta_m, u, st[_SOC, i], fleet,
            eff_table, offsets[_CURRENT_OFF, i], n_current, inv_current_step, has_const,
            has_storage, dt,
        )  # fmt: skip


@njit(cache=True, error_model="numpy")
def advance(  # noqa: PLR0917 (numba: positional)
    ds_m: Any, trains: Any, energy: Any, st: Any, plan: Any, ctx: Any, fleet: Any,
    line_limited: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """Heun for the Davis resistance, the other forces at their step means; a train that
    would reverse stops inside the step; every work booked as its force × the distance.
    ``trains``: the slots to move (``ds_m[i]`` for slot i)."""
    inv_dt = 1.0 / dt
    for k in range(trains.shape[0]):
        i = trains[k]
        v0, m = ctx[_V, i], fleet[_MASS_I, i]
        traction, electric, pneumatic = plan[_T_MEAN, i], plan[_EL_MEAN, i], plan[_PN_MEAN, i]
        grade, curve, r0 = ctx[_GRADE, i], ctx[_CURVE, i], ctx[_RES, i]
        fixed = traction - plan[_B_MEAN, i] - grade - curve
        v1, r_mean, _a, ds = _integrate(
            v0, fixed, r0, m, fleet[_DAVIS_A, i], fleet[_DAVIS_B, i], fleet[_DAVIS_C, i], dt
        )
        energy[_J_TRACTION_WHEEL, i] += traction * ds
        energy[_J_ELECTRIC_BRAKE_WHEEL, i] += electric * ds
        energy[_J_PNEUMATIC_HEAT, i] += pneumatic * ds
        energy[_J_RESISTANCE, i] += (r_mean + curve) * ds
        energy[_J_GRADIENT, i] += grade * ds
        _book_electrical(
            energy, i, traction * ds, electric * ds, plan, fleet, st, line_limited, has_storage, dt
        )
        st[_X, i] += st[_DIR, i] * ds
        st[_ACC, i] = (v1 - v0) * inv_dt
        st[_SPEED, i] = v1
        st[_TRACTION, i] = plan[_T_END, i]
        st[_BRAKE, i] = plan[_B_END, i]
        st[_ELECTRIC, i] = electric
        st[_PNEUMATIC, i] = pneumatic
        ds_m[i] = ds


@njit(cache=True, error_model="numpy")
def _book_electrical(  # noqa: PLR0917 (numba: positional)
    energy: Any, i: int, wheel_t: float, wheel_b: float, plan: Any, fleet: Any, st: Any,
    line_limited: bool, has_storage: bool, dt: float,
) -> None:  # fmt: skip
    """Electrical side from the mechanical work done in the step (not from the start-of-step
    power the line was told), with the plan's efficiencies; updates the state of charge."""
    motor = wheel_t * plan[_CHAIN_T, i]
    generated = wheel_b * plan[_CHAIN_B, i]
    aux = fleet[_AUX, i] * dt
    net = motor - generated + aux
    if has_storage:
        soc = st[_SOC, i]
        available, room = _storage_room(soc, fleet, i)
        discharge, charge = _exchange(net, fleet[_S_POWER, i] * dt, available, room)
        cap, eff = fleet[_CAP, i], fleet[_S_EFF, i]
        st[_SOC, i] = soc + ((charge * eff - discharge / eff) / cap if cap > 0.0 else 0.0)
        storage = discharge - charge
        net = net - storage
        energy[_J_STORAGE_DISCHARGE, i] += max(storage, 0.0)
        energy[_J_STORAGE_CHARGE, i] += max(-storage, 0.0)
    offered = max(-net, 0.0)
    energy[_J_LINE_TRACTION, i] += max(net, 0.0)
    energy[_J_REGEN_OFFERED, i] += offered
    if line_limited:
        accepted = min(offered, plan[_ACCEPTED, i] * dt)
        energy[_J_REGEN_ACCEPTED, i] += accepted
        energy[_J_RHEOSTAT, i] += offered - accepted
    else:
        energy[_J_REGEN_ACCEPTED, i] += offered
    energy[_J_AUXILIARIES, i] += aux
    energy[_J_CONVERSION_LOSS, i] += (motor - wheel_t) + (wheel_b - generated)


@njit(cache=True, error_model="numpy")
def sync(  # noqa: PLR0917 (numba: positional)
    energy: Any, st: Any, trains: Any, new_speed: Any, new_position: Any, fleet: Any
) -> None:
    """Speed and position of ``trains`` from SUMO (``new_*[k]`` for ``trains[k]``); the
    kinetic-energy difference into the correction."""
    for k in range(trains.shape[0]):
        i = trains[k]
        half_m = 0.5 * fleet[_MASS_I, i]
        v_old, v_new = st[_SPEED, i], new_speed[k]
        st[_X, i] = new_position[k]
        st[_SPEED, i] = v_new
        energy[_J_CORRECTION, i] += half_m * (v_new * v_new) - half_m * (v_old * v_old)


# ---- the same rules over arrays, for callers outside the step --------------------------
@njit(cache=True, error_model="numpy")
def grid_lookup_all(table: Any, offset: Any, n_points: int, inv_step: float, x: Any) -> Any:
    """``table`` (k, m) read at each train's nearest node: (k, n)."""
    out = np.empty((table.shape[0], x.shape[0]))
    for i in range(x.shape[0]):
        k = _node(x[i], inv_step, 0.5, n_points, offset[i])
        for r in range(table.shape[0]):
            out[r, i] = table[r, k]
    return out


@njit(cache=True, error_model="numpy")
def davis_all(out: Any, v: Any, a: Any, b: Any, c: Any) -> None:
    for i in range(v.shape[0]):
        out[i] = _davis(v[i], a[i], b[i], c[i])


@njit(cache=True, error_model="numpy")
def train_forces_all(  # noqa: PLR0917 (numba: positional)
    out: Any, head: Any, tail: Any, wpl: Any, elevation: Any, curve: Any
) -> None:
    for i in range(head.shape[0]):
        out[0, i], out[1, i], out[2, i] = _train_forces(
            head[i], tail[i], wpl[i], elevation, curve, True
        )
