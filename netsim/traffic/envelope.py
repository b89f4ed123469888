"""Static speed envelopes: the highest speed allowed at each chainage, braking curves included.

An envelope belongs to one (track, direction, train type): it combines the line's
speed limits (a limit holds from where the head enters it until the tail has left
it), the train's maximum speed, and braking curves computed backwards from every
lower limit with the train's planning deceleration b and the gradient:

    v(x)² = v(x')² + 2·b·s + 2·g/(1+γ)·(H(x') − H(x))

between a point x and a later point x' at distance s along the travel direction, H
the train's mean elevation. It is sampled as v² on a uniform chainage grid; every
node takes the lowest limit within one grid step of it, so reading the nearest node
never exceeds a limit. Built once (not per step); per step
the driver does one gather.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from netsim.traffic import driver_kernel
from netsim.traffic.forces import G_M_PER_S2
from netsim.traffic.line_profile import LineProfile, SpeedLimit

__all__ = ["EnvelopeSpec", "SpeedEnvelopes", "build_envelopes"]

FloatArray = NDArray[np.float64]
KMH = 1.0 / 3.6


@dataclass(frozen=True, slots=True)
class EnvelopeSpec:
    direction: float  # +1 up, −1 down
    length_m: float
    max_speed_m_per_s: float
    deceleration_m_per_s2: float
    rotating_mass_factor: float
    limits: Sequence[SpeedLimit] | None = None  # default: the profile's


@dataclass(frozen=True, slots=True)
class SpeedEnvelopes:
    """Per node (envelope-major flat arrays): the braking envelope v², the static limit,
    and the next *binding* lower limit ahead — where the envelope touches a lower limit —
    as a target (position, speed, train's mean elevation there; NaN position: none).
    The driver brakes to that target exactly, as to a stop point."""

    start_m: float
    step_m: float
    n_nodes: int
    permitted_v2: FloatArray
    limit_m_per_s: FloatArray
    next_position_m: FloatArray
    next_speed_m_per_s: FloatArray
    next_elevation_m: FloatArray
    aim_m_per_s: FloatArray  # limit − aim margin: the speed the driver aims at
    next_aim_v2: FloatArray  # (next lower limit − aim margin)², the target for braking
    #: rows driver_kernel.ENVELOPE_ROWS (the fields above named there are views of it)
    node_values: FloatArray

    @property
    def index_shift(self) -> float:
        """x/step + this = position of x on the node grid (+0.5: nearest node)."""
        return 0.5 - self.start_m / self.step_m

    def row_offset(self, envelope_index: NDArray[np.intp]) -> NDArray[np.intp]:
        """Row offsets for trains using envelopes ``envelope_index`` (for the driver)."""
        out: NDArray[np.intp] = np.asarray(envelope_index, dtype=np.intp) * self.n_nodes
        return out

    def node_index(self, row_offset: NDArray[np.intp], position_m: FloatArray) -> NDArray[np.intp]:
        """Nearest node of each train (nodes hold the lowest limit within one step, so
        the nearest node never exceeds a limit)."""
        out: NDArray[np.intp] = driver_kernel.envelope_nodes(
            np.asarray(position_m, dtype=np.float64),
            1.0 / self.step_m,
            self.index_shift,
            self.n_nodes,
            np.broadcast_to(np.asarray(row_offset, dtype=np.intp), np.shape(position_m)).copy(),
        )
        return out

    def lookup_v2(self, row_offset: NDArray[np.intp], position_m: FloatArray) -> FloatArray:
        out: FloatArray = self.permitted_v2[self.node_index(row_offset, position_m)]
        return out


def _static_limit_v(
    nodes: FloatArray, spec: EnvelopeSpec, limits: Sequence[SpeedLimit], step_m: float
) -> FloatArray:
    v = np.full_like(nodes, spec.max_speed_m_per_s)
    for lim in limits:
        lo, hi = lim.from_m, lim.to_m
        if spec.direction > 0:
            hi += spec.length_m
        else:
            lo -= spec.length_m
        inside = (nodes >= lo - step_m) & (nodes <= hi + step_m)
        v[inside] = np.minimum(v[inside], lim.speed_kmh * KMH)
    return v


def _one_envelope(
    profile: LineProfile, spec: EnvelopeSpec, nodes: FloatArray, step_m: float
) -> tuple[FloatArray, ...]:
    """(permitted v², static limit, next target position, speed, elevation) per node."""
    limits = profile.speed_limits if spec.limits is None else spec.limits
    # work in travel order: index 0 is where a train running this way starts
    order = np.argsort(spec.direction * nodes, kind="stable")
    x = nodes[order]
    v_lim = _static_limit_v(x, spec, limits, step_m)
    tail = x - spec.direction * spec.length_m
    mean_h = 0.5 * (profile.elevation_at(x) + profile.elevation_at(tail))
    travel = np.abs(x - x[0])
    phi = (
        2.0 * spec.deceleration_m_per_s2 * travel
        + 2.0 * G_M_PER_S2 / (spec.rotating_mass_factor) * mean_h
    )
    key = v_lim**2 + phi
    suffix_min = np.minimum.accumulate(key[::-1])[::-1]
    env = np.maximum(suffix_min - phi, 0.0)
    # binding lower limits: the envelope touches the limit where the limit drops
    drop = np.zeros(len(x), dtype=bool)
    drop[1:] = v_lim[1:] < v_lim[:-1]
    anchor = drop & (key <= suffix_min)
    n = len(x)
    idx = np.where(anchor, np.arange(n), n)
    # first anchor strictly ahead of each node
    after = np.append(np.minimum.accumulate(idx[::-1])[::-1], n)[1:]
    has = after < n
    safe = np.where(has, after, 0)
    tpos = np.where(has, x[safe], np.nan)
    rows = (env, v_lim, tpos, v_lim[safe], mean_h[safe])
    out = []
    for row in rows:
        back = np.empty_like(row)
        back[order] = row
        out.append(back)
    return tuple(out)


def build_envelopes(
    profile: LineProfile,
    specs: Sequence[EnvelopeSpec],
    *,
    step_m: float = 2.0,
    aim_margin_m_per_s: float = 0.2 / 3.6,
) -> SpeedEnvelopes:
    """Envelopes for ``specs`` on ``profile``; the driver aims ``aim_margin_m_per_s``
    below every limit (grade changes within a step and the effort lag would otherwise
    carry a train a few cm/s over)."""
    n_nodes = int(np.ceil((profile.end_m - profile.start_m) / step_m)) + 1
    nodes = profile.start_m + np.arange(n_nodes, dtype=np.float64) * step_m
    parts = [_one_envelope(profile, spec, nodes, step_m) for spec in specs]

    def cat(k: int) -> FloatArray:
        return np.concatenate([np.zeros(0), *(p[k] for p in parts)])

    rows = {
        "aim_m_per_s": np.maximum(cat(1) - aim_margin_m_per_s, 0.0),
        "next_position_m": cat(2),
        "next_aim_v2": np.maximum(cat(3) - aim_margin_m_per_s, 0.0) ** 2,
        "next_elevation_m": cat(4),
    }
    block = np.vstack([rows[name] for name in driver_kernel.ENVELOPE_ROWS])
    views = {name: block[i] for i, name in enumerate(driver_kernel.ENVELOPE_ROWS)}
    return SpeedEnvelopes(
        start_m=profile.start_m,
        step_m=step_m,
        n_nodes=n_nodes,
        permitted_v2=cat(0),
        limit_m_per_s=cat(1),
        next_speed_m_per_s=cat(3),
        node_values=block,
        **views,
    )
