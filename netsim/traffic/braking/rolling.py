"""Take a braking case's train from a scenario's rolling stock.

``rolling_stock: {scenario: ../kiss-3kv.yaml, id: kiss}`` in a case fills ``mass_t``
(tare + load), ``rotating_mass_factor`` and ``resistance`` (the rolling stock's Davis
coefficients) from that scenario, so the calculator brakes the same train netsim runs.
Friction, braking ratio and brake type stay in the case: the scenario describes the
friction brake by its deceleration, not by block friction and braking ratio. The
scenario path is relative to the case file.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from netsim.errors import InputError, Problem
from netsim.loading import Document

if TYPE_CHECKING:
    from netsim.scenario.model import Scenario

__all__ = ["FILLED_KEYS", "resolve_rolling_stock"]

#: case keys a rolling stock provides (a case must not give them as well)
FILLED_KEYS = ("mass_t", "rotating_mass_factor", "resistance")


def _load(doc: Document, target: Path, scenario: str) -> Scenario:
    """The referenced scenario; its problems are reported at the case's reference."""
    from netsim.scenario import load_scenario

    field, line = "rolling_stock.scenario", doc.line_of(("rolling_stock", "scenario"))
    try:
        return load_scenario(target)
    except InputError as exc:
        first = exc.problems[0] if exc.problems else None
        if exc.count == 1 and first is not None and not first.path and first.line is None:
            # the file itself: missing, a directory, unreadable
            message = f"scenario '{scenario}': {first.message} (looked for {target})"
            raise InputError.single(doc.file, field, message, line) from None
        head = Problem(doc.file, field, f"scenario '{scenario}' has {exc.count} problem(s):", line)
        raise InputError([head, *exc.problems], omitted=exc.omitted) from None


def resolve_rolling_stock(doc: Document, *, base_dir: Path) -> Document:
    """``doc`` with the rolling stock's values filled in (unchanged without ``rolling_stock``).

    A malformed ``rolling_stock`` entry is left for the case model to report.
    """
    data = doc.data
    ref = data.get("rolling_stock") if isinstance(data, Mapping) else None
    if not isinstance(ref, Mapping):
        return doc
    scenario, rs_id = ref.get("scenario"), ref.get("id")
    if not isinstance(scenario, str) or not isinstance(rs_id, str):
        return doc
    loaded = _load(doc, base_dir / scenario, scenario)
    stock = loaded.rolling_stock.get(rs_id)
    if stock is None:
        known = ", ".join(sorted(loaded.rolling_stock)) or "none"
        raise InputError.single(
            doc.file,
            "rolling_stock.id",
            f"no rolling stock '{rs_id}' in {scenario} (it has: {known})",
            doc.line_of(("rolling_stock", "id")),
        )
    clashes = [key for key in FILLED_KEYS if key in data]
    if clashes:
        raise InputError(
            Problem(
                doc.file,
                key,
                f"comes from rolling stock '{rs_id}' of {scenario}; remove it here "
                "or remove rolling_stock",
                doc.line_of((key,)),
            )
            for key in clashes
        )
    davis = stock.davis
    filled = dict(
        data,
        mass_t=stock.tare_mass_t + stock.load_mass_t,
        rotating_mass_factor=stock.rotating_mass_factor,
        resistance={
            "davis": {
                "a_n": davis.a_n,
                "b_n_per_m_per_s": davis.b_n_per_m_per_s,
                "c_n_per_m_per_s2": davis.c_n_per_m_per_s2,
            }
        },
    )
    return Document(doc.file, filled, doc.lines)
