"""Storm (stormpy) on our PRISM exports agrees with ``proofs.check``: the adversarial MDP's
min/max reachability gives the same termination and reachability verdicts, on the shipped
missions (z3 engine) and on 200 random ones (explicit engine, which the differential test
holds equal to z3 on 500 more; z3 itself meets SPIN and cvc5 in ``test_crosscheck_spin``)."""

from __future__ import annotations

from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings

from aprim.testing.strategies import format_missions as missions
from proofs import check
from proofs.analysis.rates import parse_rates
from proofs.export.crosscheck import storm_analysis, storm_available, storm_verdicts
from spec.model import Mission
from tests.unit.crosscheck_helpers import proved, shipped

# an external tool: `make test` runs these, `make test-fast` skips them
pytestmark = [pytest.mark.crosscheck,
              pytest.mark.skipif(not storm_available(),
                                 reason="stormpy is not installed (pip install stormpy)")]


def _agree(mission: Mission, engine: str) -> tuple[bool, bool]:
    report = check(mission, engine=engine)
    storm = storm_verdicts(mission)
    assert storm.reachable == proved(report, "reachable"), storm
    assert storm.terminates == proved(report, "termination"), storm
    assert 0.0 <= storm.pmin_goal <= storm.pmax_goal <= 1.0
    assert storm.pmax_goal in (0.0, 1.0)  # no probabilities in the MDP: qualitative answers
    return storm.reachable, storm.terminates


def test_shipped_missions_agree() -> None:
    got = {m.name: _agree(m, "z3") for m in shipped()}
    assert got["book_fetch"] == (True, True)
    assert got["book_fetch_table1"] == (True, False)


def test_local_budget_reduction_keeps_verdicts() -> None:
    for m in shipped():
        full, local = storm_verdicts(m), storm_verdicts(m, local_budgets=True)
        assert (full.reachable, full.terminates) == (local.reachable, local.terminates)
        assert local.states <= full.states


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_symbolic_engine_agrees_with_the_sparse_one() -> None:
    """Storm's BDD engine (the bench's ``storm-dd``) gives the sparse engine's verdicts and
    state count, and the same DTMC numbers up to its iterative solver's precision."""
    rates = parse_rates("default: {ok: 0.8, fail: 0.15, giveup: 0.05}\n"
                        "durations: {MOVE_TO: 30, SEARCH: 5, APPROACH: 4, PICK_OUT: 6, "
                        "RELEASE: 3}\n")
    for m in shipped():
        sparse = storm_verdicts(m, local_budgets=True)
        dd = storm_verdicts(m, local_budgets=True, engine="dd")
        assert (dd.reachable, dd.terminates, dd.states) == \
            (sparse.reachable, sparse.terminates, sparse.states), m.name
        if m.name == "book_fetch":
            exact, _ = storm_analysis(m, rates, local_budgets=True)
            approx, states = storm_analysis(m, rates, local_budgets=True, engine="dd")
            assert states == sparse.states
            for k, v in exact.items():
                assert approx[k] == pytest.approx(v, rel=1e-4), k


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_random_missions_agree() -> None:
    seen: Counter[tuple[bool, bool]] = Counter()

    @settings(max_examples=200, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(missions(max_rows=5))
    def one(mission: Mission) -> None:
        verdicts = _agree(mission, "explicit")
        seen[verdicts] += 1
        reduced = storm_verdicts(mission, local_budgets=True)
        assert (reduced.reachable, reduced.terminates) == verdicts

    one()
    assert sum(seen.values()) >= 200
    # the sample must hold each kind of verdict, else agreement would say little
    assert {(True, True), (True, False), (False, False)} <= set(seen), seen
