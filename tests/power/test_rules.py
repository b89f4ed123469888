"""The active-set rules (``netsim/power/rules.py``), one case each, from their definitions:
which piece of its characteristic a source is on, how it steps between pieces, when a train
curtails, when a floating section wakes a source."""

from __future__ import annotations

import numpy as np

from netsim.power import laws as L
from netsim.power import rules

INF = np.inf


def sources(
    e: list[float],
    *,
    r: float = 0.1,
    converter: list[bool] | None = None,
    v_dis: list[float] | None = None,
    i_out: float = INF,
    i_in: float = INF,
    p_out: float = INF,
    p_in: float = INF,
    allow_in: bool = False,
    allow_out: bool = True,
) -> L.SourceParams:
    n = len(e)
    full = np.full
    return L.SourceParams(
        e_v=np.array(e), r_ohm=full(n, r),
        converter=np.array(converter if converter is not None else [False] * n),
        v_dis=np.array(v_dis if v_dis is not None else [0.0] * n),
        i_out=full(n, i_out), i_in=full(n, i_in), p_out=full(n, p_out), p_in=full(n, p_in),
        allow_in=full(n, allow_in), allow_out=full(n, allow_out),
    )  # fmt: skip


def modes(*m: int) -> np.ndarray:
    return np.array(m, np.int64)


def norton(sp: L.SourceParams, u: float, k: int = 0) -> float:
    """The current of source ``k`` conducting at ``u`` (consumer frame: < 0 delivering)."""
    return float((u - sp.e_v[k]) / sp.r_ohm[k])


def test_a_diode_blocks_reverse_current_and_conducts_below_its_no_load_voltage() -> None:
    sp = sources([3600.0, 3600.0])
    assert sp.simple
    # source 0 conducts at 3650 V (reverse current: it would absorb), source 1 is blocked
    # at 3500 V (below its no-load voltage: it would deliver)
    u = np.array([3650.0, 3500.0])
    i = np.array([norton(sp, 3650.0), 0.0])
    out = L.source_modes(sp, modes(L.S_BASE, L.S_OFF), u, i)
    assert out.tolist() == [L.S_OFF, L.S_BASE]
    # delivering below, blocked above: nothing changes
    u = np.array([3500.0, 3650.0])
    i = np.array([norton(sp, 3500.0), 0.0])
    changed, same = rules.source_modes(modes(L.S_BASE, L.S_OFF), u, i, sp.arrays, True)
    assert not changed and same.tolist() == [L.S_BASE, L.S_OFF]


def test_a_source_past_its_limits_is_on_the_limit_that_binds_first() -> None:
    # 1 kA or 2.5 MW: the power limit binds first at 3000 V (833 A) and at 3500 V (714 A)
    sp = sources([3600.0], i_out=1000.0, p_out=2.5e6)
    for u in (3000.0, 3500.0):
        i = np.array([norton(sp, u)])  # the Norton law asks more than either limit
        assert L.source_modes(sp, modes(L.S_BASE), np.array([u]), i).tolist() == [L.S_P_OUT]
    sp = sources([3600.0], i_out=1000.0, p_out=5.0e6)  # 1 kA binds first (1.47 kA at 5 MW)
    i = np.array([norton(sp, 3400.0)])  # 2 kA asked
    assert L.source_modes(sp, modes(L.S_BASE), np.array([3400.0]), i).tolist() == [L.S_I_OUT]


def test_a_mode_whose_law_gives_the_current_is_kept() -> None:
    """On its power limit at 3000 V a source carries -p/u; its piece there is the limit, and
    the current its law gives is the one solved: kept. Off by 1 A: re-selected."""
    sp = sources([3600.0], p_out=3.0e6)
    u = np.array([3000.0])
    i = np.array([-3.0e6 / 3000.0])
    assert L.source_modes(sp, modes(L.S_P_OUT), u, i).tolist() == [L.S_P_OUT]
    # conducting at the same voltage with its Norton current (6 kA, beyond the 1 kA that
    # 3 MW allow at 3000 V): the limit's law gives another current, so the limit it is
    i = np.array([norton(sp, 3000.0)])
    assert L.source_modes(sp, modes(L.S_BASE), u, i).tolist() == [L.S_P_OUT]


def test_a_substation_goes_from_delivering_to_absorbing_through_conducting() -> None:
    """A reversible substation at its delivery limit whose solution has it absorbing beyond
    its return limit passes through its conducting piece first (no jump over it)."""
    sp = sources([3600.0], i_out=1000.0, i_in=500.0, allow_in=True)
    u = np.array([3800.0])  # the Norton law absorbs 2 kA there, beyond the 500 A return limit
    i = np.array([-1000.0])  # delivering its 1 kA limit
    assert L.source_modes(sp, modes(L.S_I_OUT), u, i).tolist() == [L.S_BASE]
    assert L.source_modes(sp, modes(L.S_BASE), u, np.array([norton(sp, 3800.0)])).tolist() == [
        L.S_I_IN
    ]


def test_a_converter_steps_one_piece_at_a_time() -> None:
    """A storage converter charging above 800 V, discharging below 700 V, idle between: from
    charging to discharging it passes through idle."""
    sp = sources([800.0], converter=[True], v_dis=[700.0], allow_in=True)
    u = np.array([650.0])  # the discharging piece's voltage
    i = np.array([0.0])
    assert L.source_modes(sp, modes(L.S_BASE), u, i).tolist() == [L.S_OFF]
    assert L.source_modes(sp, modes(L.S_OFF), u, i).tolist() == [L.S_REG_OUT]
    assert L.source_modes(sp, modes(L.S_OFF), np.array([750.0]), i).tolist() == [L.S_OFF]


def test_a_regenerating_train_curtails_above_its_maximum_voltage_and_stops_when_it_can() -> None:
    vmax = np.full(4, 3900.0)
    p = np.array([-2.0e6, -2.0e6, -2.0e6, 3.0e6])
    mode = modes(L.T_FREE, L.T_AT_LIMIT, L.T_AT_LIMIT, L.T_AT_LIMIT)
    u = np.array([3950.0, 3900.0, 3900.0, 3500.0])
    # train 1 at its limit takes more than it offers (the line would accept it all): free;
    # train 2 at its limit draws current: off; train 3 consumes: free
    i = np.array([-2.0e6 / 3950.0, -2.1e6 / 3900.0, 10.0, 3.0e6 / 3500.0])
    out = L.train_modes(p, mode, u, i, vmax)
    assert out.tolist() == [L.T_AT_LIMIT, L.T_FREE, L.T_OFF, L.T_FREE]
    # nothing at a limit and no voltage above it: the modes themselves
    calm = modes(L.T_FREE, L.T_FREE)
    assert L.train_modes(p[:2], calm, np.full(2, 3800.0), i[:2], vmax[:2]).tolist() == [0, 0]


def _wake(
    src_mode: np.ndarray, tr_mode: np.ndarray, p: np.ndarray, *, force: bool = False
) -> tuple[bool, list[int]]:
    """Two substations (3650 and 3600 V) in section 0, one train in it."""
    sp = sources([3650.0, 3600.0])
    woke, out = rules.wake_floating(
        src_mode, np.zeros(2, np.int64), 1, sp.arrays, np.zeros(1, np.int64), tr_mode, p, force
    )
    return bool(woke), out.tolist()


def test_a_floating_section_with_demand_wakes_its_highest_no_load_source() -> None:
    off = modes(L.S_OFF, L.S_OFF)
    assert _wake(off, modes(L.T_FREE), np.array([1.0e6])) == (True, [L.S_BASE, L.S_OFF])
    # nothing sets the voltage of an idle section either
    assert _wake(off, modes(L.T_FREE), np.array([0.0])) == (True, [L.S_BASE, L.S_OFF])
    # a train held at its maximum voltage pins it; a braking train alone needs no source
    assert _wake(off, modes(L.T_AT_LIMIT), np.array([-1.0e6])) == (False, [L.S_OFF, L.S_OFF])
    assert _wake(off, modes(L.T_FREE), np.array([-1.0e6])) == (False, [L.S_OFF, L.S_OFF])
    assert _wake(off, modes(L.T_FREE), np.array([-1.0e6]), force=True)[0]
    # a conducting source holds the section
    assert _wake(modes(L.S_BASE, L.S_OFF), modes(L.T_FREE), np.array([1.0e6]))[0] is False


def test_locate_puts_a_train_at_a_node_within_a_millimetre() -> None:
    from netsim.power import compile_network
    from netsim.power.synthetic import multi_track_line
    from netsim.power.topology import POSITION_EPSILON_M, locate

    net = compile_network(multi_track_line(length_m=10_000.0, n_substations=3, n_posts=0))
    x0 = float(net.seg_x0[net.seg_first[0] + 1])  # the start of track 0's second segment
    assert net.seg_first[1] - net.seg_first[0] == 2 and x0 == 5000.0
    pos = np.array([x0 + 0.5 * POSITION_EPSILON_M, x0 - 0.5 * POSITION_EPSILON_M, x0 + 1.0])
    loc = locate(net, np.zeros(3, np.int64), pos)
    first = int(net.seg_first[0])
    assert loc.segment.tolist() == [first + 1, first, first + 1]
    assert loc.fraction[0] == 0.0 and loc.fraction[1] == 1.0 and 0.0 < loc.fraction[2] < 1.0
    assert loc.fed.all()
