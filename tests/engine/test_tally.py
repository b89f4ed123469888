"""The voltage excursions' tally (``netsim.engine.tally.tally_step``, which the fused step's
call and the engine's general path both make): a known sequence of pantograph voltages,
trains entering and leaving, gives the times and counts below Umin1 and above Umax2 worked
out by hand."""

from __future__ import annotations

import numpy as np

from netsim.engine.tally import tally_step

UMIN1, UMAX2 = 2000.0, 3900.0


def test_excursions_of_a_known_sequence() -> None:
    state = np.array([-np.inf, 0.0, 0.0])
    limits = np.array([UMIN1, UMAX2])
    seconds, counts, now = np.zeros((2, 3)), np.zeros((2, 3), np.int64), np.zeros((2, 3), bool)
    steps = [
        ([0, 1], [2500.0, 1900.0]),  # slot 1 below (its first)
        ([0, 1], [1950.0, 1800.0]),  # slot 0 below (its first), slot 1 still
        ([0, 1, 2], [2500.0, 1990.0, 4000.0]),  # slot 0's ends; slot 2 above (its first)
        ([1, 2], [2100.0, 3950.0]),  # slot 0 left; slot 1's ends; slot 2 still above
        ([1, 2], [1000.0, 3900.0]),  # slot 1's second; at Umax2 is not above: slot 2's ends
        ([2], [3901.0]),  # slot 1 left below (still in it); slot 2's second
        ([2], [2500.0]),  # slot 2's ends
    ]
    for act, v in steps:
        tally_step(np.array(act, np.intp), np.array(v), 2.0, state, limits, seconds, counts, now)
    np.testing.assert_array_equal(seconds[0], [2.0, 8.0, 0.0])  # steps below × 2 s
    np.testing.assert_array_equal(counts[0], [1, 2, 0])
    np.testing.assert_array_equal(seconds[1], [0.0, 0.0, 6.0])
    np.testing.assert_array_equal(counts[1], [0, 0, 2])
    assert state[0] == 4000.0  # the line's highest
    # slot 1 left in an excursion below: it is counted as in one until it runs inside again
    assert (state[1], state[2]) == (1.0, 0.0)
    np.testing.assert_array_equal(now, [[False, True, False], [False, False, False]])


def test_no_excursion_leaves_the_per_train_part_alone() -> None:
    state = np.array([-np.inf, 0.0, 0.0])
    limits = np.array([UMIN1, UMAX2])
    seconds, counts, now = np.zeros((2, 2)), np.zeros((2, 2), np.int64), np.zeros((2, 2), bool)
    for v in ([3000.0, 3600.0], [2000.0, 3900.0]):  # at the limits is inside them
        tally_step(np.array([0, 1], np.intp), np.array(v), 1.0, state, limits, seconds, counts, now)
    assert not seconds.any() and not counts.any() and not now.any()
    assert state[0] == 3900.0
