"""Numbers for people (netsim.text): never a negative zero, signed where asked."""

from __future__ import annotations

import pytest

from netsim.text import fixed


def test_grouped_thousands_and_no_signed_zero() -> None:
    assert fixed(40221.94, 1, grouping=True) == "40,221.9"
    assert fixed(-0.04, 1, grouping=True) == "0.0"  # the run's "balance error -0.0"
    assert fixed(-12345.67, 1, grouping=True) == "-12,345.7"


@pytest.mark.parametrize(
    ("value", "decimals", "sign", "text"),
    [
        (-0.0, 1, False, "0.0"),
        (-0.04, 1, False, "0.0"),
        (-0.06, 1, False, "-0.1"),
        (0.04, 1, False, "0.0"),
        (-1e-9, 3, False, "0.000"),
        (-1e-9, 3, True, "0.000"),  # a difference that rounds to zero: no sign either way
        (1e-9, 3, True, "0.000"),
        (0.0006, 3, True, "+0.001"),
        (-2.5, 2, True, "-2.50"),
    ],
)
def test_fixed_never_prints_a_signed_zero(
    value: float, decimals: int, sign: bool, text: str
) -> None:
    assert fixed(value, decimals, sign=sign) == text
