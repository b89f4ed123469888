"""Small pure force laws and the grid lookup the whole step relies on.

Every function works on arrays (one value per train) and allocates nothing when
``out`` is given.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CURVE_PERMILLE_METRES",
    "G_M_PER_S2",
    "curtius_kniffler_mu",
    "davis_resistance_n",
    "grid_lookup",
    "muller_mu",
]

FloatArray = NDArray[np.float64]

#: standard gravity, m/s²
G_M_PER_S2 = 9.80665
#: curve resistance as an equivalent gradient of 800/R ‰ (OSRD's rule), R in metres
CURVE_PERMILLE_METRES = 800.0


def muller_mu(speed_kmh: FloatArray, *, mu0: float, k_per_kmh: float) -> FloatArray:
    """Muller adhesion μ = μ0/(1 + K·v_kmh) (seed 000 eq. 3)."""
    return mu0 / (1.0 + k_per_kmh * speed_kmh)


def curtius_kniffler_mu(speed_kmh: FloatArray, *, scale: float = 1.0) -> FloatArray:
    """Curtius–Kniffler adhesion μ = scale·(7.5/(v_kmh + 44) + 0.161)."""
    return scale * (7.5 / (speed_kmh + 44.0) + 0.161)


def davis_resistance_n(
    speed_m_per_s: FloatArray,
    a_n: FloatArray,
    b_n_per_m_per_s: FloatArray,
    c_n_per_m_per_s2: FloatArray,
    out: FloatArray | None = None,
) -> FloatArray:
    """Davis running resistance R = A + B·v + C·v² (N, v ≥ 0 in m/s)."""
    res = np.multiply(c_n_per_m_per_s2, speed_m_per_s, out=out)
    res += b_n_per_m_per_s
    res *= speed_m_per_s
    res += a_n
    return res


def grid_lookup(
    table: FloatArray,
    row_offset: NDArray[np.intp],
    n_points: int,
    step: float,
    x: FloatArray,
) -> FloatArray:
    """Per-train tables sampled on a common uniform grid, read at the nearest node.

    ``table`` holds the rows ``row_offset[i] .. row_offset[i] + n_points - 1`` of train
    ``i`` along its last axis (1-D for one quantity; 2-D, quantity-major, for several:
    the result then has one contiguous row per quantity). Below 0 the first and
    beyond the grid the last value holds. One index computation and one gather; the
    grid is fine enough (see ``compile_fleet``) that the nearest node is as good as
    interpolating.
    """
    pos = np.minimum(np.maximum(x * (1.0 / step) + 0.5, 0.0), n_points - 1)
    idx = pos.astype(np.intp)
    idx += row_offset
    out: FloatArray = np.take(table, idx, axis=-1)
    return out
