"""The counter quotient of the explicit engine is exact: it agrees with the plain product."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from tiers import examples

from aprim.testing.strategies import format_missions as missions
from proofs.engines.explicit import check_explicit
from proofs.evidence.traces import replay
from spec.model import Mission


@pytest.mark.parametrize("examples", examples(fast=40, full=300))
def test_quotient_agrees_with_the_product(examples: int) -> None:
    settings(max_examples=examples, derandomize=True, database=None, deadline=None,
             suppress_health_check=[HealthCheck.too_slow])(
        given(missions(max_rows=6))(_quotient_agrees))()


def _quotient_agrees(mission: Mission) -> None:
    plain = check_explicit(mission, quotient=False)
    quot = check_explicit(mission, quotient=True)
    assert plain.complete and quot.complete
    assert quot.states <= plain.states
    assert quot.warnings == plain.warnings
    for p, q in zip(plain.verdicts, quot.verdicts, strict=True):
        assert (p.obligation, p.status) == (q.obligation, q.status), (p.message, q.message)
        # Breadth-first: both report shortest counterexamples and witnesses.
        assert [len(t.steps) for t in p.traces if t.loop_start is None] == \
            [len(t.steps) for t in q.traces if t.loop_start is None]
        for trace in q.traces:
            assert replay(mission, trace) is None, trace.render()
