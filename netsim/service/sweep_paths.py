"""Setting one field of a plain input document (a scenario's or a braking case's) by path.

A sweep names the field it varies as a dotted path through the document as written:
mapping keys, and list items by their ``id`` (``power_supply.substations.SSE07``), by the
track they belong to (``power_supply.conductors.1``) or by position (``timetable.services.0``).
The value is written into a copy of the data; the document's own model then validates
the copy, so the field's type and range are checked by the one rule that checks files.
"""

from __future__ import annotations

from typing import Any

from netsim.loading import PathKey

__all__ = ["PathNotFound", "set_path"]

#: the keys that name a list item (first match wins)
_ITEM_KEYS = ("id", "track", "station")


class PathNotFound(ValueError):
    """The path does not lead through the document; the message says where it stops."""


def _item(items: list[Any], part: str) -> int | None:
    for key in _ITEM_KEYS:
        for k, item in enumerate(items):
            if isinstance(item, dict) and str(item.get(key)) == part:
                return k
    if part.isdigit() and int(part) < len(items):
        return int(part)
    return None


def set_path(data: dict[str, Any], path: str, value: Any) -> PathKey:
    """Write ``value`` at ``path`` in ``data`` (in place); return the path as the document's
    keys and list positions (the form validation errors are reported in)."""
    parts = path.split(".")
    if not all(parts):
        raise PathNotFound(f"'{path}' has an empty part (expected names joined by dots)")
    node: Any = data
    key: list[str | int] = []
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, dict):
            if last:
                node[part] = value  # an unknown field is the model's to report
                key.append(part)
                break
            if part not in node:
                known = ", ".join(sorted(map(str, node))[:12])
                raise PathNotFound(f"'{where}' is not in the base document (there: {known})")
            key.append(part)
            node = node[part]
        elif isinstance(node, list):
            k = _item(node, part)
            if k is None:
                raise PathNotFound(
                    f"'{where}': no item with id, track or station '{part}' (and not an index "
                    f"below {len(node)})"
                )
            key.append(k)
            if last:
                node[k] = value
                break
            node = node[k]
        else:
            before = ".".join(parts[:depth])
            raise PathNotFound(f"'{before}' is a value, not a mapping or a list")
    return tuple(key)
