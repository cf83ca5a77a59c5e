"""Unsat cores from suffix windows agree with the whole trace's core (issue #20).

The core of a long counterexample is looked for in the last 32 steps first, then 64, ...
(the window's first state free): planted cases at ~80 % depth of 200-row hard tables give
the same minimal core as the whole-trace search (``WINDOW`` past the trace's length), and a
core that needs ``init`` is still found (the window grows back to the start).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import proofs.engines.cores as cores
from proofs import check
from spec.loader import load_mission_text

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from hard_tables import hard_mission_text  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _cores(text: str) -> dict[str, tuple[str, ...]]:
    report = check(load_mission_text(text, "t.yaml"), validate=False)
    return {v.obligation: v.core for v in report.verdicts if v.status.value == "refuted"}


@pytest.mark.parametrize("case", ["stuck", "budget-refuted"])
def test_windowed_core_is_the_whole_trace_core(case: str, monkeypatch: pytest.MonkeyPatch
                                               ) -> None:
    text = hard_mission_text(200, 7, case)
    windowed = _cores(text)
    assert any(windowed.values()), windowed  # a real core to compare
    monkeypatch.setattr(cores, "WINDOW", 10**6)
    assert _cores(text) == windowed


def test_a_core_that_needs_init_grows_the_window_to_the_start(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # the book mission's "fail successor needs the post" mutant: the core starts at init
    book = (ROOT / "spec" / "missions" / "book_fetch.yaml").read_text()
    from tests.unit.test_proofs_mutations import MUTANTS
    text = MUTANTS["fail successor needs the post"][0]
    assert text != book
    monkeypatch.setattr(cores, "WINDOW", 1)  # force the doubling from a 1-step window
    got = _cores(text)
    assert ("init", "rows[0].frame", "rows[1].restore") in got.values(), got
