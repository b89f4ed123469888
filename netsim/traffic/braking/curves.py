"""Speed-dependent coefficient curves: the seed 001 formulas and tabulated values.

A curve maps speeds in km/h (numpy array) to a coefficient (numpy array): the
friction coefficient φ_kh or the specific running resistance w_os in N/kN. Tables
are interpolated linearly between their points; beyond the end points the end value
is held (the case loader checks that a table covers the speeds the case needs).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["Curve", "FloatArray", "TabulatedCurve"]

FloatArray = npt.NDArray[np.float64]
Curve = Callable[[FloatArray], FloatArray]


@dataclass(frozen=True, slots=True)
class TabulatedCurve:
    """Piecewise-linear curve through ``(speed_kmh, value)`` points, speeds increasing."""

    speeds_kmh: FloatArray
    values: FloatArray

    @classmethod
    def from_rows(cls, rows: Sequence[Sequence[float]]) -> TabulatedCurve:
        table = np.asarray(rows, dtype=np.float64)
        if table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 2:
            raise ValueError("a curve table needs at least two [speed_kmh, value] rows")
        if np.any(np.diff(table[:, 0]) <= 0):
            raise ValueError("table speeds must increase strictly")
        return cls(table[:, 0].copy(), table[:, 1].copy())

    def __call__(self, speed_kmh: FloatArray) -> FloatArray:
        return np.interp(np.asarray(speed_kmh, dtype=np.float64), self.speeds_kmh, self.values)
