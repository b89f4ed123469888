"""Numbers for people: fixed decimals, and no ``-0.0`` where a value rounds to zero."""

from __future__ import annotations

__all__ = ["fixed"]


def fixed(value: float, decimals: int = 1, *, sign: bool = False) -> str:
    """``value`` with ``decimals`` decimals (``sign``: always signed, like ``+.3f``); a value
    that rounds to zero has no sign."""
    text = f"{value:+.{decimals}f}" if sign else f"{value:.{decimals}f}"
    if text[0] in "+-" and float(text) == 0.0:
        return text[1:]
    return text
