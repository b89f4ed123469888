"""Cross-field checks of a power supply: the one implementation for scenarios and snapshots.

A scenario's tracks all span its line; a snapshot gives each track its own length. Both
pass ``track_lengths`` (m by track id) and report through ``add(path, message)`` with
paths from the top of the file (``("power_supply", "substations", 0, "tracks", 1)``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Protocol

from netsim.loading import PathKey
from netsim.scenario.power_supply import PowerSupply
from netsim.scenario.tables import CurrentLimitTable

__all__ = [
    "Add",
    "check_on_track",
    "check_power_supply",
    "check_ramp",
    "check_track",
    "check_train_table",
]

Add = Callable[[PathKey, str], None]


class _Sited(Protocol):
    """A power-supply element at one chainage tied to some tracks."""

    @property
    def id(self) -> str: ...
    @property
    def chainage_m(self) -> float: ...
    @property
    def tracks(self) -> list[str]: ...


def check_track(add: Add, path: PathKey, track: str, lengths: Mapping[str, float]) -> bool:
    """``track`` must be a known track; False (and a problem) if not."""
    if track in lengths:
        return True
    add(path, f"unknown track '{track}' (tracks are: {', '.join(sorted(lengths))})")
    return False


def check_on_track(
    add: Add, path: PathKey, x_m: float, tracks: Sequence[str], lengths: Mapping[str, float]
) -> None:
    """A chainage must lie on every (known) track listed."""
    for t in tracks:
        if t in lengths and x_m > lengths[t]:
            add(path, f"{x_m:g} m is beyond the end of track '{t}' ({lengths[t]:g} m)")
            return


def check_ramp(add: Add, path: PathKey, zero_v: float, full_v: float) -> None:
    """A limitation ramp needs zero power strictly below full power (a step has no solution
    where the line settles on the step)."""
    if zero_v >= full_v:
        add(path, f"zero_power_voltage_v ({zero_v:g} V) must be below min_voltage_v ({full_v:g} V)")


def check_power_supply(
    add: Add, ps: PowerSupply, track_lengths: Mapping[str, float], nominal_voltage_v: float
) -> None:
    """Every cross-field problem of a field-valid power supply (see docs/scenario.md)."""
    base: PathKey = ("power_supply",)
    cond_tracks = [cd.track for cd in ps.conductors]
    for i, t in enumerate(cond_tracks):
        check_track(add, (*base, "conductors", i, "track"), t, track_lengths)
        if cond_tracks.count(t) > 1:
            add((*base, "conductors", i, "track"), f"track '{t}' has two conductors")
    for t in sorted(set(track_lengths) - set(cond_tracks)):
        add((*base, "conductors"), f"track '{t}' has no conductor (catenary and rail)")
    ids = [
        *(s.id for s in ps.substations),
        *(p.id for p in ps.paralleling_posts),
        *(g.id for g in ps.section_gaps),
        *(s.id for s in ps.storage),
    ]
    dup = {i for i, n in Counter(ids).items() if n > 1}
    groups: list[tuple[str, Sequence[_Sited]]] = [
        ("substations", ps.substations),
        ("paralleling_posts", ps.paralleling_posts),
        ("storage", ps.storage),
    ]
    for name, items in groups:
        for i, item in enumerate(items):
            at = (*base, name, i)
            if item.id in dup:
                add((*at, "id"), f"duplicate power-supply element id '{item.id}'")
            for j, t in enumerate(item.tracks):
                check_track(add, (*at, "tracks", j), t, track_lengths)
            if len(set(item.tracks)) != len(item.tracks):
                add((*at, "tracks"), "a track is listed twice")
            check_on_track(add, (*at, "chainage_m"), item.chainage_m, item.tracks, track_lengths)
    for i, g in enumerate(ps.section_gaps):
        at = (*base, "section_gaps", i)
        if g.id in dup:
            add((*at, "id"), f"duplicate power-supply element id '{g.id}'")
        if check_track(add, (*at, "track"), g.track, track_lengths):
            check_on_track(add, (*at, "chainage_m"), g.chainage_m, [g.track], track_lengths)
    _check_voltages(add, ps, nominal_voltage_v)


def _check_voltages(add: Add, ps: PowerSupply, nominal: float) -> None:
    from netsim.power.from_scenario import voltage_limits

    base: PathKey = ("power_supply",)
    for i, s in enumerate(ps.substations):
        if not nominal <= s.no_load_voltage_v <= 1.5 * nominal:
            add(
                (*base, "substations", i, "no_load_voltage_v"),
                f"{s.no_load_voltage_v:g} V is implausible for a {nominal:g} V line "
                f"(expected {nominal:g}–{1.5 * nominal:g} V)",
            )
    if ps.max_voltage_v is not None and ps.max_voltage_v <= nominal:
        add((*base, "max_voltage_v"), f"must be above the nominal {nominal:g} V")
    if ps.min_voltage_v is not None and ps.min_voltage_v >= nominal:
        add((*base, "min_voltage_v"), f"must be below the nominal {nominal:g} V")
    limits = voltage_limits(ps, nominal)
    if limits.low_voltage_limitation and ps.traction_current_limitation is None:
        field = "zero_power_voltage_v" if ps.zero_power_voltage_v is not None else "min_voltage_v"
        check_ramp(add, (*base, field), limits.zero_power_voltage_v, limits.min_voltage_v)


def check_train_table(
    add: Add, path: PathKey, table: CurrentLimitTable | None, ps: PowerSupply
) -> None:
    """A train's own limitation table while the supply switches the limitation off."""
    if table is not None and not ps.low_voltage_limitation:
        add(path, "given, but power_supply.low_voltage_limitation is false (no limitation)")
