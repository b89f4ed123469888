"""The first red signal ahead under plain block signalling, against hand-worked cases.

Track 0 runs up with signals every 1000 m, track 1 down with the same signals; trains
100 m long."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.traffic.signals import AIM_SHORT_M, SignalTable, red_signal_ahead

SIGNALS = [float(x) for x in range(1000, 10000, 1000)]
TABLE = SignalTable.of([SIGNALS, SIGNALS])
L = 100.0


def _red(
    track: list[int], head: list[float], direction: list[float], on: list[bool] | None = None
) -> np.ndarray:
    n = len(track)
    return red_signal_ahead(
        TABLE,
        track=np.array(track, dtype=np.intp),
        head_m=np.array(head),
        direction=np.array(direction),
        length_m=np.full(n, L),
        on_track=np.ones(n, bool) if on is None else np.array(on),
    )


def test_a_follower_stops_before_the_block_its_leader_occupies() -> None:
    # leader's rear at 4950 (block 4000–5000): the follower at 1500 stops before 4000
    out = _red([0, 0], [5050.0, 1500.0], [1.0, 1.0])
    assert np.isnan(out[0])  # nothing ahead of the leader
    assert out[1] == 4000.0 - AIM_SHORT_M


def test_the_signal_clears_when_the_rear_passes_the_next_one() -> None:
    just_in = _red([0, 0], [5099.0, 1500.0], [1.0, 1.0])[1]  # rear at 4999: 4000 is red
    clear = _red([0, 0], [5101.0, 1500.0], [1.0, 1.0])[1]  # rear at 5001: 5000 is red
    assert (just_in, clear) == (4000.0 - AIM_SHORT_M, 5000.0 - AIM_SHORT_M)


def test_down_trains_look_towards_lower_chainage() -> None:
    # down leader at head 3050 (rear 3150, block 3000–4000 counted down from 4000)
    out = _red([1, 1], [3050.0, 8500.0], [-1.0, -1.0])
    assert out[1] == 4000.0 + AIM_SHORT_M
    assert np.isnan(out[0])


def test_other_tracks_and_turning_units_are_not_in_the_way() -> None:
    out = _red([0, 1], [5050.0, 1500.0], [1.0, 1.0])  # the "leader" is on track 1
    assert np.isnan(out).all()
    off = _red([0, 0], [5050.0, 1500.0], [1.0, 1.0], on=[False, True])
    assert np.isnan(off[1])  # a unit turning off SUMO's tracks occupies no block


def test_a_train_in_its_leaders_block_has_no_signal_target() -> None:
    # both in block 4000-5000 (after SUMO let it in behind): car following, no signal
    assert np.isnan(_red([0, 0], [4900.0, 4300.0], [1.0, 1.0])[1])


def test_a_train_standing_at_a_red_signal_keeps_it_as_its_target() -> None:
    stood = 4000.0 - AIM_SHORT_M
    assert _red([0, 0], [5050.0, stood], [1.0, 1.0])[1] == stood


def test_an_opposing_train_on_a_two_way_track_is_an_obstacle() -> None:
    # up train at 1500, down train on the same track with its head at 3600
    out = _red([0, 0], [1500.0, 3600.0], [1.0, -1.0])
    assert out[0] == 3000.0 - AIM_SHORT_M
    assert out[1] == 2000.0 + AIM_SHORT_M


@pytest.mark.parametrize("n", [0, 1])
def test_no_or_one_train(n: int) -> None:
    out = _red([0] * n, [500.0] * n, [1.0] * n)
    assert out.shape == (n,) and np.isnan(out).all()


def test_a_red_signal_is_a_target_only_within_reach() -> None:
    """Reach v²/(2·0.1) + 3·v·dt + 100 m: at 10 m/s 630 m, at 30 m/s 4690 m; the
    follower's red signal is 2500 m ahead."""
    n = 2
    args = {
        "track": np.zeros(n, dtype=np.intp),
        "head_m": np.array([5050.0, 1500.0]),
        "direction": np.ones(n),
        "length_m": np.full(n, L),
        "on_track": np.ones(n, bool),
    }
    slow = red_signal_ahead(TABLE, speed_m_per_s=np.array([0.0, 10.0]), **args)
    fast = red_signal_ahead(TABLE, speed_m_per_s=np.array([0.0, 30.0]), **args)
    assert np.isnan(slow[1]) and fast[1] == 4000.0 - AIM_SHORT_M
