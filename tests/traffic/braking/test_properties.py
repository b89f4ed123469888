"""Properties over many random cases: scaling laws and agreement of the two methods."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from netsim.errors import InputError
from netsim.loading import parse_document, validate
from netsim.traffic.braking import BrakingCase, braking_interval, braking_simulation
from netsim.traffic.braking.case import check_case

from .conftest import base_case

cases = st.fixed_dictionaries(
    {
        "from_kmh": st.floats(20, 250),
        "to_kmh": st.floats(0, 15),
        "braking_ratio": st.floats(0.2, 1.2),
        "gradient_permille": st.floats(-40, 40),
        "rotating_mass_factor": st.floats(1.0, 1.3),
        "brake_type": st.sampled_from(["electropneumatic", "pneumatic"]),
    }
)


def _case(params: dict[str, object], **extra: object) -> BrakingCase | None:
    """A validated case, or None if the loader (rightly) refuses it."""
    doc = parse_document(json.dumps(base_case(**params, **extra)), "case")
    try:
        case = validate(BrakingCase, doc)
    except InputError:
        event("refused by validation")
        return None
    if check_case(case):
        event("refused by whole-case check")
        return None
    event("solved")
    return case


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases)
def test_simulation_and_fine_interval_agree(params: dict[str, object]) -> None:
    """Without preparation and with one ξ, the methods differ only by discretisation."""
    case = _case(params, xi=120.0, include_preparation=False, step_kmh=1.0, evaluate_at="mean")
    if case is None:
        return
    interval = braking_interval(case)
    simulated = braking_simulation(case)
    assert simulated.actual_distance_m == pytest.approx(interval.actual_distance_m, rel=2e-4)
    assert simulated.total_time_s == pytest.approx(interval.total_time_s, rel=2e-4)


@settings(max_examples=40, deadline=None)
@given(cases, st.floats(1.0, 1.3))
def test_interval_distance_is_proportional_to_rotating_mass_factor(
    params: dict[str, object], other: float
) -> None:
    """With ξ = 127/(1+γ) every interval scales with 1+γ; preparation does not depend on it."""
    case = _case(params)
    if case is None:
        return
    base = braking_interval(case)
    scaled = braking_interval(case.model_copy(update={"rotating_mass_factor": other}))
    ratio = other / case.rotating_mass_factor
    assert scaled.actual_distance_m == pytest.approx(base.actual_distance_m * ratio, rel=1e-12)
    assert scaled.preparation_distance_m == base.preparation_distance_m


@settings(max_examples=40, deadline=None)
@given(cases)
def test_more_brake_shorter_distance_steeper_descent_longer(params: dict[str, object]) -> None:
    case = _case(params)
    if case is None:
        return
    base = braking_interval(case)
    stronger = braking_interval(case.model_copy(update={"braking_ratio": case.braking_ratio * 1.1}))
    steeper_case = case.model_copy(update={"gradient_permille": case.gradient_permille - 2.0})
    assert stronger.actual_distance_m < base.actual_distance_m
    if case.gradient_permille <= 0:
        assert stronger.total_distance_m < base.total_distance_m
    # on a climb a stronger brake lengthens t_h = a − c·i/b_t (eq. 8), so at low speed the
    # total can grow: a property of the empirical formula (docs/braking.md)
    if not check_case(steeper_case):
        assert braking_interval(steeper_case).total_distance_m > base.total_distance_m
