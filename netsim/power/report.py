"""Readable tables of a snapshot result (``netsim power solve`` without ``--json``).

Each table says what its signs mean (docs/units.md: train power > 0 drawn from the line,
substation power > 0 delivered to it, storage power > 0 discharging into it) and gives
each element's state in an engineer's words; the ``--json`` result keeps the machine
names (``binding``). Numbers go through :func:`fixed`, which never prints ``-0.0``.
"""

from __future__ import annotations

from typing import Any

from netsim.text import fixed

__all__ = ["fixed", "format_table", "state_words"]

KW = 1e-3

#: machine name (the ``binding`` key of the --json result) -> the table's words
_TRAIN_STATE = {
    "free": "as requested",
    "max_voltage": "at max voltage (regeneration curtailed)",
    "low_voltage_limitation": "power limited (low voltage)",
    "unfed": "no supply (unfed)",
}
_SUBSTATION_STATE = {
    "conducting": "feeding",
    "blocked": "blocked (line above no-load voltage)",
    "current_limit": "at current limit",
    "return_current_limit": "at return current limit",
    "power_limit": "at power limit",
    "inverting": "returning power to the grid",
}
_STORAGE_STATE = {
    "off": "idle",
    "current_limit": "at discharge current limit",
    "current_limit_in": "at charge current limit",
    "power_limit": "at discharge power limit",
    "power_limit_in": "at charge power limit",
    "discharging": "discharging (regulated)",
}
#: below this current (A) a storage unit on its regulating law is shown as idle
_IDLE_A = 0.05


def state_words(kind: str, row: dict[str, Any]) -> str:
    """The state of one result row (``kind``: trains, substations or storage) in words."""
    name = str(row["binding"])
    if kind == "trains":
        return _TRAIN_STATE.get(name, name)
    if kind == "substations":
        return _SUBSTATION_STATE.get(name, name)
    if name == "conducting":  # its regulating law: the sign of the current says which way
        current = float(row["current_a"])
        if abs(current) < _IDLE_A:
            return "idle"
        return "discharging" if current > 0 else "charging"
    return _STORAGE_STATE.get(name, name)


def _table(title: str, head: list[str], rows: list[list[str]]) -> list[str]:
    if not rows:
        return []
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(head)]

    def aligned(cells: list[str]) -> str:
        # the id left, numbers right, the state (last column) left
        last = len(cells) - 1
        return "  ".join(
            c.ljust(w) if k in (0, last) else c.rjust(w)
            for k, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    line = aligned(head)
    out = [title, line, "-" * len(line)]
    out += [aligned(r) for r in rows]
    return [*out, ""]


def format_table(res: dict[str, Any]) -> str:
    """Trains, substations and storage as aligned columns, then losses and status."""
    lines = _table(
        "Trains (current and power > 0: drawn from the line; < 0: regenerated into it)",
        ["id", "voltage V", "current A", "power kW", "requested kW", "curtailed kW", "state"],
        [
            [
                t["id"],
                fixed(t["voltage_v"]),
                fixed(t["current_a"]),
                fixed(t["power_w"] * KW),
                fixed(t["requested_w"] * KW),
                fixed(t["curtailed_w"] * KW),
                state_words("trains", t),
            ]
            for t in res["trains"]
        ],
    )
    if res["trains"]:
        lines.insert(
            -1,
            "requested: asked for at the pantograph; "
            "curtailed: regeneration burned on board at the max voltage",
        )
    lines += _table(
        "Substations (current and power > 0: delivered to the line; < 0: returned to the grid)",
        ["id", "voltage V", "current A", "power kW", "state"],
        [
            [
                s["id"],
                fixed(s["voltage_v"]),
                fixed(s["current_a"]),
                fixed(s["power_w"] * KW),
                state_words("substations", s),
            ]
            for s in res["substations"]
        ],
    )
    lines += _table(
        "Storage (current and power > 0: discharging into the line; < 0: charging from it)",
        ["id", "voltage V", "current A", "power kW", "SOC", "state"],
        [
            [
                s["id"],
                fixed(s["voltage_v"]),
                fixed(s["current_a"]),
                fixed(s["power_w"] * KW),
                fixed(s["soc"], 3),
                state_words("storage", s),
            ]
            for s in res["storage"]
        ],
    )
    balance = res["balance_error_w"] + 0.0  # no "-0"
    lines.append(
        f"line losses {fixed(res['losses_w'] * KW)} kW (catenary "
        f"{fixed(res['losses_catenary_w'] * KW)}, rail {fixed(res['losses_rail_w'] * KW)}); "
        f"power balance error {balance:.3g} W"
    )
    state = "converged" if res["converged"] else f"NOT CONVERGED ({res['status']})"
    lines.append(f"{state} in {res['iterations']} Newton iterations")
    if res["message"]:
        lines.append(res["message"])
    return "\n".join(lines)
