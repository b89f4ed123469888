"""The slot table: trains enter and leave by id, slots stay theirs."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.engine.slots import TrainSlots


def test_enter_and_leave_keep_each_train_in_its_slot() -> None:
    slots = TrainSlots(["A", "B", "C", "D"])
    assert slots.active.size == 0
    slots.enter(["C", "A"])
    assert list(slots.active) == [0, 2] and slots.active_ids == ["A", "C"]
    v = slots.version
    slots.leave(["A"])
    slots.enter(["D"])
    assert list(slots.active) == [2, 3] and slots.active_ids == ["C", "D"]
    assert slots.version == v + 2
    assert slots.finished.tolist() == [True, False, False, False]
    assert slots.slot_of["D"] == 3  # a train's slot never moves


def test_bad_ids_are_refused() -> None:
    slots = TrainSlots(["A", "B"])
    with pytest.raises(ValueError, match="unknown train id 'Z'"):
        slots.enter(["Z"])
    slots.enter(["A"])
    with pytest.raises(ValueError, match="entered twice"):
        slots.enter(["A"])
    with pytest.raises(ValueError, match="unique"):
        TrainSlots(["A", "A"])
    assert np.array_equal(slots.active, [0])
