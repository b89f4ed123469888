"""The braking-manoeuvre study (seed 000) through the sweep plan and a worker's
``execute`` — one ETR1000 on the Direttissima, the 3 kV network solved every step — and
``netsim plot`` on its table, without Dask (test_sweep.py runs the real cluster)."""

from __future__ import annotations

from pathlib import Path

import pytest

from netsim.cli import main
from netsim.errors import InputError
from netsim.service.results import write_rows
from netsim.service.run_task import execute
from netsim.service.sweep_plan import load_sweep

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "timetables" / "direttissima.yaml"
SHARES = ("regen_to_line", "onboard_resistors", "pneumatic", "resistance",
          "conversion_loss", "auxiliaries")  # fmt: skip
#: the solver holds a pantograph on its regeneration limit to within this
VOLTAGE_TOL_V = 0.5


def _sweep(tmp_path: Path, requests: str, limits: str, positions: str = "[0.5]") -> Path:
    path = tmp_path / "manoeuvre.yaml"
    path.write_text(f"""
name: manoeuvre-test
study: braking-manoeuvre
scenario: {SCENARIO}
step_s: 0.5
manoeuvre:
  rolling_stock: etr1000
  track: "1"
  span: {{from: SSE05, to: SSE06}}
  start_m: 52000
parameters:
  - path: rolling_stock.etr1000.braking.electric.rheostat_max_power_w
    values: [5.0e6]
  - zip:
      - {{path: power_supply.max_voltage_v, values: {limits}}}
      - {{path: rolling_stock.etr1000.max_regen_voltage_v, values: {limits}}}
  - path: braking_position
    values: {positions}
  - path: braking_request
    values: {requests}
""")
    return path


def test_energy_split_distance_and_the_voltage_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = load_sweep(_sweep(tmp_path, "[0.2, 0.5, 1.0]", "[6000, 3900, 3750]"))
    rows = [execute(task) for task in plan.tasks]
    assert len(rows) == 9 and {r["status"] for r in rows} == {"ok"}, rows[0].get("error")
    by = {(r["regen_voltage_limit_v"], r["braking_request"]): r for r in rows}
    for r in rows:
        # the braking phase's energy closes on the kinetic energy at the onset: what the
        # line took, the resistors, the pneumatic brake, the losses and auxiliaries fed by
        # the brake add up to it minus the running-resistance (+ gradient) work
        electric_side = sum(r[f"{k}_kwh"] for k in SHARES if k != "resistance")
        assert electric_side == pytest.approx(
            r["kinetic_at_onset_kwh"] - r["resistance_kwh"], rel=1e-6
        )
        assert sum(r[f"{k}_share"] for k in SHARES) == pytest.approx(1.0, abs=1e-6)
        assert r["brake_onset_speed_m_per_s"] > 50.0  # reached 70 m/s, coasted, then braked
        assert r["curtailed_kwh"] >= 0.0
        # what the line refused went to the resistors (rated 5 MW: enough here)
        assert r["onboard_resistors_kwh"] == pytest.approx(r["curtailed_kwh"], abs=1e-3)
        assert r["max_pantograph_voltage_v"] <= r["regen_voltage_limit_v"] + VOLTAGE_TOL_V
    for limit in (6000, 3900, 3750):
        runs = [by[limit, q] for q in (0.2, 0.5, 1.0)]
        distance = [r["braking_distance_m"] for r in runs]
        time = [r["braking_time_s"] for r in runs]
        assert distance == sorted(distance, reverse=True) and len(set(distance)) == 3
        assert time == sorted(time, reverse=True) and len(set(time)) == 3
        # recovered share highest at low request, where the electric brake suffices
        regen = [r["regen_to_line_share"] for r in runs]
        assert regen == sorted(regen, reverse=True)
        pneumatic = [r["pneumatic_share"] for r in runs]
        assert pneumatic == sorted(pneumatic) and pneumatic[0] < 0.15 < pneumatic[-1]
    for q in (0.2, 0.5, 1.0):
        free, limited = by[6000, q], by[3750, q]
        # no limit: nothing to the resistors but round-off of the last steps (< 10 Wh)
        assert free["onboard_resistors_kwh"] == pytest.approx(0.0, abs=0.01)
        # a binding limit: the free run's peak is above it, the limited one sits on it
        assert free["max_pantograph_voltage_v"] > 3750.0 + 10.0
        assert limited["max_pantograph_voltage_v"] == pytest.approx(3750.0, abs=VOLTAGE_TOL_V)
        assert limited["curtailed_kwh"] > free["curtailed_kwh"] + 1.0
        assert limited["regen_to_line_kwh"] < free["regen_to_line_kwh"]
        # the limit changes where the energy goes, not how the train brakes
        assert limited["braking_distance_m"] == pytest.approx(free["braking_distance_m"], rel=1e-3)
    write_rows(rows, tmp_path)
    assert main(["plot", str(tmp_path)]) == 0
    for name in ("braking-energy-vs-request.png", "braking-distance-time-vs-request.png"):
        assert (tmp_path / "figures" / name).stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "braking-energy-vs-request.png" in out and "voltage-peak-map.png" not in out


def test_peak_is_lower_braking_at_a_substation_and_the_map_is_drawn(tmp_path: Path) -> None:
    plan = load_sweep(_sweep(tmp_path, "[1.0]", "[6000]", positions="[0.0, 0.5]"))
    rows = {r["braking_position"]: r for r in map(execute, plan.tasks)}
    assert rows[0.0]["max_pantograph_voltage_v"] < rows[0.5]["max_pantograph_voltage_v"]
    write_rows(list(rows.values()), tmp_path)
    assert main(["plot", str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "voltage-peak-map.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("requests", "message"),
    [("[0.0]", "braking_request = 0.0: expected a number in (0, 1]"),
     ("[1.5]", "braking_request = 1.5: expected a number in (0, 1]")],
)  # fmt: skip
def test_a_request_out_of_range_is_refused_before_any_run(
    tmp_path: Path, requests: str, message: str
) -> None:
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace("]", r"\]")):
        load_sweep(_sweep(tmp_path, requests, "[3900]"))


def test_the_shipped_seed_000_sweeps_plan() -> None:
    sweeps = REPO / "timetables" / "sweeps"
    request = load_sweep(sweeps / "pugi-braking-request.yaml")
    position = load_sweep(sweeps / "pugi-braking-position.yaml")
    assert (len(request.tasks), len(position.tasks)) == (30, 135)
    spans = {(t.extra["manoeuvre"]["span_from_m"], t.extra["manoeuvre"]["span_to_m"])
             for t in request.tasks + position.tasks}  # fmt: skip
    assert spans == {(67_500.0, 85_000.0)}  # SSE05 -> SSE06 from the scenario
    assert len({t.run_id for t in position.tasks}) == 135
