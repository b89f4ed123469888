"""Cross-field checks of a power supply: the one implementation for scenarios and snapshots.

A scenario's tracks all span its line; a snapshot gives each track its own length. Both
pass ``track_lengths`` (m by track id) and report errors through ``add(path, message)``
and warnings through ``warn(path, message)``, with paths from the top of the file
(``("power_supply", "substations", 0, "tracks", 1)``). Which rules are errors and which
warnings is listed in docs/scenario.md ("Checks across fields").
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Protocol

import numpy as np

from netsim.loading import PathKey
from netsim.scenario.power_supply import PowerSupply
from netsim.scenario.tables import CurrentLimitTable

__all__ = [
    "Add",
    "check_on_track",
    "check_power_supply",
    "check_ramp",
    "check_track",
    "check_train_limits",
    "check_train_table",
]

Add = Callable[[PathKey, str], None]


def _ignore(path: PathKey, message: str) -> None:
    """The ``warn`` of a caller that does not collect warnings."""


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
    add: Add,
    ps: PowerSupply,
    track_lengths: Mapping[str, float],
    nominal_voltage_v: float,
    *,
    warn: Add = _ignore,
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
    _check_voltages(add, warn, ps, nominal_voltage_v)


def _feeding_voltage(ps: PowerSupply) -> float:
    """The highest no-load voltage of the substations in service (0 V if none)."""
    return max((s.no_load_voltage_v for s in ps.substations if s.in_service), default=0.0)


def _check_voltages(add: Add, warn: Add, ps: PowerSupply, nominal: float) -> None:
    from netsim.power.from_scenario import en50163_limits, voltage_limits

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
    umin1, umax2 = en50163_limits(nominal)
    standard = f"EN 50163 for a {nominal:g} V line"
    if ps.max_voltage_v is not None and ps.max_voltage_v > umax2:
        warn(
            (*base, "max_voltage_v"),
            f"{ps.max_voltage_v:g} V is above Umax2 ({umax2:g} V, {standard}): regeneration "
            "may hold the line above the standard's highest non-permanent voltage",
        )
    if ps.min_voltage_v is not None and ps.min_voltage_v < umin1:
        warn(
            (*base, "min_voltage_v"),
            f"trains keep full traction power down to {ps.min_voltage_v:g} V, below Umin1 "
            f"({umin1:g} V, {standard})",
        )
    vmax = limits.max_voltage_v
    where = "max_voltage_v" if ps.max_voltage_v is not None else "EN 50163 Umax2 by default"
    for i, s in enumerate(ps.substations):
        at = (*base, "substations", i)
        plausible = nominal <= s.no_load_voltage_v <= 1.5 * nominal
        if s.in_service and plausible and s.no_load_voltage_v >= vmax:
            # a warning: the regime is solvable (every regeneration curtailed) and studied
            warn(
                (*at, "no_load_voltage_v"),
                f"{s.no_load_voltage_v:g} V is not below the regeneration limit ({vmax:g} V, "
                f"{where}): trains on the supply's limit could never regenerate",
            )
        if s.inverter_voltage_v is not None and s.inverter_voltage_v >= vmax:
            warn(
                (*at, "inverter_voltage_v"),
                f"{s.inverter_voltage_v:g} V is not below the regeneration limit ({vmax:g} V, "
                f"{where}): trains stop regenerating before the inverter returns any power",
            )
    feeding = _feeding_voltage(ps)
    for i, st in enumerate(ps.storage):
        if st.control.mode != "converter":
            continue
        at = (*base, "storage", i, "control", "charge_above_v")
        charge = st.control.charge_above_v
        if charge >= vmax:
            warn(
                at,
                f"{charge:g} V is not below the regeneration limit ({vmax:g} V, {where}): "
                "the storage never charges from regenerating trains",
            )
        elif charge < feeding:
            warn(
                at,
                f"{charge:g} V is below the substations' no-load voltage ({feeding:g} V): "
                "the storage charges from the substations, not only from regeneration",
            )
    if limits.low_voltage_limitation and ps.traction_current_limitation is not None:
        _check_table(
            warn, (*base, "traction_current_limitation"), ps.traction_current_limitation, nominal
        )


def _check_table(warn: Add, path: PathKey, table: CurrentLimitTable, nominal: float) -> None:
    """A limitation table that cuts traction at the nominal voltage limits normal running."""
    share = float(np.interp(nominal, table.voltage_v, table.power_fraction))
    if share < 1.0:
        warn(
            path,
            f"allows {100 * share:.0f} % of traction power at the nominal {nominal:g} V: "
            "trains are limited in normal running, not only when the voltage falls",
        )


def check_train_limits(
    add: Add,
    warn: Add,
    base: PathKey,
    *,
    max_field: str,
    max_v: float | None,
    table: CurrentLimitTable | None,
    ps: PowerSupply,
    nominal: float,
) -> None:
    """A train's own regeneration limit (``base + (max_field,)``) and limitation table
    (``base + ("traction_current_limitation",)``) against the line: the one rule for a
    scenario's rolling stock and a snapshot's trains."""
    from netsim.power.from_scenario import en50163_limits

    if max_v is not None:
        at = (*base, max_field)
        _, umax2 = en50163_limits(nominal)
        feeding = _feeding_voltage(ps)
        if max_v <= nominal:
            add(at, f"{max_v:g} V must be above the line's nominal {nominal:g} V")
        elif max_v <= feeding:
            warn(  # solvable (its regeneration always curtailed), like the supply's own case
                at,
                f"{max_v:g} V is not above the substations' no-load voltage ({feeding:g} V): "
                "the train could never regenerate",
            )
        elif max_v > umax2:
            warn(
                at,
                f"{max_v:g} V is above Umax2 ({umax2:g} V, EN 50163 for a {nominal:g} V line)",
            )
    path = (*base, "traction_current_limitation")
    check_train_table(add, path, table, ps)
    if table is not None and ps.low_voltage_limitation:
        _check_table(warn, path, table, nominal)


def check_train_table(
    add: Add, path: PathKey, table: CurrentLimitTable | None, ps: PowerSupply
) -> None:
    """A train's own limitation table while the supply switches the limitation off."""
    if table is not None and not ps.low_voltage_limitation:
        add(path, "given, but power_supply.low_voltage_limitation is false (no limitation)")
