"""PNG of braking distance and braking time against initial speed (seed 001 Fig. 3–4)."""

from __future__ import annotations

from pathlib import Path

from netsim.traffic.braking.sweep import Sweep

__all__ = ["plot_sweep"]


def plot_sweep(
    sweep: Sweep, path: Path, *, title: str | None = None, with_preparation: bool = True
) -> None:
    """Two panels (distance, time) with one line per rotating-mass factor; Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.5), layout="constrained")
    ax_s, ax_t = fig.subplots(1, 2)
    for f, factor in enumerate(sweep.rotating_mass_factors):
        label = f"1+γ = {factor:g}"
        ax_s.plot(sweep.speeds_kmh, sweep.distance_m[f], marker="o", markersize=3, label=label)
        ax_t.plot(sweep.speeds_kmh, sweep.time_s[f], marker="o", markersize=3, label=label)
    what = "S_i + S_h" if with_preparation else "S_h, no preparation"
    ax_s.set(
        xlabel="initial speed (km/h)",
        ylabel=f"braking distance, {what} (m)",
        title="Braking distance",
    )
    ax_t.set(xlabel="initial speed (km/h)", ylabel="braking time (s)", title="Braking time")
    for ax in (ax_s, ax_t):
        ax.grid(True, alpha=0.4)
        ax.legend()
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=120)
