"""``netsim plot DIR``: the study figures of a sweep's ``runs.parquet`` as PNG.

What is drawn follows from what the sweep holds:

- an N-1 study: the table (``n-1.csv``) and chart of minimum pantograph voltage, mean
  useful voltage and lost time per outage, against the base;
- a braking-curve study: braking distance and time against initial speed, one line per
  rotating-mass factor (seed 001, Fig. 3–4);
- a braking-manoeuvre study (seed 000): the braking energy shares and the braking
  distance and time against the braking request, and the map of the pantograph voltage
  peak against braking position and request, one panel per regeneration limit;
- a timetable sweep: the energy ledger and the voltages against each varied parameter.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from netsim.service.sweep_plan import OUTAGE

__all__ = ["plot_sweep"]

#: the energy accounts drawn against a parameter (summary.json names)
ENERGY = (
    ("substations_delivered_kwh", "substations delivered"),
    ("regeneration_at_pantographs_kwh", "regenerated to the line"),
    ("pneumatic_brake_heat_kwh", "pneumatic brakes"),
    ("onboard_resistors_kwh", "on-board resistors"),
    ("running_resistance_kwh", "running resistance"),
    ("line_losses_kwh", "line losses"),
)
PARAM = "param."


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _ok(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if r.get("status") == "ok"]


def _n1(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    plt = _pyplot()
    base = next((r for r in rows if r[PARAM + OUTAGE] == "none"), None)
    table = out / "n-1.csv"
    keys = ("min_pantograph_voltage_v", "mean_useful_voltage_line_v", "lost_time_s",
            "below_umin1_s", "substations_delivered_kwh", "line_losses_kwh")  # fmt: skip
    with table.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["outage", *keys])
        for r in rows:
            w.writerow([r[PARAM + OUTAGE], *(r.get(k) for k in keys)])
    labels = [str(r[PARAM + OUTAGE]) for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(max(8, 0.45 * len(rows)), 9), sharex=True)
    series = (("min_pantograph_voltage_v", "min pantograph voltage, V"),
              ("mean_useful_voltage_line_v", "mean useful voltage, V"),
              ("lost_time_s", "lost time (sum of delays), s"))  # fmt: skip
    for ax, (key, title) in zip(axes, series, strict=True):
        values = [r.get(key) or 0.0 for r in rows]
        ax.bar(labels, values, color=["tab:gray" if s == "none" else "tab:blue" for s in labels])
        if base is not None and base.get(key) is not None:
            ax.axhline(base[key], color="k", lw=0.8, ls="--", label="base")
        if key == "min_pantograph_voltage_v" and rows[0].get("umin1_v"):
            ax.axhline(rows[0]["umin1_v"], color="tab:red", lw=0.8, label="Umin1")
        if key != "lost_time_s":
            low = min(v for v in values if v) if any(values) else 0.0
            ax.set_ylim(bottom=0.95 * low)
        ax.set_ylabel(title)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("substation out of service")
    axes[-1].tick_params(axis="x", rotation=60)
    fig.suptitle("N-1: each substation out of service in turn")
    fig.tight_layout()
    chart = out / "n-1.png"
    fig.savefig(chart, dpi=110)
    plt.close(fig)
    return [table, chart]


def _braking_curve(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    plt = _pyplot()
    fig, (ax_d, ax_t) = plt.subplots(1, 2, figsize=(11, 4.5))
    for factor in sorted({r["rotating_mass_factor"] for r in rows}, reverse=True):
        pts = sorted((r for r in rows if r["rotating_mass_factor"] == factor),
                     key=lambda r: r["initial_speed_kmh"])  # fmt: skip
        v = [r["initial_speed_kmh"] for r in pts]
        ax_d.plot(v, [r["braking_distance_m"] for r in pts], "o-", ms=3, label=f"1+γ = {factor:g}")
        ax_t.plot(v, [r["braking_time_s"] for r in pts], "o-", ms=3, label=f"1+γ = {factor:g}")
    ax_d.set(xlabel="initial speed, km/h", ylabel="braking distance, m")
    ax_t.set(xlabel="initial speed, km/h", ylabel="braking time, s")
    for ax in (ax_d, ax_t):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    path = out / "braking-vs-speed.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


#: the braking-manoeuvre energy shares (netsim.service.manoeuvre), drawn against the request
SHARES = (
    ("regen_to_line_share", "regenerated to the line"),
    ("pneumatic_share", "pneumatic brake"),
    ("onboard_resistors_share", "on-board resistors"),
    ("resistance_share", "running resistance + gradient"),
    ("conversion_loss_share", "conversion losses"),
    ("auxiliaries_share", "auxiliaries"),
)


def _limit_label(v: float) -> str:
    return "no limit (6000 V)" if v >= 6000 else f"limit {v:g} V"


def _manoeuvre(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    plt = _pyplot()
    limits = sorted({r["regen_voltage_limit_v"] for r in rows}, reverse=True)
    positions = sorted({r["braking_position"] for r in rows})
    mid = min(positions, key=lambda p: abs(p - 0.5))
    paths = []

    def at_mid(limit: float) -> list[dict[str, Any]]:
        pts = [
            r for r in rows if r["regen_voltage_limit_v"] == limit and r["braking_position"] == mid
        ]
        return sorted(pts, key=lambda r: r["braking_request"])

    fig, axes = plt.subplots(1, len(limits), figsize=(5.2 * len(limits), 4.3), sharey=True,
                             squeeze=False)  # fmt: skip
    for ax, limit in zip(axes[0], limits, strict=True):
        pts = at_mid(limit)
        x = [100 * r["braking_request"] for r in pts]
        for key, label in SHARES:
            ax.plot(x, [100 * r[key] for r in pts], "o-", ms=3, label=label)
        ax.set(xlabel="braking request, % of maximum", title=_limit_label(limit))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("share of the kinetic energy at the onset, %")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle(f"braking energy split (braking at {100 * mid:g} % of the span)", fontsize=10)
    fig.tight_layout()
    paths.append(out / "braking-energy-vs-request.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, (ax_d, ax_t) = plt.subplots(1, 2, figsize=(11, 4.3))
    pts = at_mid(limits[0])
    x = [100 * r["braking_request"] for r in pts]
    ax_d.plot(x, [r["braking_distance_m"] for r in pts], "o-", ms=3)
    ax_t.plot(x, [r["braking_time_s"] for r in pts], "o-", ms=3)
    ax_d.set(xlabel="braking request, %", ylabel="braking distance, m")
    ax_t.set(xlabel="braking request, %", ylabel="braking time, s")
    for ax in (ax_d, ax_t):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    paths.append(out / "braking-distance-time-vs-request.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    if len(positions) > 1:
        requests = sorted({r["braking_request"] for r in rows})
        fig, axes = plt.subplots(1, len(limits), figsize=(5.2 * len(limits), 4.3),
                                 squeeze=False)  # fmt: skip
        peaks = [r["max_pantograph_voltage_v"] for r in rows]
        for ax, limit in zip(axes[0], limits, strict=True):
            by = {(r["braking_position"], r["braking_request"]): r["max_pantograph_voltage_v"]
                  for r in rows if r["regen_voltage_limit_v"] == limit}  # fmt: skip
            grid = [[by.get((p, q), float("nan")) for p in positions] for q in requests]
            xs, ys = [100 * p for p in positions], [100 * q for q in requests]
            lo, hi = min(peaks), max(peaks)
            mesh = ax.pcolormesh(xs, ys, grid, shading="nearest", vmin=lo, vmax=hi)
            ax.set(xlabel="braking position, % of the span", title=_limit_label(limit))
            fig.colorbar(mesh, ax=ax, label="voltage peak, V")
        axes[0][0].set_ylabel("braking request, %")
        fig.tight_layout()
        paths.append(out / "voltage-peak-map.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def _numeric_params(rows: list[dict[str, Any]]) -> list[str]:
    names = [k for k in rows[0] if k.startswith(PARAM)]
    return [
        k
        for k in names
        if len({r[k] for r in rows}) > 1
        and all(isinstance(r[k], int | float) and not isinstance(r[k], bool) for r in rows)
    ]


def _timetable(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    plt = _pyplot()
    paths = []
    for name in _numeric_params(rows):
        others = [k for k in rows[0] if k.startswith(PARAM) and k != name]
        fig, (ax_e, ax_v) = plt.subplots(1, 2, figsize=(12, 4.5))
        groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
        for r in rows:
            groups.setdefault(tuple(r[k] for k in others), []).append(r)
        first = next(iter(groups.values()))
        pts = sorted(first, key=lambda r: r[name])
        x = [r[name] for r in pts]
        for key, label in ENERGY:
            ax_e.plot(x, [r.get(key) or 0.0 for r in pts], "o-", ms=3, label=label)
        for key, label in (("min_pantograph_voltage_v", "min"), ("max_pantograph_voltage_v",
                           "max"), ("mean_useful_voltage_line_v", "mean useful")):  # fmt: skip
            ax_v.plot(x, [r.get(key) for r in pts], "o-", ms=3, label=label)
        short = name[len(PARAM) :]
        fixed = ", ".join(f"{k[len(PARAM) :]}={pts[0][k]}" for k in others)
        ax_e.set(xlabel=short, ylabel="energy, kWh")
        ax_v.set(xlabel=short, ylabel="pantograph voltage, V")
        for ax in (ax_e, ax_v):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle(f"against {short}" + (f" ({fixed[:120]})" if fixed else ""), fontsize=9)
        fig.tight_layout()
        path = out / f"vs-{short.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_sweep(rows: Sequence[dict[str, Any]], out: Path) -> list[Path]:
    """Draw what ``rows`` (a sweep's ``runs.parquet``) hold into ``out``; the files written."""
    ok = _ok(rows)
    if not ok:
        return []
    out.mkdir(parents=True, exist_ok=True)
    study = ok[0].get("study")
    if study == "n-1":
        return _n1(ok, out)
    if study == "braking-curve":
        return _braking_curve(ok, out)
    if study == "braking-manoeuvre":
        return _manoeuvre(ok, out)
    return _timetable(ok, out)
