"""Low-voltage traction limitation: the share of its requested power a consuming train may
draw at a pantograph voltage, as a piecewise-linear table per train.

Each train has a table of voltages ``u_0 <= u_1 <= ... <= u_{K-1}`` and power fractions
``f_0 .. f_{K-1}``: ``lam(u)`` interpolates linearly between the points and holds the end
values outside them (``f_0`` below ``u_0``, ``f_{K-1}`` above ``u_{K-1}``). The consuming
train's law is ``i = P*lam(u)/u``. The default rule of the snapshot format (EN 50388
principle) is the two-point ramp ``[(U0, 0), (U1, 1)]``; no limitation is the one-point
table ``[(0, 1)]``. Tables of different lengths are padded by repeating their last point
(a zero-width segment, never selected), so all trains share one ``(n, K)`` array.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from netsim.power.tables import FloatArray, IntArray, f64

__all__ = ["Limitation", "evaluate", "pad", "widen"]


@dataclass(frozen=True)
class Limitation:
    """Per-train limitation tables: ``voltage_v`` and ``fraction``, both ``(n, K)``."""

    voltage_v: FloatArray
    fraction: FloatArray

    def __post_init__(self) -> None:
        u, f = self.voltage_v, self.fraction
        if u.ndim != 2 or u.shape != f.shape or u.shape[1] < 1:
            raise ValueError(f"limitation tables must be (n, K>=1) arrays: {u.shape}, {f.shape}")
        if bool(np.any(np.diff(u, axis=1) < 0.0)):
            raise ValueError("limitation voltages must not decrease along a table")
        if not bool(np.all(np.isfinite(u)) and np.all(np.isfinite(f))):
            raise ValueError("limitation tables must be finite")

    @property
    def size(self) -> int:
        return int(self.voltage_v.shape[0])

    @staticmethod
    def none(n: int) -> Limitation:
        """No limitation: constant power at every voltage."""
        return Limitation(np.zeros((n, 1)), np.ones((n, 1)))

    @staticmethod
    def ramp(
        n: int, zero_power_voltage_v: float | FloatArray, min_voltage_v: float | FloatArray
    ) -> Limitation:
        """The linear ramp: no power at and below ``zero_power_voltage_v``, full power at
        and above ``min_voltage_v`` (``min = zero = 0``: no limitation)."""
        u0 = np.broadcast_to(np.asarray(zero_power_voltage_v, np.float64), (n,))
        u1 = np.broadcast_to(np.asarray(min_voltage_v, np.float64), (n,))
        off = u1 <= 0.0
        if bool(np.any(~off & (u0 >= u1))):
            # a step (u0 == u1) has no solution where the line settles on the step
            raise ValueError("zero_power_voltage_v must be below min_voltage_v")
        u = np.stack((np.where(off, 0.0, u0), np.where(off, 0.0, u1)), axis=1)
        f = np.stack((np.where(off, 1.0, 0.0), np.ones(n)), axis=1)
        return Limitation(u, f)

    @staticmethod
    def from_tables(tables: Sequence[tuple[Sequence[float], Sequence[float]]]) -> Limitation:
        """One ``(voltages, fractions)`` table per train, padded to a common length."""
        k = max((len(v) for v, _ in tables), default=1)
        return Limitation(*pad([np.asarray(v, np.float64) for v, _ in tables],
                               [np.asarray(f, np.float64) for _, f in tables], k))  # fmt: skip

    def take(self, idx: IntArray) -> Limitation:
        return Limitation(self.voltage_v[idx], self.fraction[idx])

    def at(self, u: FloatArray) -> FloatArray:
        """``lam(u)`` per train."""
        return evaluate(self.voltage_v, self.fraction, u)[0]


def pad(
    voltages: Sequence[FloatArray], fractions: Sequence[FloatArray], k: int
) -> tuple[FloatArray, FloatArray]:
    """Stack tables into ``(n, k)`` arrays, repeating each table's last point."""
    n = len(voltages)
    u, f = np.empty((n, k)), np.empty((n, k))
    for r, (v, fr) in enumerate(zip(voltages, fractions, strict=True)):
        m = v.size
        u[r, :m], f[r, :m] = v, fr
        u[r, m:], f[r, m:] = v[-1], fr[-1]
    return u, f


def widen(u: FloatArray, f: FloatArray, k: int) -> tuple[FloatArray, FloatArray]:
    """Tables ``(n, K <= k)`` padded to ``k`` columns (last point repeated)."""
    if u.shape[1] == k:
        return u, f
    extra = k - u.shape[1]
    return (
        np.concatenate((u, np.repeat(u[:, -1:], extra, axis=1)), axis=1),
        np.concatenate((f, np.repeat(f[:, -1:], extra, axis=1)), axis=1),
    )


def evaluate(u_tab: FloatArray, f_tab: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``lam(u)`` and ``dlam/du`` row by row (``law_kernel.tables``): at a breakpoint the
    slope of the segment above it; outside the table the end fractions, slope 0."""
    from netsim.power import law_kernel  # (numba: loaded when a table is first evaluated)

    lam, dlam = law_kernel.tables(f64(u_tab), f64(f_tab), f64(u))
    return lam, dlam
