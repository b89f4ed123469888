"""The last-resort mode search: the pieces it tries and the states it accepts."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.power import laws as L
from netsim.power.mode_search import source_pieces
from netsim.power.snapshot import solve_snapshot_data
from tests.power.test_spice_netlist import line, sub, train

INF = np.inf


def params(**kw: object) -> L.SourceParams:
    base: dict[str, object] = dict(
        e_v=[3600.0], r_ohm=[0.1], converter=[False], v_dis=[0.0], i_out=[INF], i_in=[INF],
        p_out=[INF], p_in=[INF], allow_in=[False], allow_out=[True],
    )  # fmt: skip
    base.update(kw)
    return L.SourceParams(**{k: np.array(v) for k, v in base.items()})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kw", "expected"),
    [
        ({}, (L.S_BASE, L.S_OFF)),  # diode: conducting or blocking
        ({"allow_in": [True]}, (L.S_BASE,)),  # reversible: always conducting
        ({"i_out": [1000.0]}, (L.S_BASE, L.S_OFF, L.S_I_OUT)),
        # passive storage with both power limits, between its SOC limits
        ({"allow_in": [True], "p_out": [1e6], "p_in": [2e6]}, (L.S_BASE, L.S_P_OUT, L.S_P_IN)),
        # storage at its SOC minimum: may only charge, or stay idle
        ({"allow_in": [True], "allow_out": [False]}, (L.S_BASE, L.S_OFF)),
        # converter (or dead-band substation): idle, discharging, charging
        ({"converter": [True], "allow_in": [True]}, (L.S_OFF, L.S_REG_OUT, L.S_BASE)),
        (
            {"converter": [True], "allow_in": [True], "i_in": [300.0]},
            (L.S_OFF, L.S_REG_OUT, L.S_BASE, L.S_I_IN),
        ),
    ],
)
def test_source_pieces(kw: dict[str, object], expected: tuple[int, ...]) -> None:
    assert source_pieces(params(**kw), 0) == expected


def test_a_true_collapse_stays_a_collapse() -> None:
    # one train behind one source, no limitation: beyond E^2/4R no state of any piece exists,
    # so the search must not invent one (R = 0.1 + 10 km x 0.05 = 0.6 ohm, E = 3600 V:
    # at most 5.4 MW)
    data = line(substations=[sub("S", 0, 3600, 0.1)], trains=[train("A", 10e3, 6.0e6)],
                low_voltage_limitation=False)  # fmt: skip
    res = solve_snapshot_data(data)
    assert res["status"] == "voltage_collapse"
    assert res["max_load_factor"] == pytest.approx(3600.0**2 / (4 * 0.6) / 6.0e6, abs=1e-6)
