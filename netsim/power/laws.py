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

import numpy as np

from netsim.power.limitation import Limitation, evaluate, widen
from netsim.power.tables import BoolArray, FloatArray, IntArray

__all__ = [
    "Laws",
    "SourceParams",
    "concat_laws",
    "law_current",
    "source_laws",
    "source_modes",
    "train_laws",
    "train_modes",
]

# source modes
S_BASE = 0  # substation conducting; storage: Thevenin (passive) or charge regulation (converter)
S_OFF = 1  # diode blocking, converter idle, SOC limit reached
S_I_OUT = 2  # delivering at its current limit
S_I_IN = 3  # absorbing at its current limit
S_P_OUT = 4  # delivering at its power limit
S_P_IN = 5  # absorbing at its power limit
S_REG_OUT = 6  # converter discharge regulation (source of discharge_below_v)
#: the limit pieces (current and power limits, both directions)
LIMIT_MODES = (S_I_OUT, S_I_IN, S_P_OUT, S_P_IN)
SOURCE_MODE_NAMES = (
    "conducting",
    "off",
    "current_limit",
    "current_limit_in",
    "power_limit",
    "power_limit_in",
    "discharging",
)

# train modes
T_FREE = 0  # constant power (with low-voltage limitation when consuming)
T_AT_LIMIT = 1  # regenerating at max voltage: the surplus is burned on board
T_OFF = 2  # all regeneration burned: the line is above max voltage without this train
T_UNFED = 3  # in a section without a source

#: relative tolerance of the mode switches (hysteresis against chattering)
MODE_TOL = 1e-10
#: source mode switches ignore currents below this fraction of the short-circuit current E/R
SOURCE_TOL = 1e-9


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
    """Current, its derivative and the limitation factor lam at ``u`` (free elements)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _law_current(laws, u)


def _law_current(laws: Laws, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    lam_t, dlam_t = evaluate(laws.lam_u, laws.lam_f, u)
    consuming = laws.p > 0.0
    lam = np.where(consuming, lam_t, 1.0)
    dlam = np.where(consuming, dlam_t, 0.0)
    i = laws.a + laws.b * u + laws.p * lam / u
    di = laws.b + laws.p * (dlam / u - lam / (u * u))
    return i, di, lam


class LawEval:
    """``law_current`` with the mode-independent parts precomputed (Newton inner loop)."""

    def __init__(self, laws: Laws) -> None:
        consuming = laws.p > 0.0
        trivial = np.all(laws.lam_f == 1.0, axis=1)  # lam = 1 at every voltage
        self.ramp = consuming & ~trivial
        self.any_ramp = bool(self.ramp.any())
        # at and above its last breakpoint a table holds its last fraction; where that is 1
        # the law is plain constant power there (the common case: skip the table)
        full_top = laws.lam_f[:, -1] == 1.0
        self.top = np.where(self.ramp, np.where(full_top, laws.lam_u[:, -1], np.inf), -np.inf)
        self.affine = bool(np.any(laws.a != 0.0) or np.any(laws.b != 0.0))
        self.laws = laws

    def __call__(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        lw = self.laws
        pu = lw.p / u
        if self.any_ramp and bool((u < self.top).any()):
            lam_t, dlam_t = evaluate(lw.lam_u, lw.lam_f, u)
            lam = np.where(self.ramp, lam_t, 1.0)
            dlam = np.where(self.ramp, dlam_t, 0.0)
            i = pu * lam
            di = pu * (dlam - lam / u)
        else:
            i = pu
            di = -pu / u
        if self.affine:
            i = i + lw.a + lw.b * u
            di = di + lw.b
        return i, di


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


def source_laws(sp: SourceParams, mode: IntArray) -> Laws:
    """Law coefficients of every source in ``mode``."""
    n = mode.size
    a, b, p = np.zeros(n), np.zeros(n), np.zeros(n)
    base = mode == S_BASE
    a[base] = -sp.e_v[base] / sp.r_ohm[base]
    reg = mode == S_REG_OUT
    a[reg] = -sp.v_dis[reg] / sp.r_ohm[reg]
    b[base | reg] = 1.0 / sp.r_ohm[base | reg]
    a[mode == S_I_OUT] = -sp.i_out[mode == S_I_OUT]
    a[mode == S_I_IN] = sp.i_in[mode == S_I_IN]
    p[mode == S_P_OUT] = -sp.p_out[mode == S_P_OUT]
    p[mode == S_P_IN] = sp.p_in[mode == S_P_IN]
    z = np.zeros(n)
    return Laws(a, b, p, np.zeros((n, 1)), np.ones((n, 1)), np.zeros(n, bool), z)


def _piece(sp: SourceParams, u: FloatArray) -> IntArray:
    """The mode each source's characteristic is on at terminal voltage ``u``."""
    reg = (u - sp.e_v) / sp.r_ohm
    mode = np.full(u.size, S_BASE, np.int64)
    conv = sp.converter
    low = conv & (u < sp.v_dis)
    reg = np.where(conv & ~low & (reg < 0.0), 0.0, reg)
    reg = np.where(low, (u - sp.v_dis) / sp.r_ohm, reg)
    mode[low] = S_REG_OUT
    mode[conv & ~low & (reg == 0.0)] = S_OFF
    uabs = np.maximum(np.abs(u), 1e-300)
    i_cap_in, p_cap_in = sp.i_in, sp.p_in / uabs
    i_cap_out, p_cap_out = sp.i_out, sp.p_out / uabs
    absorbing, delivering = reg > 0.0, reg < 0.0
    over_in = absorbing & (reg > np.minimum(i_cap_in, p_cap_in))
    mode[over_in] = np.where(i_cap_in <= p_cap_in, S_I_IN, S_P_IN)[over_in]
    over_out = delivering & (-reg > np.minimum(i_cap_out, p_cap_out))
    mode[over_out] = np.where(i_cap_out <= p_cap_out, S_I_OUT, S_P_OUT)[over_out]
    mode[absorbing & ~sp.allow_in] = S_OFF
    mode[delivering & ~sp.allow_out] = S_OFF
    return mode


#: converter pieces in the order of increasing terminal voltage (consumer-frame current)
_CONV_RANK = np.array([3, 2, 0, 4, 0, 4, 1])  # indexed by mode
_CONV_BY_RANK = np.array([-1, S_REG_OUT, S_OFF, S_BASE, -1])


def _step_converters(sp: SourceParams, mode: IntArray, new: IntArray) -> IntArray:
    """Move converters one piece at a time along their characteristic (no jumping over the
    piece the solution lies on, which makes the active set cycle)."""
    new = _step_sources(sp, mode, new)
    change = sp.converter & (new != mode)
    if not change.any():
        return new
    r0, r1 = _CONV_RANK[mode], _CONV_RANK[new]
    nxt = r0 + np.sign(r1 - r0)
    stepped = np.where((nxt == r1) | (_CONV_BY_RANK[nxt] < 0), new, _CONV_BY_RANK[nxt])
    return np.where(change, stepped, new)


def _step_sources(sp: SourceParams, mode: IntArray, new: IntArray) -> IntArray:
    """A source's characteristic is monotone, with its conducting piece between the delivery
    limits (low voltage) and the absorbing limits or blocking (high voltage). A change from
    one side to the other (or to or from blocking) passes through the conducting piece: the
    solution may lie on it, and jumping over it makes the active set cycle."""
    out_lim = (mode == S_I_OUT) | (mode == S_P_OUT)
    in_lim = (mode == S_I_IN) | (mode == S_P_IN)
    new_out = (new == S_I_OUT) | (new == S_P_OUT)
    new_in = (new == S_I_IN) | (new == S_P_IN)
    same_side = (out_lim & new_out) | (in_lim & new_in)
    jump = ~sp.converter & (mode != S_BASE) & (new != S_BASE) & (new != mode) & ~same_side
    return np.where(jump, S_BASE, new) if jump.any() else new


def source_modes(sp: SourceParams, mode: IntArray, u: FloatArray, i: FloatArray) -> IntArray:
    """Re-select source modes at the solution ``u``; keep a mode that is right within tolerance."""
    if sp.simple:
        # no limits, no converters: conducting diodes must not carry reverse current, blocked
        # ones must see at least their no-load voltage
        tol = SOURCE_TOL * sp.e_v
        off = mode == S_OFF
        bad_on = ~off & (i * sp.r_ohm > tol) & ~sp.allow_in
        bad_off = off & (u < sp.e_v - tol)
        if not bool((bad_on | bad_off).any()) and bool(((mode == S_BASE) | off).all()):
            return mode
    new = _piece(sp, u)
    change = new != mode
    if change.any():
        i_new, _, _ = law_current(source_laws(sp, new), u)
        # currents are resolved to ~1e-13 of the short-circuit current E/R (Newton tolerance)
        scale = np.maximum(np.abs(i) * MODE_TOL, np.abs(sp.e_v / sp.r_ohm) * SOURCE_TOL)
        change &= np.abs(i_new - i) > scale
    return _step_converters(sp, mode, np.where(change, new, mode))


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
    """Complementarity of regeneration curtailment: 0 <= P_curt <= |P| perp (Umax - u) >= 0."""
    if not mode.any() and not bool((u > max_voltage_v * (1.0 + MODE_TOL)).any()):
        return mode
    new = mode.copy()
    regen = power_w < 0.0
    tol_v = MODE_TOL * max_voltage_v
    tol_i = MODE_TOL * np.abs(power_w) / max_voltage_v + 1e-12
    new[(mode == T_FREE) & regen & (u > max_voltage_v + tol_v)] = T_AT_LIMIT
    accepted = -u * i
    at = mode == T_AT_LIMIT
    new[at & (accepted > -power_w * (1.0 + MODE_TOL) + 1e-9)] = T_FREE
    new[at & (i > tol_i)] = T_OFF
    new[(mode == T_OFF) & regen & (u < max_voltage_v - tol_v)] = T_AT_LIMIT
    new[~regen & (mode != T_UNFED)] = T_FREE
    return new
