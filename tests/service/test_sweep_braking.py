"""The braking-curve study (seed 001, Fig. 3–4) through the sweep plan and a worker's
``execute``, and ``netsim plot`` on its table — without Dask (the tests in test_sweep.py
run the real cluster)."""

from __future__ import annotations

from pathlib import Path

import pytest

from netsim.cli import main
from netsim.service.results import write_rows
from netsim.service.run_task import execute
from netsim.service.sweep_plan import load_sweep

REPO = Path(__file__).resolve().parents[2]
SWEEP = REPO / "timetables" / "sweeps" / "abdullaev-braking-speed.yaml"


def test_rotating_mass_ratio_scales_distance_and_deceleration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [execute(task) for task in load_sweep(SWEEP).tasks]
    assert len(rows) == 2 * 15 and {r["status"] for r in rows} == {"ok"}
    by = {(r["rotating_mass_factor"], r["initial_speed_kmh"]): r for r in rows}
    for v in range(20, 161, 10):
        heavy, light = by[1.084, float(v)], by[1.041, float(v)]
        # xi = 127/(1+gamma): every interval's distance and time scale with 1+gamma alone
        ratio = heavy["braking_distance_m"] / light["braking_distance_m"]
        assert ratio == pytest.approx(1.084 / 1.041, rel=1e-9)
        gain = light["mean_deceleration_m_per_s2"] / heavy["mean_deceleration_m_per_s2"]
        assert gain == pytest.approx(1.084 / 1.041, rel=1e-9)  # the paper's "~4 %"
    lower = [by[1.084, float(v)]["braking_distance_m"] for v in range(20, 161, 10)]
    assert lower == sorted(lower)  # farther from higher speeds
    # Table 2 printed 670.78 m (1.084) and 643.29 m (1.041) at 160 km/h
    assert by[1.084, 160.0]["braking_distance_m"] == pytest.approx(670.78, abs=1.0)
    assert by[1.041, 160.0]["braking_distance_m"] == pytest.approx(643.29, abs=1.5)
    write_rows(rows, tmp_path)
    assert main(["plot", str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "braking-vs-speed.png").stat().st_size > 10_000
    assert "braking-vs-speed.png" in capsys.readouterr().out


def test_plot_without_a_sweep_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(tmp_path)]) == 2
    assert "no runs.parquet here" in capsys.readouterr().err
