"""z3 engine vs explicit engine on random missions: same statuses, real traces, valid proofs."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from tiers import examples

from aprim.testing.strategies import format_missions as missions
from proofs import VerdictStatus, check, recheck
from proofs.evidence.traces import replay
from spec.model import Mission


def _settings(examples: int) -> settings:
    return settings(max_examples=examples, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("examples", examples(fast=40, full=500))
def test_z3_agrees_with_explicit(examples: int) -> None:
    _settings(examples)(given(missions(max_rows=5))(_z3_agrees_with_explicit))()


def _z3_agrees_with_explicit(mission: Mission) -> None:
    z = check(mission, engine="z3")
    e = check(mission, engine="explicit")
    assert [v.obligation for v in z.verdicts] == [v.obligation for v in e.verdicts]
    for zv, ev in zip(z.verdicts, e.verdicts):
        assert ev.status is not VerdictStatus.UNKNOWN
        assert zv.status is ev.status, (zv.obligation, zv.message, ev.message)
        for trace in zv.traces + ev.traces:
            assert replay(mission, trace) is None, (zv.obligation, trace.render())
        if zv.status is VerdictStatus.PROVED and zv.certificate is not None:
            assert recheck(zv.certificate), zv.obligation
    assert set(z.warnings) <= set(e.warnings)


@pytest.mark.parametrize("examples", examples(fast=6, full=30))
def test_symbolic_path_agrees_with_explicit(examples: int) -> None:
    """The all-Spacer path (taken when the value graph is too big) agrees as well."""
    _settings(examples)(given(missions(max_rows=4))(_symbolic_agrees))()


def _symbolic_agrees(mission: Mission) -> None:
    import proofs.engines.z3_engine as engine

    saved = engine.MAX_VALUE_NODES
    engine.MAX_VALUE_NODES = 0
    try:
        z = check(mission, engine="z3")
    finally:
        engine.MAX_VALUE_NODES = saved
    e = check(mission, engine="explicit")
    for zv, ev in zip(z.verdicts, e.verdicts, strict=True):
        assert zv.status is ev.status, (zv.obligation, zv.message, ev.message)
        for trace in zv.traces:
            assert replay(mission, trace) is None, (zv.obligation, trace.render())


_VARIABLE_FREE = settings(max_examples=100, derandomize=True, database=None, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])


def _agree_without_unknown(mission: Mission, symbolic: bool) -> None:
    import proofs.engines.z3_engine as engine

    saved = engine.MAX_VALUE_NODES
    if symbolic:
        engine.MAX_VALUE_NODES = 0
    try:
        z = check(mission, engine="z3")
    finally:
        engine.MAX_VALUE_NODES = saved
    e = check(mission, engine="explicit")
    for zv, ev in zip(z.verdicts, e.verdicts, strict=True):
        assert zv.status is not VerdictStatus.UNKNOWN, (zv.obligation, zv.message)
        assert zv.status is ev.status, (zv.obligation, zv.message, ev.message)
        for trace in zv.traces:
            assert replay(mission, trace) is None, (zv.obligation, trace.render())
        if zv.status is VerdictStatus.PROVED and zv.certificate is not None:
            assert recheck(zv.certificate), zv.obligation


@pytest.mark.parametrize("examples", examples(fast=20, full=100))
def test_variable_free_missions_are_decided(examples: int) -> None:
    """Regression (#20 fix 3): with no variables every predicate is nullary, and Spacer folds
    the START fact (and others) out of the derivations it reports; the z3 engine must still
    decide every obligation, 0 UNKNOWN, in agreement with the explicit engine."""

    def decided(mission: Mission) -> None:
        assert not mission.variables
        _agree_without_unknown(mission, symbolic=False)

    _settings(examples)(given(missions(max_rows=4, max_vars=0, min_vars=0))(decided))()


@pytest.mark.slow
@_VARIABLE_FREE
@given(missions(max_rows=5, max_vars=0, min_vars=0))
def test_variable_free_missions_on_the_symbolic_path(mission: Mission) -> None:
    assert not mission.variables
    _agree_without_unknown(mission, symbolic=True)
