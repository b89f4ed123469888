"""SUMO on its own, with and without its overhead-wire model, on a netsim scenario.

Used by ``bench_engine.py`` (cases ``sumo`` and ``sumo-ohw``) to put netsim's coupled step
beside SUMO's own: the same network (``build_network``, from the cache) and the same
routes (``write_routes``), but the vehicles are driven by SUMO itself (no ``setSpeed``).

SUMO's overhead-wire model (``../shared/notes/sumo-rail.md``), built from the
scenario's power supply:

* one ``tractionSubstation`` per in-service substation: ``voltage`` = its no-load voltage,
  ``currentLimit`` = ``current_limit_a``, else ``power_rating_w / no_load_voltage_v``,
  else 100 kA (no limit);
* one ``overheadWireSegment`` per track edge lane (every lane a train can run on; the
  network has no internal lanes);
* SUMO's model feeds a circuit from ONE substation, so the wire is split into one
  ``overheadWire`` section per substation: every edge goes to the section of the
  substation nearest its midpoint (among those feeding its track); in each section the
  edge of each track and direction whose lane start is nearest the substation is the
  ``voltageSource``. No clamps (netsim's paralleling posts sit on the section
  boundaries there). The wire resistance is SUMO's own constant, not the scenario's;
* device ``elecHybrid`` on every vehicle (``--device.elechybrid.probability 1``), the
  vType's maximum power, auxiliaries and efficiencies as parameters; the circuit solver,
  recuperation and substation current limits switched on.

SUMO's arguments are those of :class:`netsim.traffic.sumo.adapter.SumoTraffic` (the same
step method, teleport and collision settings), repeated here because the adapter does
not take a second additional file.
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.scenario import Scenario
from netsim.traffic.sumo.adapter import sumo_args  # SUMO's one command line, as netsim runs it
from netsim.traffic.sumo.network import SumoNetwork

__all__ = ["OverheadWire", "run_sumo_alone", "sumo_args", "write_overhead_wire"]

NO_LIMIT_A = 100_000.0


def net_with_internal_lanes(network: SumoNetwork, folder: Path) -> Path:
    """The cached network's own nodes and edges through netconvert again, with internal
    (junction) lanes: SUMO's overhead-wire circuit joins the segments of consecutive
    edges only through them (without, every segment is an island)."""
    import subprocess

    from sumolib import checkBinary

    src = network.net_file.parent
    out = folder / "line-internal.net.xml"
    cmd = [
        checkBinary("netconvert"),
        "-n", str(src / "line.nod.xml"),
        "-e", str(src / "line.edg.xml"),
        "-o", str(out),
        "--offset.disable-normalization", "true",
        "--no-turnarounds", "true",
        "--no-warnings", "true",
    ]  # fmt: skip
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


@dataclass(frozen=True)
class OverheadWire:
    additional_file: Path
    routes_file: Path
    sections: dict[str, list[str]]  # substation id -> segment ids
    sources: dict[str, list[str]]  # substation id -> voltage-source segment ids


def _eff(x: Any) -> float:
    """A constant efficiency, or the best point of an efficiency table."""
    return float(x) if isinstance(x, int | float) else float(max(x.efficiency))


def _current_limit_a(sub: Any) -> float:
    if sub.current_limit_a is not None:
        return float(sub.current_limit_a)
    if sub.power_rating_w is not None:
        return float(sub.power_rating_w) / float(sub.no_load_voltage_v)
    return NO_LIMIT_A


def write_overhead_wire(
    scenario: Scenario, network: SumoNetwork, routes_file: Path, folder: Path
) -> OverheadWire:
    """Write SUMO's overhead-wire additional file and a copy of the routes with the
    elecHybrid parameters on every vType."""
    subs = [s for s in scenario.power_supply.substations if s.in_service]
    root = ET.Element("additional")
    for s in subs:
        ET.SubElement(
            root,
            "tractionSubstation",
            id=s.id,
            voltage=f"{s.no_load_voltage_v:g}",
            currentLimit=f"{_current_limit_a(s):g}",
        )
    sections: dict[str, list[str]] = {s.id: [] for s in subs}
    nearest: dict[tuple[str, int, int], tuple[float, str]] = {}
    for e in network.edges.values():
        track_id = network.tracks[e.track]
        feeding = [s for s in subs if track_id in s.tracks]
        if not feeding:
            continue
        mid = 0.5 * (e.from_m + e.to_m)
        sub = min(feeding, key=lambda s: abs(s.chainage_m - mid))
        seg = f"ow_{e.id}"
        sections[sub.id].append(seg)
        key = (sub.id, e.track, e.direction)
        gap = abs(e.from_m - sub.chainage_m)
        if key not in nearest or gap < nearest[key][0]:
            nearest[key] = (gap, seg)
    sources: dict[str, list[str]] = {s.id: [] for s in subs}
    for (sid, _, _), (_, seg) in nearest.items():
        sources[sid].append(seg)
    source_set = {seg for segs in sources.values() for seg in segs}
    for segs in sections.values():
        for seg in segs:
            attrs = {"id": seg, "lane": f"{seg[3:]}_0"}
            if seg in source_set:
                attrs["voltageSource"] = "true"
            ET.SubElement(root, "overheadWireSegment", attrs)
    for sid, segs in sections.items():
        if segs:
            ET.SubElement(root, "overheadWire", segments=" ".join(segs), substationId=sid)
    ET.indent(root)
    add = folder / "overhead.add.xml"
    add.write_bytes(ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n")

    tree = ET.parse(routes_file)
    stocks = scenario.rolling_stock
    for vt in tree.getroot().iter("vType"):
        name = vt.get("id", "").rsplit("_x", 1)[0]
        rs = stocks[name]
        units = int(vt.get("id", "_x1").rsplit("_x", 1)[1])
        vt.set("emissionClass", "Energy/unknown")
        eta = _eff(rs.efficiency.electrical) * _eff(rs.efficiency.mechanical)
        params = {
            "maximumBatteryCapacity": "1000",
            "actualBatteryCapacity": "500",
            "overheadWireChargingPower": "0",
            "maximumPower": f"{rs.traction.max_power_w * units:g}",
            "constantPowerIntake": f"{rs.auxiliary_power_w * units:g}",
            "propulsionEfficiency": f"{eta:.4f}",
            "recuperationEfficiency": f"{eta:.4f}",
        }
        for k, v in params.items():
            ET.SubElement(vt, "param", key=k, value=v)
    routes = folder / "routes-elechybrid.rou.xml"
    tree.write(routes, encoding="utf-8", xml_declaration=True)
    return OverheadWire(add, routes, sections, sources)


def ohw_options(folder: Path) -> list[str]:
    return [
        "--device.elechybrid.probability", "1",
        "--overhead-wire.solver", "true",
        "--overhead-wire.recuperation", "true",
        "--overhead-wire.substation-current-limits", "true",
        "--substations-output", str(folder / "substations.out.xml"),
        "--tripinfo-output", str(folder / "tripinfo.out.xml"),
    ]  # fmt: skip


def run_sumo_alone(args: list[str], *, end_s: float, sample_every: int = 0) -> dict[str, Any]:
    """Step SUMO until ``end_s`` or until no vehicle is left; time every step.

    ``sample_every`` > 0: every so many steps read the elecHybrid energy counters of the
    running vehicles (outside the timed step) to check that the model runs."""
    import libsumo

    t0 = time.perf_counter()
    libsumo.start(args)
    start_s = time.perf_counter() - t0
    step_times: list[float] = []
    running: list[int] = []
    consumed_wh = 0.0
    samples = 0
    under_wire = 0
    sim, veh = libsumo.simulation, libsumo.vehicle
    k = 0
    while sim.getTime() < end_s - 1e-9:
        a = time.perf_counter()
        libsumo.simulationStep()
        step_times.append(time.perf_counter() - a)
        ids = veh.getIDList()
        running.append(len(ids))
        k += 1
        if sample_every and k % sample_every == 0:
            for vid in ids:
                consumed_wh += float(veh.getParameter(vid, "device.elecHybrid.energyConsumed"))
                if veh.getParameter(vid, "device.elecHybrid.overheadWireId"):
                    under_wire += 1
                samples += 1
        if sim.getMinExpectedNumber() == 0:
            break
    sim_end = sim.getTime()
    a = time.perf_counter()
    libsumo.close()
    close_s = time.perf_counter() - a
    return {
        "start_s": start_s,
        "steps": len(step_times),
        "step_wall_s": sum(step_times),
        "close_s": close_s,
        "sim_end_s": sim_end,
        "mean_running": sum(running) / max(1, len(running)),
        "max_running": max(running, default=0),
        "sampled_vehicle_steps": samples,
        "sampled_under_wire": under_wire,
        "sampled_energy_consumed_wh": consumed_wh,
    }


def check_outputs(folder: Path) -> dict[str, Any]:
    """Sizes and totals of the substations and tripinfo outputs of an overhead-wire run."""
    out: dict[str, Any] = {}
    subs = folder / "substations.out.xml"
    trips = folder / "tripinfo.out.xml"
    out["substations_output_bytes"] = subs.stat().st_size if subs.exists() else 0
    out["tripinfo_output_bytes"] = trips.stat().st_size if trips.exists() else 0
    total = 0.0
    if out["substations_output_bytes"]:
        for el in ET.parse(subs).getroot().iter():
            v = el.get("totalEnergy") or el.get("energy")
            if v is not None and el.tag == "tractionSubstation":
                total += float(v)
        out["substations_total_energy"] = total
        out["substations_tags"] = sorted({el.tag for el in ET.parse(subs).getroot().iter()})
    if out["tripinfo_output_bytes"]:
        consumed = regen = 0.0
        for el in ET.parse(trips).getroot().iter("elechybrid"):
            consumed += float(el.get("totalEnergyConsumed", 0.0))
            regen += float(el.get("totalEnergyRegenerated", 0.0))
        out["elechybrid_total_consumed_wh"] = consumed
        out["elechybrid_total_regenerated_wh"] = regen
    return out
