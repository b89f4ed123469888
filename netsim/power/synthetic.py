"""Synthetic networks for benchmarks and tests: an n-track line with evenly spaced feeds.

``multi_track_line`` builds the element tables of a straight line of ``n_tracks``
parallel tracks, ``n_substations`` diode substations feeding every track (ends
included when spacing allows), paralleling posts midway between substations and
optionally extra section points that only split the conductors (to grow the node
count for scaling studies).
"""

from __future__ import annotations

import numpy as np

from netsim.power.tables import (
    ConductorTable,
    FeedTable,
    GapTable,
    NetworkTables,
    StorageTable,
    TieTable,
)

__all__ = ["multi_track_line"]


def multi_track_line(
    *,
    length_m: float = 250_000.0,
    n_tracks: int = 2,
    n_substations: int = 15,
    n_posts: int = 15,
    catenary_ohm_per_km: float = 0.034,
    rail_ohm_per_km: float = 0.011,
    no_load_voltage_v: float = 3600.0,
    internal_resistance_ohm: float = 0.08,
    reversible: bool = False,
    extra_points_per_track: int = 0,
) -> NetworkTables:
    """Element tables of the line (see the module docstring)."""
    all_tracks = tuple(range(n_tracks))
    sub_x = np.linspace(0.0, length_m, n_substations)
    mids = 0.5 * (sub_x[:-1] + sub_x[1:])
    post_x = np.linspace(mids[0], mids[-1], n_posts) if n_posts != mids.size else mids
    conductors = ConductorTable(
        tuple(f"track{k + 1}" for k in range(n_tracks)),
        np.full(n_tracks, length_m),
        np.full(n_tracks, catenary_ohm_per_km / 1000.0),
        np.full(n_tracks, rail_ohm_per_km / 1000.0),
    )
    subs = FeedTable(
        tuple(f"SSE{k + 1}" for k in range(n_substations)),
        sub_x,
        (all_tracks,) * n_substations,
        np.full(n_substations, no_load_voltage_v),
        np.full(n_substations, internal_resistance_ohm),
        np.full(n_substations, reversible),
        np.full(n_substations, np.inf),
        np.full(n_substations, np.inf),
    )
    ties = TieTable(
        tuple(f"PP{k + 1}" for k in range(n_posts)),
        post_x,
        (all_tracks,) * n_posts,
        np.zeros(n_posts),
        np.zeros(n_posts),
        np.ones(n_posts, bool),
    )
    # extra split points: "ties" of a single conductor (no electrical effect)
    if extra_points_per_track:
        xs = np.linspace(0.0, length_m, extra_points_per_track + 2)[1:-1]
        ex_ids = tuple(f"X{k}_{j}" for k in all_tracks for j in range(xs.size))
        ex_x = np.tile(xs, n_tracks)
        ex_c = tuple((k,) for k in all_tracks for _ in range(xs.size))
        n = ex_x.size
        ties = TieTable(
            ties.ids + ex_ids,
            np.concatenate((ties.position_m, ex_x)),
            ties.conductors + ex_c,
            np.concatenate((ties.catenary_resistance_ohm, np.zeros(n))),
            np.concatenate((ties.rail_resistance_ohm, np.zeros(n))),
            np.concatenate((ties.bond_rails, np.ones(n, bool))),
        )
    return NetworkTables(
        conductors, subs, ties, GapTable(np.zeros(0, np.int64), np.zeros(0)), StorageTable.empty()
    )
