"""netsim: multi-train railway network simulation with a coupled DC traction power solver."""

__version__ = "0.1.0"

__all__ = ["__version__"]
