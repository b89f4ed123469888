"""Numbers for people: fixed decimals, and no ``-0.0`` where a value rounds to zero."""

from __future__ import annotations

__all__ = ["fixed"]


def fixed(value: float, decimals: int = 1, *, sign: bool = False, grouping: bool = False) -> str:
    """``value`` with ``decimals`` decimals (``sign``: always signed, like ``+.3f``;
    ``grouping``: thousands separated by commas); a value that rounds to zero has no sign."""
    spec = ("+" if sign else "") + ("," if grouping else "") + f".{decimals}f"
    text = format(value, spec)
    if text[0] in "+-" and float(text.replace(",", "")) == 0.0:
        return text[1:]
    return text
