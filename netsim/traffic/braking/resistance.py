"""Specific running resistance w_os(v) of the train in N/kN.

Seed 001, eq. (10): w_os = w' + w'' with
    w'  = 2.4 + 0.011 v + 0.00035 v²                 (motor units / locomotive part)
    w'' = 0.7 + (3 + 0.108 v + 0.0025 v²) / m_vo     (cars; m_vo = car mass in t)
v in km/h. NOTE: the w column printed in seed 001's Table 2 does not follow this
formula (see docs/validation.md); cases reproducing Table 2 give that column as a table.

A case may also give the whole train's Davis resistance R(v) = A + B·v + C·v² (N, v in
m/s; the form netsim's rolling stock and OSRD use), converted to N/kN with the case's
mass: w = 1000·R/(m·g).
"""

from __future__ import annotations

import functools

import numpy as np

from netsim.traffic.braking.curves import Curve, FloatArray, TabulatedCurve
from netsim.traffic.braking.motion import G_M_PER_S2

__all__ = ["resistance_curve", "w_davis", "w_seed001"]


def w_seed001(speed_kmh: FloatArray, *, car_mass_t: float) -> FloatArray:
    """Seed 001 eq. (10): specific running resistance w' + w'' in N/kN."""
    v = np.asarray(speed_kmh, dtype=np.float64)
    w_motor = 2.4 + 0.011 * v + 0.00035 * v**2
    w_cars = 0.7 + (3.0 + 0.108 * v + 0.0025 * v**2) / car_mass_t
    return np.asarray(w_motor + w_cars, dtype=np.float64)


def w_davis(
    speed_kmh: FloatArray,
    *,
    a_n: float,
    b_n_per_m_per_s: float,
    c_n_per_m_per_s2: float,
    mass_t: float,
) -> FloatArray:
    """Davis R = A + B·v + C·v² (N, v in m/s) of a train of ``mass_t`` as w in N/kN."""
    v = np.asarray(speed_kmh, dtype=np.float64) / 3.6
    r_n = a_n + b_n_per_m_per_s * v + c_n_per_m_per_s2 * v**2
    return np.asarray(1000.0 * r_n / (mass_t * 1000.0 * G_M_PER_S2), dtype=np.float64)


def resistance_curve(
    *,
    formula: str | None,
    car_mass_t: float | None,
    table: list[list[float]] | None,
    davis: tuple[float, float, float] | None = None,
    mass_t: float | None = None,
) -> Curve:
    """The resistance curve a case asks for: ``formula: seed001`` (with car mass), a table,
    or Davis coefficients ``(A_n, B_n_per_m_per_s, C_n_per_m_per_s2)`` with the train mass."""
    if table is not None:
        return TabulatedCurve.from_rows(table)
    if davis is not None:
        if mass_t is None:
            raise ValueError("Davis resistance needs the train mass")
        a, b, c = davis
        return functools.partial(
            w_davis, a_n=a, b_n_per_m_per_s=b, c_n_per_m_per_s2=c, mass_t=mass_t
        )
    if formula == "seed001":
        if car_mass_t is None:
            raise ValueError("formula seed001 needs car_mass_t")
        return functools.partial(w_seed001, car_mass_t=car_mass_t)
    raise ValueError(f"unknown resistance formula {formula!r}")
