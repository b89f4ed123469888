"""Small pure force laws and the grid lookup the whole step relies on.

Every function works on arrays (one value per train); the array rules are those of the
compiled step (``kernel``), so they give what the step uses.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import kernel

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
    """Davis running resistance R = A + B·v + C·v² (N, v ≥ 0 in m/s), per train."""
    v = np.asarray(speed_m_per_s, dtype=np.float64)
    res = np.empty_like(v) if out is None else out
    kernel.davis_all(res, v, a_n, b_n_per_m_per_s, c_n_per_m_per_s2)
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
    beyond the grid the last value holds. The grid is fine enough (see
    ``compile_fleet``) that the nearest node is as good as interpolating.
    """
    x = np.asarray(x, dtype=np.float64)
    tab = np.asarray(table, dtype=np.float64)
    out: FloatArray = kernel.grid_lookup_all(
        tab.reshape(-1, tab.shape[-1]), row_offset, n_points, 1.0 / step, x
    )
    return out.reshape(tab.shape[:-1] + x.shape)
