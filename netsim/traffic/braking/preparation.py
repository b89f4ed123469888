"""Brake preparation time t_h and preparation distance S_i (seed 001, eqs. 7–8).

During t_h the brakes are not yet acting (the paper's simplification: nothing, then
the whole train's brakes at once). The empirical times follow the classic
Soviet/Russian traction-calculation rules (the source of seed 001's method):

=====================  ==================  =========================================
brake_type             t_h (s)             note
=====================  ==================  =========================================
electropneumatic       2 − 3 i / b_t       passenger trains, seed 001 eq. (8)
pneumatic              4 − 5 i / b_t       passenger trains, automatic air brake
freight_pneumatic      7 − 10 i / b_t      up to 200 axles
                       10 − 15 i / b_t     201–300 axles
                       12 − 18 i / b_t     more than 300 axles (length dependent)
=====================  ==================  =========================================

i is the gradient in ‰ (negative downhill, so t_h grows on descents), b_t = 1000·φ_kh·ϑ_h
the specific braking force in N/kN with φ_kh taken at the initial speed v_b. With
auto-stop braking 12 s are added (seed 001). ``S_i = v_b·t_h`` with v_b converted
exactly (v_b/3.6; the paper rounds the factor to 0.278).
"""

from __future__ import annotations

__all__ = [
    "AUTO_STOP_EXTRA_S",
    "preparation_coefficients",
    "preparation_distance_m",
    "preparation_time_s",
]

AUTO_STOP_EXTRA_S = 12.0

_PASSENGER: dict[str, tuple[float, float]] = {
    "electropneumatic": (2.0, 3.0),
    "pneumatic": (4.0, 5.0),
}


def preparation_coefficients(brake_type: str, *, axles: int | None = None) -> tuple[float, float]:
    """``(a, c)`` of ``t_h = a − c·i/b_t`` for a brake type (freight: by number of axles)."""
    if brake_type in _PASSENGER:
        return _PASSENGER[brake_type]
    if brake_type == "freight_pneumatic":
        if axles is None:
            raise ValueError("freight_pneumatic brakes need the number of axles")
        if axles <= 200:
            return (7.0, 10.0)
        if axles <= 300:
            return (10.0, 15.0)
        return (12.0, 18.0)
    raise ValueError(f"unknown brake type {brake_type!r}")


def preparation_time_s(
    brake_type: str,
    *,
    gradient_permille: float,
    specific_brake_force_n_per_kn: float,
    axles: int | None = None,
    auto_stop: bool = False,
) -> float:
    """Empirical brake preparation time t_h in s (+12 s with auto-stop braking)."""
    a, c = preparation_coefficients(brake_type, axles=axles)
    if specific_brake_force_n_per_kn <= 0.0:
        raise ValueError("the specific braking force b_t must be positive")
    t_h = a - c * gradient_permille / specific_brake_force_n_per_kn
    if t_h < 0.0:
        raise ValueError(f"the preparation-time formula gives a negative time ({t_h:.2f} s)")
    return t_h + (AUTO_STOP_EXTRA_S if auto_stop else 0.0)


def preparation_distance_m(speed_kmh: float, time_s: float) -> float:
    """S_i = v_b·t_h (eq. 7), the train assumed to keep its initial speed."""
    return speed_kmh / 3.6 * time_s
