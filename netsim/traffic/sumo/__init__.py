"""SUMO for netsim: network and demand files, and the traffic adapter (libsumo's only user).

::

    network = build_network(line, cache_dir=Path(".cache/sumo"))
    vehicles = write_routes(trips, network, line, rolling_stock, routes_path)
    traffic = SumoTraffic(network, routes_path, begin_s=..., end_s=..., step_s=...)
    events = traffic.step(); traffic.read(ids, track=..., chainage_m=..., ...)
"""

from netsim.traffic.sumo.adapter import SafetyCounters, StepEvents, SumoTraffic, Traffic
from netsim.traffic.sumo.fake import FakeTraffic
from netsim.traffic.sumo.geometry import EdgeSpan, StopPlace
from netsim.traffic.sumo.network import SumoNetwork, build_network
from netsim.traffic.sumo.routes import VehicleInfo, VehicleStop, trip_track, write_routes

__all__ = [
    "EdgeSpan",
    "FakeTraffic",
    "SafetyCounters",
    "StepEvents",
    "StopPlace",
    "SumoNetwork",
    "SumoTraffic",
    "Traffic",
    "VehicleInfo",
    "VehicleStop",
    "build_network",
    "trip_track",
    "write_routes",
]
