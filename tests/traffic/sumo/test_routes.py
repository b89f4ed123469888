"""The demand file: one vehicle per trip, stops, vTypes and the VehicleInfo netsim keeps."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from netsim.scenario.model import Scenario
from netsim.scenario.schedule import expand_trips
from netsim.traffic.sumo import SumoNetwork, trip_track, write_routes

pytestmark = pytest.mark.sumo


def test_tiny_routes(tiny: Scenario, tiny_network: SumoNetwork, tmp_path: Path) -> None:
    trips = expand_trips(tiny.timetable, tiny.line)
    path = tmp_path / "tiny.rou.xml"
    vehicles = write_routes(trips, tiny_network, tiny.line, tiny.rolling_stock, path)
    assert [trip_track(t, tiny.line) for t in trips] == [0, 1]
    up, down = vehicles["T101"], vehicles["T202"]
    assert (up.track, up.direction, down.track, down.direction) == (0, 1, 1, -1)
    assert [(s.station, s.chainage_m) for s in up.stops] == [("ALPHA", 400.0), ("BETA", 9800.0)]
    assert up.stops[0].departure_s == 8 * 3600 + 60 and up.stops[0].arrival_s is None
    assert up.stops[-1].arrival_s == tiny.timetable.services[0].stops[-1].arrival
    assert up.stops[-1].departure_s is None
    root = ET.parse(path).getroot()
    (vtype,) = root.iter("vType")
    assert vtype.get("length") == "105" and vtype.get("mass") == "200000"
    # decel: max(emergency 1.2, 1.5 × service 0.7 = 1.05) so SUMO never brakes before netsim
    assert vtype.get("decel") == "1.2" and vtype.get("vClass") == "rail_electric"
    veh = {v.get("id"): v for v in root.iter("vehicle")}
    assert veh["T101"].get("depart") == "28860"
    (route,) = veh["T101"].iter("route")
    assert route.get("edges", "").split() == list(tiny_network.routes[0, 1])
    stops = list(veh["T202"].iter("stop"))
    assert [s.get("trainStop") for s in stops] == [tiny_network.stop_id("ALPHA", "2")]
