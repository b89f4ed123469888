"""The line as SUMO will see it, computed without SUMO: edges, elevations and stops.

Everything here is pure Python on the scenario model, so a cached network can be
described again without running netconvert.

* Every track runs from chainage 0 to ``line.length_m``. Its edge chain is split at
  every speed-limit change that applies to the track, at every signal and at every
  crossover end. Gradient breaks are not splits: they become shape points carrying the
  elevation (node and shape ``z``), so stops never sit on renamed lanes.
* An edge of a track running up starts at its lower chainage, one running down at its
  higher one; a ``both`` track gets one edge per direction over the same geometry.
  Lane position ``p`` on an edge is chainage ``from_m + direction·p`` (edge ``length``
  is forced to the chainage difference).
* A stop (``<trainStop>``) lies on the edge whose end is at or beyond the platform's
  stop point in the running direction: ``endPos`` is the stop point, ``startPos`` the
  platform length behind it, cut back to the edge start when a split falls inside the
  platform (SUMO accepts a train longer than its stop).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from netsim.scenario.line import DEFAULT_PLATFORM_LENGTH_M, Line

__all__ = [
    "CROSSOVER_LENGTH_M",
    "EdgeSpan",
    "StopPlace",
    "directions_of",
    "edge_spans",
    "elevation_m",
    "stop_places",
    "track_breaks_m",
]

#: a crossover joins its tracks over this much chainage, starting at its own chainage
CROSSOVER_LENGTH_M = 50.0
#: chainages closer than this are one break point
_MERGE_M = 1e-3
_DIRECTIONS = {"up": (1,), "down": (-1,), "both": (1, -1)}


@dataclass(frozen=True, slots=True)
class EdgeSpan:
    """One SUMO edge of a track: chainage at lane position 0 and at the lane's end."""

    id: str
    track: int
    direction: int  # +1 up (chainage increasing), −1 down
    from_m: float
    to_m: float
    speed_m_per_s: float

    @property
    def length_m(self) -> float:
        return abs(self.to_m - self.from_m)


@dataclass(frozen=True, slots=True)
class StopPlace:
    """One ``<trainStop>``: a platform of a station on one track, for one direction."""

    id: str
    station: str
    track: int
    direction: int
    chainage_m: float  # the stop point: where the head of a stopped train is
    edge: str
    start_pos_m: float  # lane positions on ``edge``
    end_pos_m: float


def directions_of(line: Line, track: int) -> tuple[int, ...]:
    return _DIRECTIONS[line.tracks[track].direction]


def elevation_m(line: Line, chainage_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Elevation above chainage 0, m: the integral of the gradients (unlisted: level)."""
    x = np.asarray(chainage_m, dtype=np.float64)
    out = np.zeros_like(x)
    for g in line.gradients:
        out += np.clip(x - g.from_m, 0.0, g.to_m - g.from_m) * (g.gradient_permille / 1000.0)
    return out


def _merge(points: Iterable[float], lo: float, hi: float) -> list[float]:
    out: list[float] = []
    for x in sorted(min(max(p, lo), hi) for p in points):
        if not out or x - out[-1] > _MERGE_M:
            out.append(x)
    if hi - out[-1] <= _MERGE_M:
        out[-1] = hi
    return out


def _signals_m(line: Line, track_id: str) -> list[float]:
    sig = line.signals
    if sig.block_length_m is not None:
        n = int(np.ceil(line.length_m / sig.block_length_m))
        return [k * sig.block_length_m for k in range(1, n)]
    return list((sig.positions_m or {}).get(track_id, []))


def crossover_ends(line: Line) -> list[tuple[str, int, float, int, float]]:
    """(id, from track, chainage, to track, chainage) of every crossover."""
    index = {t.id: k for k, t in enumerate(line.tracks)}
    out = []
    for x in line.crossovers:
        a, b = index[x.from_track], index[x.to_track]
        step = directions_of(line, a)[0] * CROSSOVER_LENGTH_M
        end = min(max(x.chainage_m + step, 0.0), line.length_m)
        out.append((x.id, a, x.chainage_m, b, end))
    return out


def signal_points_m(line: Line, track: int) -> list[float]:
    return _merge(_signals_m(line, line.tracks[track].id), 0.0, line.length_m)


def track_breaks_m(line: Line, track: int) -> list[float]:
    """Sorted node chainages of one track, 0 and the line's length included."""
    track_id = line.tracks[track].id
    points = [0.0, line.length_m, *_signals_m(line, track_id)]
    for lim in line.speed_limits:
        if lim.tracks is None or track_id in lim.tracks:
            points += [lim.from_m, lim.to_m]
    for _, a, xa, b, xb in crossover_ends(line):
        points += [xa] if a == track else []
        points += [xb] if b == track else []
    return _merge(points, 0.0, line.length_m)


def _speed_m_per_s(line: Line, track_id: str, mid_m: float) -> float:
    speeds = [
        lim.speed_kmh
        for lim in line.speed_limits
        if (lim.tracks is None or track_id in lim.tracks) and lim.from_m <= mid_m <= lim.to_m
    ]
    kmh = min(speeds) if speeds else max(lim.speed_kmh for lim in line.speed_limits)
    return kmh / 3.6


def edge_spans(line: Line) -> list[EdgeSpan]:
    """Every track edge, grouped by (track, direction), each group in running order."""
    out = []
    for k, track in enumerate(line.tracks):
        xs = track_breaks_m(line, k)
        speeds = [_speed_m_per_s(line, track.id, 0.5 * (a + b)) for a, b in itertools.pairwise(xs)]
        for d in directions_of(line, k):
            tag = "u" if d > 0 else "d"
            order = range(len(xs) - 1) if d > 0 else range(len(xs) - 2, -1, -1)
            for i in order:
                lo, hi = xs[i], xs[i + 1]
                start, end = (lo, hi) if d > 0 else (hi, lo)
                out.append(EdgeSpan(f"T{k}{tag}{i}", k, d, start, end, speeds[i]))
    return out


def _edge_at(spans: list[EdgeSpan], track: int, direction: int, chainage_m: float) -> EdgeSpan:
    """The edge whose end is at or beyond ``chainage_m`` with the point not at its start."""
    chain = [e for e in spans if e.track == track and e.direction == direction]
    for e in chain:
        if direction * (chainage_m - e.from_m) > 0 and direction * (e.to_m - chainage_m) >= 0:
            return e
    return chain[0]


def _stop_id(station: str, track_id: str, direction: int, both: bool) -> str:
    return f"{station}_{track_id}" + (("_u" if direction > 0 else "_d") if both else "")


def stop_places(line: Line, spans: list[EdgeSpan]) -> list[StopPlace]:
    """One stop per (station, track, running direction of that track)."""
    out = []
    for station in line.stations:
        given = {p.track: p for p in station.platforms}
        for k, track in enumerate(line.tracks):
            platform = given.get(track.id)
            at_m = station.chainage_m if platform is None else platform.stop_position_m
            length_m = DEFAULT_PLATFORM_LENGTH_M if platform is None else platform.length_m
            both = track.direction == "both"
            for d in directions_of(line, k):
                edge = _edge_at(spans, k, d, at_m)
                end = min(max(d * (at_m - edge.from_m), 0.1), edge.length_m)
                start = max(end - length_m, 0.0)
                sid = _stop_id(station.id, track.id, d, both)
                out.append(StopPlace(sid, station.id, k, d, at_m, edge.id, start, end))
    return out
