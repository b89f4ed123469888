"""The source-mode lookups (``modes.on_limit``, ``modes.on_delivery_limit``) against the mode
sets they stand for, for every source mode alone and mixed with others."""

from __future__ import annotations

import itertools

import numpy as np

from netsim.power import modes as M


def test_the_limit_lookups_follow_their_mode_sets() -> None:
    all_modes = range(len(M.SOURCE_MODE_NAMES))
    for m in all_modes:
        assert M.on_limit(np.array([m], np.int64)) == (m in M.LIMIT_MODES), m
        assert M.on_delivery_limit(np.array([m], np.int64)) == (m in (M.S_I_OUT, M.S_P_OUT)), m
    for a, b in itertools.product(all_modes, repeat=2):
        mode = np.array([M.S_BASE, a, M.S_OFF, b], np.int64)
        assert M.on_limit(mode) == (a in M.LIMIT_MODES or b in M.LIMIT_MODES)
        delivery = (M.S_I_OUT, M.S_P_OUT)
        assert M.on_delivery_limit(mode) == (a in delivery or b in delivery)
    assert not M.on_limit(np.zeros(0, np.int64))
    assert not M.on_delivery_limit(np.zeros(0, np.int64))
