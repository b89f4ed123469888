"""Results of a braking calculation: the per-interval table and the totals."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from netsim.traffic.braking.curves import FloatArray

__all__ = ["BrakingResult", "IntervalTable"]


@dataclass(frozen=True, slots=True)
class IntervalTable:
    """One row per speed interval, highest speed first (columns are numpy arrays)."""

    from_kmh: FloatArray
    to_kmh: FloatArray
    friction: FloatArray
    resistance_n_per_kn: FloatArray
    distance_m: FloatArray
    time_s: FloatArray

    def rows(self) -> list[dict[str, float]]:
        return [
            {
                "from_kmh": float(self.from_kmh[k]),
                "to_kmh": float(self.to_kmh[k]),
                "friction": float(self.friction[k]),
                "resistance_n_per_kn": float(self.resistance_n_per_kn[k]),
                "distance_m": float(self.distance_m[k]),
                "time_s": float(self.time_s[k]),
            }
            for k in range(len(self.from_kmh))
        ]


@dataclass(frozen=True, slots=True)
class BrakingResult:
    """Distances in m, times in s; ``actual`` = brakes acting, ``total`` = + preparation."""

    method: str
    rotating_mass_factor: float
    xi: float
    initial_speed_kmh: float
    final_speed_kmh: float
    intervals: IntervalTable
    preparation_distance_m: float
    preparation_time_s: float
    actual_distance_m: float
    total_distance_m: float
    total_time_s: float
    mean_deceleration_m_per_s2: float
    brake_energy_mj: float

    def to_json(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "rotating_mass_factor": self.rotating_mass_factor,
            "xi": self.xi,
            "initial_speed_kmh": self.initial_speed_kmh,
            "final_speed_kmh": self.final_speed_kmh,
            "intervals": self.intervals.rows(),
            "preparation_distance_m": self.preparation_distance_m,
            "preparation_time_s": self.preparation_time_s,
            "actual_distance_m": self.actual_distance_m,
            "total_distance_m": self.total_distance_m,
            "total_time_s": self.total_time_s,
            "mean_deceleration_m_per_s2": self.mean_deceleration_m_per_s2,
            "brake_energy_mj": self.brake_energy_mj,
        }
