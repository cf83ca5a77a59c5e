"""The counter quotient of the explicit engine is exact: it agrees with the plain product."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from aprim.testing.strategies import format_missions as missions
from proofs.explicit import check_explicit
from proofs.traces import replay
from spec.model import Mission

_SETTINGS = settings(max_examples=300, derandomize=True, database=None, deadline=None,
                     suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(missions(max_rows=6))
def test_quotient_agrees_with_the_product(mission: Mission) -> None:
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
