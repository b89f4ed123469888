"""The operating pieces (modes) of sources and trains, and the tolerances of their switches.

The rules that pick them are :mod:`netsim.power.rules`; the laws of each piece are
:mod:`netsim.power.laws` (which re-exports these names).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "DELIVERY_LIMIT_MODES",
    "IS_DELIVERY_LIMIT",
    "IS_LIMIT",
    "LIMIT_MODES",
    "MODE_TOL",
    "SOURCE_MODE_NAMES",
    "SOURCE_TOL",
    "S_BASE",
    "S_I_IN",
    "S_I_OUT",
    "S_OFF",
    "S_P_IN",
    "S_P_OUT",
    "S_REG_OUT",
    "T_AT_LIMIT",
    "T_FREE",
    "T_OFF",
    "T_UNFED",
    "on_delivery_limit",
    "on_limit",
]

# source modes
S_BASE = 0  # substation conducting; storage: Thevenin (passive) or charge regulation (converter)
S_OFF = 1  # diode blocking, converter idle, SOC limit reached
S_I_OUT = 2  # delivering at its current limit
S_I_IN = 3  # absorbing at its current limit
S_P_OUT = 4  # delivering at its power limit
S_P_IN = 5  # absorbing at its power limit
S_REG_OUT = 6  # converter discharge regulation (source of discharge_below_v)
#: the limit pieces (current and power limits, both directions)
LIMIT_MODES = (S_I_OUT, S_I_IN, S_P_OUT, S_P_IN)
SOURCE_MODE_NAMES = (
    "conducting",
    "off",
    "current_limit",
    "current_limit_in",
    "power_limit",
    "power_limit_in",
    "discharging",
)
#: the delivery-limit pieces (delivering at the current or the power limit)
DELIVERY_LIMIT_MODES = (S_I_OUT, S_P_OUT)
#: per source mode: whether it is a limit piece, a delivery-limit piece (index by the modes)
IS_LIMIT = np.isin(np.arange(len(SOURCE_MODE_NAMES)), LIMIT_MODES)
IS_DELIVERY_LIMIT = np.isin(np.arange(len(SOURCE_MODE_NAMES)), DELIVERY_LIMIT_MODES)


def on_limit(mode: Any) -> bool:
    """A source of ``mode`` (an integer array of source modes) on a limit piece (a table
    lookup: ``np.isin`` costs several microseconds on the few sources of a network)."""
    return bool(np.count_nonzero(IS_LIMIT[mode]))


def on_delivery_limit(mode: Any) -> bool:
    """A source of ``mode`` delivering at its current or power limit."""
    return bool(np.count_nonzero(IS_DELIVERY_LIMIT[mode]))


# train modes
T_FREE = 0  # constant power (with low-voltage limitation when consuming)
T_AT_LIMIT = 1  # regenerating at max voltage: the surplus is burned on board
T_OFF = 2  # all regeneration burned: the line is above max voltage without this train
T_UNFED = 3  # in a section without a source

#: relative tolerance of the mode switches (hysteresis against chattering)
MODE_TOL = 1e-10
#: source mode switches ignore currents below this fraction of the short-circuit current E/R
SOURCE_TOL = 1e-9
