"""Property-based fuzzing of the three input formats through the real CLI (in-process).

Random mutations of every shipped scenario (and part), power snapshot (YAML and JSON)
and braking case must give a clean answer — exit 0 or 2 (``power solve`` also 1, not
converged), no traceback, no warning, no non-finite number in a good result — within
the harness's time limit. The CI run is short (profile ``ci``: a few examples per
format, about 30 s); ``scripts/fuzz.py`` runs thousands and reports.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.fuzz.harness import Target, copy_inputs, mutated_text, run_cli, targets, try_text

settings.register_profile(
    "ci",
    max_examples=12,
    deadline=10_000,  # ms: one CLI call; the harness's own limit (20 s) catches hangs
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,  # the same examples every run: CI failures reproduce
    database=None,
)
CI = settings.get_profile("ci")

TARGETS = targets()
FORMATS = ("scenario", "snapshot", "braking")


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    root = copy_inputs(tmp_path_factory.mktemp("fuzz"))
    for target in {t.main_file: t for t in TARGETS if not t.as_json}.values():
        # the unmutated file is valid (and any kernel compiles before the timed runs)
        outcome = run_cli((*target.command, str(root / target.main_file)))
        assert outcome.code == 0, outcome.err
    yield root


def test_every_format_has_targets() -> None:
    assert {t.format for t in TARGETS} == set(FORMATS)
    assert sum(t.format == "scenario" for t in TARGETS) >= 4


@pytest.mark.parametrize("fmt", FORMATS)
def test_mutated_inputs_get_a_clean_answer(fmt: str, inputs: Path) -> None:
    chosen = [t for t in TARGETS if t.format == fmt]

    @CI
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        target: Target = data.draw(st.sampled_from(chosen), label="target")
        text = data.draw(mutated_text(target), label="text")
        outcome = try_text(target, text, inputs)
        failure = outcome.failure(fmt)
        assert failure is None, f"{target.file} ({' '.join(outcome.argv)}): {failure}\n{text}"

    check()
