"""The traffic simulator as the step loop sees it: SUMO (``SumoTraffic``) or its twin.

The interface is defined once, beside the only code that touches libsumo
(:mod:`netsim.traffic.sumo.adapter`); importing it does not load libsumo.
"""

from __future__ import annotations

from netsim.traffic.sumo.adapter import SafetyCounters, StepEvents, Traffic

__all__ = ["SafetyCounters", "StepEvents", "Traffic"]
