"""The largest feasible load factor of a collapsing instant: the fold estimate and the search.

A collapse (the demand beyond the nose of the network's P-V curve) is answered with the
largest factor scaling the traction demand that still solves. The search narrows a bracket
by probes placed towards the fold; these tests check the estimate against the closed form
of one constant-power load behind a Thevenin source, and that the search reaches the
closed-form factor with far fewer solves than bisection alone (24 for its tolerance).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from netsim.power import activeset as A
from netsim.power import search_rule as SR
from netsim.power import solver as S
from netsim.power.search_rule import FACTOR_TOL
from netsim.power.snapshot import parse_snapshot, snapshot_tables
from netsim.power.solver import PowerSolver, compile_network
from tests.power.builders import line, solve_checked, sub, train

RHO = (0.034 + 0.011) / 1000.0  # catenary + rail, ohm per metre (builders' defaults)


def _thevenin_point(e: float, r: float, p: float, factor: float) -> tuple[float, float]:
    """(factor, train voltage) on the operated branch: u = (e + sqrt(e² - 4 r λ p)) / 2."""
    return factor, 0.5 * (e + math.sqrt(e * e - 4.0 * r * factor * p))


def _fold_estimate(points: list[tuple[float, float]]) -> float | None:
    """``search_rule.fold_estimate`` on (factor, voltage) points, NaN as None."""
    pf, ps = np.zeros(3), np.zeros(3)
    for k, (f, v) in enumerate(points[-3:]):
        pf[k], ps[k] = f, v
    top = SR.fold_estimate(pf, ps, min(len(points), 3))
    return None if np.isnan(top) else float(top)


def test_fold_estimate_is_exact_for_one_load_behind_a_thevenin_source() -> None:
    # λ p = u (e - u) / r is a parabola in u: three points on it give its peak exactly
    e, r, p = 3600.0, 1.5, 3.0e6
    exact = e * e / (4.0 * r * p)
    points = [_thevenin_point(e, r, p, f) for f in (0.0, 0.4, 0.55)]
    top = _fold_estimate(points)
    assert top is not None
    assert top == pytest.approx(exact, rel=1e-12)


def test_fold_estimate_needs_a_curve_towards_a_maximum() -> None:
    assert _fold_estimate([(0.0, 10.0), (0.5, 9.0)]) is None  # too few points
    assert _fold_estimate([(0.0, 10.0), (0.5, 9.0), (1.0, 8.0)]) is None  # a straight line
    # curving the other way (a minimum of the factor): no fold ahead
    assert _fold_estimate([(0.0, 10.0), (0.1, 9.0), (0.4, 8.0)]) is None
    assert _fold_estimate([(0.0, 10.0), (0.5, 10.0), (0.7, 9.0)]) is None  # repeated voltage


@pytest.mark.parametrize("method", ["sparse", "fast"])
@pytest.mark.parametrize("excess", [1.5, 1.02, 4.0])
def test_collapse_search_reaches_the_closed_form_in_few_solves(
    method: str, excess: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    x, e = 30000.0, 3600.0
    r = 0.08 + RHO * x
    p_max = e * e / (4.0 * r)
    machines: list[Any] = []  # the search's machine (its probes run in the kernel or Python)
    original = SR.start

    def kept(s0: float) -> Any:
        machines.append(original(s0))
        return machines[-1]

    monkeypatch.setattr(SR, "start", kept)
    _, res, _ = solve_checked(
        line(subs=[sub("S", 0.0)], trains=[train("A", x, excess * p_max)]), method
    )
    assert res.status == "voltage_collapse"
    assert res.max_load_factor == pytest.approx(1.0 / excess, abs=FACTOR_TOL)
    assert res.max_load_factor <= 1.0 / excess * (1.0 + 1e-12)  # a feasible point, never beyond
    assert np.all(np.isfinite(res.train_voltage_v))
    # the probes of the search: bisection alone takes 24 for this tolerance (each request
    # counts, the last one, which ends the search, too)
    ((si, _, _, _),) = machines
    assert 0 < si[SR.I_PROBES] - 1 <= 12, si


def test_a_lasting_collapse_is_searched_without_the_full_demand_newton(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """After a collapsed solve the next collapse is found by the load-factor search alone
    (no damped Newton at the full demand first), with the same closed-form factor; a
    demand that is feasible again is solved at the full demand (the search alone does not
    show it infeasible) and gets the operated branch's closed-form voltage."""
    from netsim.power.snapshot import parse_snapshot, snapshot_tables
    from netsim.power.solver import PowerSolver, compile_network

    x, e = 30000.0, 3600.0
    r = 0.08 + RHO * x
    p_max = e * e / (4.0 * r)
    full: list[float] = []  # active sets at the full demand
    original = A.ActiveSet.active_set

    def spy(
        self: A.ActiveSet, src: Any, tr: Any, warm: Any, scale: float = 1.0, **kw: Any
    ) -> A.Solved | None:
        if scale == 1.0:
            full.append(scale)
        return original(self, src, tr, warm, scale, **kw)

    monkeypatch.setattr(A.ActiveSet, "active_set", spy)
    net = compile_network(
        snapshot_tables(parse_snapshot(line(subs=[sub("S", 0.0)], trains=[train("A", x, 0.0)])))
    )
    solver = PowerSolver(net, method="fast")
    for k, excess in enumerate((1.5, 1.6, 1.4, 2.0, 0.9)):
        full.clear()
        res = solver.solve(
            np.zeros(1, np.int64), np.array([x]), np.array([excess * p_max]), max_voltage_v=3900.0
        )
        if excess > 1.0:
            assert res.status == "voltage_collapse"
            assert res.max_load_factor == pytest.approx(1.0 / excess, abs=FACTOR_TOL)
            assert res.max_load_factor <= 1.0 / excess * (1.0 + 1e-12)
            assert len(full) == (1 if k == 0 else 0), (k, full)
        else:
            assert res.status == "ok" and res.max_load_factor == 1.0
            u = 0.5 * (e + math.sqrt(e * e - 4.0 * r * excess * p_max))
            assert res.train_voltage_v[0] == pytest.approx(u, rel=1e-9)
            assert len(full) <= 1  # (none if the steady kernel solves it outright)


#: (train B's chainage, m; A's demand and B's, in units of A's P_max, a step each; the
#: trains' maximum voltage): two trains consuming (the kernel's loop runs each search to
#: its end); and B regenerating near the substation, at its maximum voltage with the diode
#: blocking at low factors, where the substation's mode changes between probes (the loop
#: hands such probes to Python and takes the machine back, about ten times a search)
SEARCHES = [
    (20000.0, [(1.2, 0.3), (1.3, 0.3), (1.25, 0.35), (1.4, 0.2)], 3900.0),
    (1000.0, [(1.6, -1.0), (1.7, -1.0), (1.65, -0.9)], 3620.0),
]


@pytest.mark.parametrize(("x_b", "steps", "v_max"), SEARCHES)
def test_the_kernel_drives_the_search_as_python_does(
    x_b: float, steps: list[tuple[float, float]], v_max: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``steady_search`` drives ``search_rule``'s machine with the kernel's probes: two trains
    collapsing for several steps give bit for bit the answers of the search driven from
    Python alone (the kernel's loop switched off), and the kernel's loop did probing."""
    x, e = 30000.0, 3600.0
    r = 0.08 + RHO * x
    p_max = e * e / (4.0 * r)
    net = compile_network(
        snapshot_tables(
            parse_snapshot(
                line(subs=[sub("S", 0.0)], trains=[train("A", x, 0.0), train("B", x_b, 0.0)])
            )
        )
    )

    def run() -> list[Any]:
        solver = PowerSolver(net, method="fast")
        out = []
        for a, b in steps:
            res = solver.solve(
                np.zeros(2, np.int64), np.array([x, x_b]), np.array([a * p_max, b * p_max]),
                max_voltage_v=v_max,
            )  # fmt: skip
            assert res.status == "voltage_collapse"
            out.append(res)
        return out

    solved = [0]
    original = S.steady_search

    def counting(*args: Any) -> Any:
        got = original(*args)
        if got is not None:
            solved[0] += got[1]
        return got

    monkeypatch.setattr(S, "steady_search", counting)
    kernel_driven = run()
    assert solved[0] >= 4 * len(steps)  # the kernel solved probes (about a dozen a step)
    monkeypatch.setattr(S, "steady_search", lambda *args: None)
    python_driven = run()
    for a, b in zip(kernel_driven, python_driven, strict=True):
        for f in dataclasses.fields(a):
            va, vb = getattr(a, f.name), getattr(b, f.name)
            assert np.array_equal(va, vb) if isinstance(va, np.ndarray) else va == vb, f.name
