"""Readable tables of a snapshot result (``netsim power solve`` without ``--json``)."""

from __future__ import annotations

from typing import Any

__all__ = ["format_table"]


def _table(title: str, head: list[str], rows: list[list[str]]) -> list[str]:
    if not rows:
        return []
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(head)]
    line = "  ".join(
        h.rjust(w) if k else h.ljust(w) for k, (h, w) in enumerate(zip(head, widths, strict=True))
    )
    out = [title, line, "-" * len(line)]
    for r in rows:
        out.append(
            "  ".join(
                c.rjust(w) if k else c.ljust(w)
                for k, (c, w) in enumerate(zip(r, widths, strict=True))
            )
        )
    return [*out, ""]


def format_table(res: dict[str, Any]) -> str:
    """Trains, substations and storage as aligned columns, then losses and status."""
    kw = 1e-3
    lines = _table(
        "Trains",
        ["id", "voltage V", "current A", "power kW", "requested kW", "curtailed kW", "binding"],
        [
            [
                t["id"],
                f"{t['voltage_v']:.1f}",
                f"{t['current_a']:.1f}",
                f"{t['power_w'] * kw:.1f}",
                f"{t['requested_w'] * kw:.1f}",
                f"{t['curtailed_w'] * kw:.1f}",
                t["binding"],
            ]
            for t in res["trains"]
        ],
    )
    for title, key in (("Substations", "substations"), ("Storage", "storage")):
        lines += _table(
            title,
            ["id", "voltage V", "current A", "power kW", "state"],
            [
                [
                    s["id"],
                    f"{s['voltage_v']:.1f}",
                    f"{s['current_a']:.1f}",
                    f"{s['power_w'] * kw:.1f}",
                    s["binding"],
                ]
                for s in res[key]
            ],
        )
    lines.append(
        f"line losses {res['losses_w'] * kw:.1f} kW (catenary {res['losses_catenary_w'] * kw:.1f}, "
        f"rail {res['losses_rail_w'] * kw:.1f}); balance error {res['balance_error_w']:.3g} W"
    )
    state = "converged" if res["converged"] else f"NOT CONVERGED ({res['status']})"
    lines.append(f"{state} in {res['iterations']} Newton iterations")
    if res["message"]:
        lines.append(res["message"])
    return "\n".join(lines)
