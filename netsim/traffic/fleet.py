"""Compile rolling stock into a structure of arrays, one entry per train (a ``Fleet``).

Every speed-dependent characteristic (traction limit, electric-brake limit, adhesion
limit, mechanical efficiency) is resampled once onto a common speed grid so that a
per-step lookup for all trains is one index computation and one gather; likewise the
electrical efficiency on a current grid. (The low-voltage traction limitation belongs to
the power solver: ``netsim.power.from_scenario.train_limitation`` compiles a rolling
stock's ``traction_current_limitation``.) The maximum efforts already include the power
limit (P/v) and the adhesion limit (seed 000 eq. 1–3): traction ≤ k_m·m·g·μ(v), total
braking ≤ m·g·μ(v).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.scenario.rolling_stock import (
    CurtiusKnifflerAdhesion,
    MullerAdhesion,
    RollingStock,
    TableAdhesion,
)
from netsim.scenario.tables import EfficiencyByCurrent, EfficiencyBySpeed
from netsim.traffic.forces import G_M_PER_S2, curtius_kniffler_mu, muller_mu
from netsim.traffic.kernel import FLEET_ROWS, LAG_ROWS, ROW_OFFSETS, SpeedColumn

__all__ = ["Blending", "Fleet", "SpeedColumn", "compile_fleet"]

FloatArray = NDArray[np.float64]
KMH = 1.0 / 3.6


class Blending(IntEnum):
    """How a braking request is shared between the electric and the pneumatic brake."""

    ELECTRIC_FIRST = 0
    PROPORTIONAL = 1
    PNEUMATIC_ONLY = 2


@dataclass(frozen=True, slots=True, eq=False)
class Fleet:
    """Per-train constants (arrays of length ``n``) and resampled tables.

    The per-train float constants are rows of one block ``per_train`` (``kernel.FLEET_ROWS``)
    and the two row offsets rows of ``row_offsets``, so that the compiled step takes
    each as one argument; the named fields are views of them (writes go through).
    """

    names: tuple[str, ...]
    mass_kg: FloatArray
    inertial_mass_kg: FloatArray  # m·(1+γ)
    length_m: FloatArray
    max_speed_m_per_s: FloatArray
    davis_a_n: FloatArray
    davis_b_n_per_m_per_s: FloatArray
    davis_c_n_per_m_per_s2: FloatArray
    effort_time_constant_s: FloatArray
    auxiliary_power_w: FloatArray
    pneumatic_service_n: FloatArray
    pneumatic_emergency_n: FloatArray
    planning_deceleration_m_per_s2: FloatArray
    gravity_share_2g: FloatArray  # 2·g/(1+γ): v² gained per metre of rise (braking curves)
    weight_n: FloatArray  # m·g
    weight_per_length_n_per_m: FloatArray  # m·g/L: gradient force per metre of rise under the train
    proportional_blending: FloatArray  # 1.0 where proportional, 0.0 where not
    rheostat_max_power_w: FloatArray  # 0 = no on-board resistor
    max_regen_voltage_v: FloatArray  # NaN = the power supply's rule
    storage_capacity_j: FloatArray  # 0 = no on-board storage
    storage_max_power_w: FloatArray
    storage_efficiency: FloatArray
    storage_soc_min: FloatArray
    storage_soc_max: FloatArray
    storage_soc_initial: FloatArray
    speed_step_m_per_s: float
    n_speed: int
    speed_tables: FloatArray  # shape (5, n_types·n_speed): rows SpeedColumn, then type-major
    current_step_a: float
    n_current: int
    electrical_efficiency: FloatArray  # shape (n·n_current,)
    electrical_efficiency_constant: FloatArray | None  # set when no train has a table (a row
    # of per_train; the row is NaN otherwise)
    speed_row_offset: NDArray[np.intp]
    current_row_offset: NDArray[np.intp]
    any_storage: bool
    any_proportional_blending: bool
    planning_deceleration_2_m_per_s2: FloatArray  # 2·b, for braking curves
    per_train: FloatArray  # shape (len(FLEET_ROWS), n): the float fields above, as rows
    row_offsets: NDArray[np.intp]  # shape (2, n): speed, current row offsets
    _lag_cache: dict[float, FloatArray] = field(default_factory=dict)
    _every: dict[int, NDArray[np.intp]] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.names)

    def trains_or_all(self, trains: NDArray[np.intp] | None) -> NDArray[np.intp]:
        """The slots a per-step kernel works on: ``trains``, or every train (None; one
        read-only ``arange`` reused)."""
        if trains is not None:
            return trains
        every = self._every.get(self.n)  # (a frozen dataclass with slots: a dict as cache)
        if every is None:
            every = np.arange(self.n, dtype=np.intp)
            every.flags.writeable = False
            self._every[self.n] = every
        return every

    @property
    def has_storage(self) -> bool:
        return self.any_storage

    @property
    def any_proportional(self) -> bool:
        return self.any_proportional_blending

    def lag_coefficients(self, dt_s: float) -> FloatArray:
        """Per-train coefficients of the first-order effort lag over a step of ``dt_s``,
        shape (4, n), rows ``kernel.LAG_ROWS``: α, φ, 1/(1−φ) and 1/(dt + τ).

        With target F* and start value F0: end value F* + (F0−F*)·α, step mean
        F* + (F0−F*)·φ, α = exp(−dt/τ), φ = τ/dt·(1−α); τ = 0 gives α = φ = 0. The
        driver inverts the mean with the gain 1/(1−φ), and closes a speed gap at the rate
        1/(dt + τ) so that the lagged effort does not overshoot a set speed.
        """
        cached = self._lag_cache.get(dt_s)
        if cached is None:
            tau = self.effort_time_constant_s
            with np.errstate(divide="ignore"):
                alpha = np.where(tau > 0, np.exp(-dt_s / np.where(tau > 0, tau, 1.0)), 0.0)
            phi = np.where(tau > 0, tau / dt_s * (1.0 - alpha), 0.0)
            rows = {
                "alpha": alpha,
                "phi": phi,
                "gain": 1.0 / (1.0 - phi),
                "approach_rate": 1.0 / (dt_s + tau),
            }
            cached = np.vstack([np.zeros((0, self.n))] + [rows[name] for name in LAG_ROWS])
            self._lag_cache[dt_s] = cached
        return cached


def _adhesion_mu(adhesion: object, speed_kmh: FloatArray) -> FloatArray:
    if isinstance(adhesion, MullerAdhesion):
        return muller_mu(speed_kmh, mu0=adhesion.mu0, k_per_kmh=adhesion.k_per_kmh)
    if isinstance(adhesion, CurtiusKnifflerAdhesion):
        return curtius_kniffler_mu(speed_kmh, scale=adhesion.scale)
    if isinstance(adhesion, TableAdhesion):
        return np.interp(speed_kmh, adhesion.speed_kmh, adhesion.mu)
    raise TypeError(f"unknown adhesion model {adhesion!r}")


def _power_capped_effort(
    speed_kmh: FloatArray, table_kmh: list[float], force_kn: list[float], max_power_w: float
) -> FloatArray:
    effort = np.interp(speed_kmh, table_kmh, force_kn) * 1000.0
    v = speed_kmh * KMH
    with np.errstate(divide="ignore"):
        power_cap = np.where(v > 0, max_power_w / np.where(v > 0, v, 1.0), np.inf)
    return np.minimum(effort, power_cap)


def _speed_table(rs: RollingStock, speed_kmh: FloatArray) -> FloatArray:
    mass = rs.mass_kg
    mu = _adhesion_mu(rs.adhesion, speed_kmh)
    tr = rs.traction
    traction = _power_capped_effort(
        speed_kmh, tr.effort.speed_kmh, tr.effort.force_kn, tr.max_power_w
    )
    traction = np.minimum(traction, tr.motored_weight_share * mass * G_M_PER_S2 * mu)
    electric = rs.braking.electric
    if electric is None or rs.braking.blending == "pneumatic_only":
        ebrake = np.zeros_like(speed_kmh)
    else:
        ebrake = _power_capped_effort(
            speed_kmh, electric.effort.speed_kmh, electric.effort.force_kn, electric.max_power_w
        )
    mech = rs.efficiency.mechanical
    if isinstance(mech, EfficiencyBySpeed):
        eta_m = np.interp(speed_kmh, mech.speed_kmh, mech.efficiency)
    else:
        eta_m = np.full_like(speed_kmh, mech)
    # pneumatic effort: "the deceleration it alone gives the loaded train on the level"
    inertial = mass * rs.rotating_mass_factor
    pneumatic = rs.braking.pneumatic
    adhesion = mass * G_M_PER_S2 * mu
    service = np.minimum(adhesion, ebrake + inertial * pneumatic.service_deceleration_m_per_s2)
    emergency = np.minimum(adhesion, ebrake + inertial * pneumatic.emergency_deceleration_m_per_s2)
    return np.vstack([traction, service, emergency, ebrake, eta_m])


def _electrical_row(rs: RollingStock, current_a: FloatArray) -> FloatArray:
    elec = rs.efficiency.electrical
    if isinstance(elec, EfficiencyByCurrent):
        return np.interp(current_a, elec.current_a, elec.efficiency)
    return np.full_like(current_a, elec)


def _constant_electrical(rs_list: Sequence[RollingStock]) -> FloatArray | None:
    values = [rs.efficiency.electrical for rs in rs_list]
    if any(isinstance(v, EfficiencyByCurrent) for v in values):
        return None
    return np.asarray(values, dtype=np.float64)


def _grid(top: float, step: float) -> FloatArray:
    n = int(np.ceil(top / step)) + 2
    return np.arange(n, dtype=np.float64) * step


def _arr(values: Sequence[float]) -> FloatArray:
    return np.asarray(values, dtype=np.float64)


def _per_train(rs_list: Sequence[RollingStock]) -> dict[str, Any]:
    """The scalar characteristics of every train as arrays (Fleet fields)."""
    mass = _arr([rs.mass_kg for rs in rs_list])
    factor = _arr([rs.rotating_mass_factor for rs in rs_list])
    pneumatic = [rs.braking.pneumatic for rs in rs_list]
    storage = [rs.onboard_storage for rs in rs_list]
    electric = [rs.braking.electric for rs in rs_list]
    plan_decel = _arr([rs.braking.service_deceleration_m_per_s2 for rs in rs_list])
    proportional = [rs.braking.blending == "proportional" for rs in rs_list]
    return {
        "mass_kg": mass,
        "inertial_mass_kg": mass * factor,
        "length_m": _arr([rs.length_m for rs in rs_list]),
        "max_speed_m_per_s": _arr([rs.max_speed_kmh * KMH for rs in rs_list]),
        "davis_a_n": _arr([rs.davis.a_n for rs in rs_list]),
        "davis_b_n_per_m_per_s": _arr([rs.davis.b_n_per_m_per_s for rs in rs_list]),
        "davis_c_n_per_m_per_s2": _arr([rs.davis.c_n_per_m_per_s2 for rs in rs_list]),
        "effort_time_constant_s": _arr([rs.effort_time_constant_s for rs in rs_list]),
        "auxiliary_power_w": _arr([rs.auxiliary_power_w for rs in rs_list]),
        # "the deceleration it alone gives the loaded train on the level": F = m(1+γ)·a
        "pneumatic_service_n": mass
        * factor
        * _arr([p.service_deceleration_m_per_s2 for p in pneumatic]),
        "pneumatic_emergency_n": mass
        * factor
        * _arr([p.emergency_deceleration_m_per_s2 for p in pneumatic]),
        "planning_deceleration_m_per_s2": plan_decel,
        "planning_deceleration_2_m_per_s2": 2.0 * plan_decel,
        "gravity_share_2g": 2.0 * G_M_PER_S2 / factor,
        "weight_n": mass * G_M_PER_S2,
        "weight_per_length_n_per_m": mass * G_M_PER_S2 / _arr([rs.length_m for rs in rs_list]),
        "proportional_blending": np.array(proportional, dtype=np.float64),
        "any_proportional_blending": any(proportional),
        "rheostat_max_power_w": _arr(
            [
                0.0 if e is None or e.rheostat_max_power_w is None else e.rheostat_max_power_w
                for e in electric
            ]
        ),
        "max_regen_voltage_v": _arr(
            [np.nan if rs.max_regen_voltage_v is None else rs.max_regen_voltage_v for rs in rs_list]
        ),
        "storage_capacity_j": _arr([0.0 if s is None else s.capacity_kwh * 3.6e6 for s in storage]),
        "storage_max_power_w": _arr([0.0 if s is None else s.max_power_w for s in storage]),
        "storage_efficiency": _arr([1.0 if s is None else s.efficiency for s in storage]),
        "storage_soc_min": _arr([0.0 if s is None else s.soc_min for s in storage]),
        "storage_soc_max": _arr([0.0 if s is None else s.soc_max for s in storage]),
        "storage_soc_initial": _arr([0.0 if s is None else s.soc_initial for s in storage]),
        "any_storage": any(s is not None for s in storage),
        "electrical_efficiency_constant": _constant_electrical(rs_list),
    }


def _tables(
    types: Sequence[RollingStock],
    type_of: NDArray[np.intp],
    *,
    speed_step_kmh: float,
    current_step_a: float,
) -> dict[str, Any]:
    """Speed and current tables, one block of rows per distinct rolling stock."""
    speed_kmh = _grid(max((rs.max_speed_kmh for rs in types), default=1.0), speed_step_kmh)
    currents = [
        rs.efficiency.electrical.current_a[-1]
        for rs in types
        if isinstance(rs.efficiency.electrical, EfficiencyByCurrent)
    ]
    current = _grid(max([3000.0, *currents]), current_step_a)
    return {
        "speed_step_m_per_s": speed_step_kmh * KMH,
        "n_speed": len(speed_kmh),
        "speed_tables": np.concatenate(
            [np.zeros((len(SpeedColumn), 0))] + [_speed_table(rs, speed_kmh) for rs in types],
            axis=1,
        ),
        "current_step_a": current_step_a,
        "n_current": len(current),
        "electrical_efficiency": np.concatenate(
            [np.zeros(0)] + [_electrical_row(rs, current) for rs in types]
        ),
        "speed_row_offset": type_of * len(speed_kmh),
        "current_row_offset": type_of * len(current),
    }


def compile_fleet(
    rolling_stocks: Sequence[RollingStock],
    *,
    names: Sequence[str] | None = None,
    speed_step_kmh: float = 0.05,
    current_step_a: float = 1.0,
) -> Fleet:
    """One ``Fleet`` entry per element of ``rolling_stocks`` (one per train, types may repeat).

    Tables are read at the nearest grid node: with 0.05 km/h steps an effort in the
    constant-power zone (P/v) is off by at most 0.025 % at 100 km/h (0.25 % at 10 km/h,
    where tables are usually flat); 1 A steps for the electrical efficiency.
    """
    rs_list = list(rolling_stocks)
    train_names = tuple(names) if names is not None else tuple(str(i) for i in range(len(rs_list)))
    if len(train_names) != len(rs_list):
        raise ValueError("names and rolling_stocks must have the same length")
    # tables are stored once per distinct rolling stock; trains point at their type's rows
    keys = [rs.model_dump_json() for rs in rs_list]
    first_of: dict[str, int] = {}
    type_of = np.array([first_of.setdefault(k, len(first_of)) for k in keys], dtype=np.intp)
    types = [rs_list[keys.index(k)] for k in first_of]
    tables = _tables(
        types,
        type_of,
        speed_step_kmh=speed_step_kmh,
        current_step_a=current_step_a,
    )
    per_train = _per_train(rs_list)
    const = per_train["electrical_efficiency_constant"]
    if const is None:
        per_train["electrical_efficiency_constant"] = np.full(len(rs_list), np.nan)
    block = np.vstack([np.zeros((0, len(rs_list)))] + [per_train[k] for k in FLEET_ROWS])
    per_train.update({k: block[i] for i, k in enumerate(FLEET_ROWS)}, per_train=block)
    if const is None:
        per_train["electrical_efficiency_constant"] = None
    offsets = np.vstack([np.zeros((0, len(rs_list)), np.intp)] + [tables[k] for k in ROW_OFFSETS])
    tables.update({k: offsets[i] for i, k in enumerate(ROW_OFFSETS)}, row_offsets=offsets)
    return Fleet(names=train_names, **per_train, **tables)
