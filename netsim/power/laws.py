"""Element laws and the active-set rules that pick each element's operating piece.

Every element (source or train) is a two-terminal branch with terminal voltage
``u = V+ - V-`` and current ``i`` flowing into it at ``+`` (consumer frame: a
substation delivering power has ``i < 0``). In a given *mode* the law is smooth:

    i(u) = a + b*u + p*lam(u)/u          (current law), or
    u    = u_fixed                        (voltage law: a regenerating train at its limit)

``lam`` is the low-voltage traction limitation of consuming trains, a piecewise-linear
table per train (:mod:`netsim.power.limitation`). The modes turn the
non-smooth device characteristics (diodes, current and power limits, converter
dead band, SOC limits, regeneration curtailment) into a complementarity problem
solved exactly by an active-set loop: solve the smooth system for the current
modes, re-select every element's piece from the solution, repeat.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, partial
from typing import Any

import numpy as np

from netsim.power import law_kernel as LK
from netsim.power import modes
from netsim.power import rules as R
from netsim.power.limitation import Limitation, widen
from netsim.power.modes import *  # noqa: F403 (the modes, re-exported: ``laws.S_BASE`` …)
from netsim.power.modes import T_AT_LIMIT, T_FREE
from netsim.power.tables import BoolArray, FloatArray, IntArray, f64, i64

__all__ = [
    "Laws",
    "SourceParams",
    "concat_laws",
    "law_current",
    "load_kernels",
    "source_law_arrays",
    "source_laws",
    "source_modes",
    "train_laws",
    "train_modes",
]
__all__ += modes.__all__


@dataclass
class Laws:
    """Per-element law coefficients for the current modes (see module docstring).

    ``lam_u``, ``lam_f``: ``(n, K)`` limitation tables (:mod:`netsim.power.limitation`),
    applied where ``p > 0`` (the one-point table ``[(0, 1)]`` is no limitation).
    """

    a: FloatArray
    b: FloatArray
    p: FloatArray
    lam_u: FloatArray
    lam_f: FloatArray
    fixed: BoolArray
    u_fixed: FloatArray

    def take(self, idx: IntArray) -> Laws:
        """The laws of the elements ``idx``."""
        return Laws(*(getattr(self, f)[idx] for f in _LAW_FIELDS))


_LAW_FIELDS = ("a", "b", "p", "lam_u", "lam_f", "fixed", "u_fixed")


def concat_laws(first: Laws, second: Laws) -> Laws:
    """The laws of ``first``'s elements, then ``second``'s (tables widened to one length)."""
    k = max(first.lam_u.shape[1], second.lam_u.shape[1])
    tu1, tf1 = widen(first.lam_u, first.lam_f, k)
    tu2, tf2 = widen(second.lam_u, second.lam_f, k)
    cat = np.concatenate
    return Laws(
        cat((first.a, second.a)),
        cat((first.b, second.b)),
        cat((first.p, second.p)),
        cat((tu1, tu2)),
        cat((tf1, tf2)),
        cat((first.fixed, second.fixed)),
        cat((first.u_fixed, second.u_fixed)),
    )


def law_current(laws: Laws, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Current, its derivative and the limitation factor lam at ``u`` (free elements;
    ``law_kernel.law_current``)."""
    i, di, lam = LK.law_current(
        f64(laws.a), f64(laws.b), f64(laws.p), f64(laws.lam_u), f64(laws.lam_f), f64(u)
    )
    return i, di, lam


@dataclass
class SourceParams:
    """Electrical parameters of all sources (substations first, then storage)."""

    e_v: FloatArray  # substation no-load voltage; storage OCV; converter: charge_above_v
    r_ohm: FloatArray
    converter: BoolArray
    v_dis: FloatArray  # converter: discharge_below_v
    i_out: FloatArray
    i_in: FloatArray
    p_out: FloatArray
    p_in: FloatArray
    allow_in: BoolArray  # may absorb (reversible substation, storage below soc_max)
    allow_out: BoolArray  # may deliver (storage above soc_min)
    #: the mode a cold solve starts from (None: S_BASE); a dead-band substation starts
    #: rectifying (S_REG_OUT), so that an island without load sits at its no-load voltage
    start_mode: IntArray | None = None
    simple: bool = field(init=False)  # no limits/converters, all may deliver (fast mode check)

    def take(self, idx: IntArray) -> SourceParams:
        """The parameters of the sources ``idx``."""
        start = None if self.start_mode is None else self.start_mode[idx]
        return SourceParams(**{f: getattr(self, f)[idx] for f in _SP_ARRAYS}, start_mode=start)

    @cached_property
    def arrays(self) -> tuple[Any, ...]:
        """The parameters as the compiled rules read them (``rules``: ``src``), contiguous:
        e_v, r_ohm, allow_in, allow_out, converter, v_dis, i_in, i_out, p_in, p_out."""
        f, b = f64, partial(np.ascontiguousarray, dtype=np.bool_)
        return (f(self.e_v), f(self.r_ohm), b(self.allow_in), b(self.allow_out),
                b(self.converter), f(self.v_dis), f(self.i_in), f(self.i_out), f(self.p_in),
                f(self.p_out))  # fmt: skip

    def with_e_v(self, e_v: FloatArray) -> SourceParams:
        """These sources at the voltages ``e_v`` (a storage unit's OCV moves with its SOC),
        every other array shared; ``simple`` (which ``e_v`` does not enter) and the compiled
        rules' ``arrays`` carried over."""
        new = object.__new__(SourceParams)  # ``copy.copy``, without its protocol's cost
        new.__dict__.update(self.__dict__)
        new.e_v = e_v
        if "arrays" in self.__dict__:
            new.__dict__["arrays"] = (f64(e_v), *self.arrays[1:])
        return new

    def initial_modes(self) -> IntArray:
        """A fresh copy of the cold-start modes."""
        if self.start_mode is None:
            return np.zeros(self.e_v.size, np.int64)
        return self.start_mode.copy()

    def __post_init__(self) -> None:
        limits = (self.i_out, self.i_in[self.allow_in], self.p_out, self.p_in[self.allow_in])
        self.simple = (
            not self.converter.any()
            and bool(self.allow_out.all())
            and all(bool(np.isinf(a).all()) for a in limits)
        )


_SP_ARRAYS = (
    "e_v",
    "r_ohm",
    "converter",
    "v_dis",
    "i_out",
    "i_in",
    "p_out",
    "p_in",
    "allow_in",
    "allow_out",
)


def source_law_arrays(
    sp: SourceParams, mode: IntArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The coefficients ``a``, ``b``, ``p`` of every source's law in ``mode``
    (``law_kernel.source_laws``), without the rest of a ``Laws``."""
    a, b, p = LK.source_laws(i64(mode), sp.arrays)
    return a, b, p


def source_laws(sp: SourceParams, mode: IntArray) -> Laws:
    """Law coefficients of every source in ``mode`` (``law_kernel.source_laws``)."""
    n = mode.size
    a, b, p = source_law_arrays(sp, mode)
    z = np.zeros(n)
    return Laws(a, b, p, np.zeros((n, 1)), np.ones((n, 1)), np.zeros(n, bool), z)


def source_modes(sp: SourceParams, mode: IntArray, u: FloatArray, i: FloatArray) -> IntArray:
    """Re-select source modes at the solution ``u``, ``i``; keep a mode that is right within
    tolerance (``rules.source_modes``)."""
    _, out = R.source_modes(i64(mode), f64(u), f64(i), sp.arrays, sp.simple)
    return out  # type: ignore[no-any-return]


def train_laws(
    power_w: FloatArray, mode: IntArray, *, max_voltage_v: FloatArray, limitation: Limitation
) -> Laws:
    """Law coefficients of trains: constant power, limited at low voltage, capped at max voltage."""
    n = power_w.size
    p = np.where(mode == T_FREE, power_w, 0.0)
    z = np.zeros(n)
    return Laws(
        z, z, p, limitation.voltage_v, limitation.fraction, mode == T_AT_LIMIT, max_voltage_v
    )


def train_modes(
    power_w: FloatArray, mode: IntArray, u: FloatArray, i: FloatArray, max_voltage_v: FloatArray
) -> IntArray:
    """Complementarity of regeneration curtailment: 0 <= P_curt <= |P| perp (Umax - u) >= 0
    (``rules.train_modes``)."""
    out = R.train_modes(
        i64(mode), f64(power_w), f64(u), f64(i),
        f64(max_voltage_v) if np.ndim(max_voltage_v) else np.full(mode.size, max_voltage_v),
    )  # fmt: skip
    return out  # type: ignore[no-any-return]


def load_kernels() -> None:
    """Load the kernels the general path calls from here, with the types it calls them with
    (``netsim.engine.warm``): one diode substation at its no-load voltage, one idle train."""
    one, zero, yes = np.ones(1), np.zeros(1), np.ones(1, bool)
    inf = np.full(1, np.inf)
    sp = SourceParams(e_v=one, r_ohm=one, converter=~yes, v_dis=zero, i_out=inf, i_in=inf,
                      p_out=inf, p_in=inf, allow_in=~yes, allow_out=yes)  # fmt: skip
    mode = np.zeros(1, np.int64)
    law_current(source_laws(sp, mode), one)
    source_modes(sp, mode, one, zero)
    train_modes(zero, mode, one, zero, one)
