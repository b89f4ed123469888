"""Brake-block friction coefficient φ_kh(v).

Seed 001 uses the empirical expression φ_kh = 0.36·(v + 150)/(2v + 150) with v in
km/h (eq. 8): 0.36 at standstill, 0.237 at 160 km/h. A case may give a table instead.
"""

from __future__ import annotations

import numpy as np

from netsim.traffic.braking.curves import Curve, FloatArray, TabulatedCurve

__all__ = ["friction_curve", "phi_seed001"]


def phi_seed001(speed_kmh: FloatArray) -> FloatArray:
    """Seed 001 friction coefficient φ_kh = 0.36 (v+150)/(2v+150), v in km/h."""
    v = np.asarray(speed_kmh, dtype=np.float64)
    return 0.36 * (v + 150.0) / (2.0 * v + 150.0)


def friction_curve(*, formula: str | None, table: list[list[float]] | None) -> Curve:
    """The friction curve a case asks for: ``formula: seed001`` or a ``table``."""
    if table is not None:
        return TabulatedCurve.from_rows(table)
    if formula == "seed001":
        return phi_seed001
    raise ValueError(f"unknown friction formula {formula!r}")
