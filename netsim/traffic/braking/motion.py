"""The train's equation of motion in the specific (per-weight) form of seed 001.

    m(1+γ)·dv/dt = −B(v) − W(v) − m·g·i          (SI)
    dv/dt = −ξ·(b + w + i)   [km/h per h]      with ξ = 127/(1+γ)   (eqs. 3–5, 9)

b = 1000·φ·ϑ, w and i are specific forces in N/kN (i in ‰ equals N/kN of gradient
force). 127 is 12.96·g rounded: 1 N/kN accelerates a train without rotating masses by
g/1000 m/s² = 9.81e-3 · 12960 (km/h)/h = 127.1 (km/h)/h. The interval method uses the
paper's ξ = 127/(1+γ) unless a case gives ``xi``; the simulation works in SI with
g = 9.81 m/s² (i.e. ξ = 127.14/(1+γ)) unless the case gives ``xi``.
"""

from __future__ import annotations

__all__ = [
    "G_M_PER_S2",
    "KMH_PER_H_PER_M_PER_S2",
    "XI_NUMERATOR",
    "mean_deceleration_m_per_s2",
    "simulation_kappa",
    "xi_interval",
]

G_M_PER_S2 = 9.81
#: 1 m/s² expressed in (km/h) per hour
KMH_PER_H_PER_M_PER_S2 = 3.6 * 3600.0
#: the paper's rounded numerator of ξ = 127/(1+γ)
XI_NUMERATOR = 127.0


def xi_interval(rotating_mass_factor: float, xi: float | None = None) -> float:
    """ξ for the interval method: the case's ``xi`` or 127/(1+γ), in (km/h)/h per N/kN."""
    return xi if xi is not None else XI_NUMERATOR / rotating_mass_factor


def simulation_kappa(rotating_mass_factor: float, xi: float | None = None) -> float:
    """Deceleration per unit specific force for the simulation, m/s² per N/kN.

    g/(1000·(1+γ)) from Newton's law in SI, or ξ converted from (km/h)/h if the case
    pins ``xi`` (so both methods then use exactly the same constant).
    """
    if xi is not None:
        return xi / KMH_PER_H_PER_M_PER_S2
    return G_M_PER_S2 / (1000.0 * rotating_mass_factor)


def mean_deceleration_m_per_s2(
    *,
    initial_speed_kmh: float,
    final_speed_kmh: float,
    actual_distance_m: float,
    gradient_permille: float,
    rotating_mass_factor: float,
) -> float:
    """Seed 001 eq. (13): a = v_b²/(2S) − g·i/(1+γ), i as a fraction (‰/1000).

    S is the actual braking distance (brakes acting), v_b in m/s. With i < 0 (downhill)
    the gravity term is added: a is the deceleration the brakes and the running
    resistance produce, i.e. what they would give on the level. For a final speed
    above zero the kinetic term is (v_b² − v_e²)/(2S). If the brakes never act (the train
    already reached the final speed while they were being prepared, S = 0) it is 0.
    """
    if actual_distance_m <= 0.0:
        return 0.0
    vb = initial_speed_kmh / 3.6
    ve = final_speed_kmh / 3.6
    grade = gradient_permille / 1000.0
    return (vb**2 - ve**2) / (2.0 * actual_distance_m) - G_M_PER_S2 * grade / rotating_mass_factor
