"""Packages that import their public names on first use (PEP 562).

A package whose modules pull in the compiled kernels (numba, about 1 s) names where each
public name lives and lets ``lazy_attributes`` import it when it is first used: importing
the package, or one of its light modules, loads none of the heavy ones.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Any

__all__ = ["lazy_attributes"]


def lazy_attributes(
    package: str, homes: dict[str, str], namespace: dict[str, Any]
) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: a name of ``homes`` is imported from its
    module (``homes[name]``, relative to the package) and kept in ``namespace`` (the
    package's ``globals()``), so that it is looked up once."""

    def __getattr__(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{home}"), name)
        namespace[name] = value
        return value

    return __getattr__
