"""``analyze``: exact absorbing-chain numbers that agree with Storm to 1e-9, an exact budget
reduction, worst cases that match Storm's Rmax and the planner's proved step bound, and
located errors for bad rates files."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aprim.testing.strategies import format_missions as missions
from planner.model_graph import model_facts
from proofs.analysis.markov import Analysis, analyze
from proofs.analysis.rates import Rates, parse_rates
from spec.errors import SpecError
from spec.model import Mission
from tests.unit.crosscheck_helpers import rates_for, shipped

try:
    from proofs.export.crosscheck import storm_analysis, storm_available, storm_longest_run
    HAVE_STORM = storm_available()
except ImportError:  # pragma: no cover - the module itself needs nothing optional
    HAVE_STORM = False

needs_storm = pytest.mark.skipif(not HAVE_STORM, reason="stormpy is not installed")
crosscheck = pytest.mark.crosscheck  # Storm: make test runs it, make test-fast skips it

BOOK_RATES = """\
default: {ok: 0.8, fail: 0.15, giveup: 0.05}
primitives:
  MOVE_TO: {ok: 0.9, fail: 0.09, giveup: 0.01}
durations: {MOVE_TO: 30, SEARCH: 5, APPROACH: 4, PICK_OUT: 6, RELEASE: 3}
"""


def _close(a: float, b: float) -> bool:
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


def _agree_with_storm(mission: Mission, rates: Rates) -> Analysis:
    a = analyze(mission, rates)
    storm, states = storm_analysis(mission, rates, with_time=a.expected_time is not None)
    got = {"p_goal": a.p_goal, "p_giveup": a.p_giveup, "p_stuck": a.p_stuck,
           "runs": a.expected_runs}
    if a.expected_time is not None:
        got["time"] = a.expected_time
    for key, value in got.items():
        assert _close(value, storm[key]), (key, value, storm[key])
    longest = storm_longest_run(mission)
    assert _close(a.longest_run, longest), (a.longest_run, longest)
    return a


@needs_storm
@crosscheck
def test_shipped_missions_agree_with_storm() -> None:
    rates = parse_rates(BOOK_RATES)
    for m in shipped():
        # durations may name only primitives the mission runs (a typo there is an error)
        used = {r.primitive for r in m.rows}
        durations = ", ".join(f"{p}: {d}" for p, d in (("MOVE_TO", 30), ("SEARCH", 5),
                                                       ("APPROACH", 4), ("PICK_OUT", 6),
                                                       ("RELEASE", 3)) if p in used)
        text = BOOK_RATES.replace(BOOK_RATES.splitlines()[-1], f"durations: {{{durations}}}")
        a = _agree_with_storm(m, parse_rates(text) if "MOVE_TO" in used else
                              parse_rates("default: {ok: 0.8, fail: 0.15, giveup: 0.05}\n"))
        assert math.isclose(a.p_goal + a.p_giveup + a.p_stuck + a.p_forever, 1.0)
    book = analyze(next(m for m in shipped() if m.name == "book_fetch"), rates)
    assert book.longest_run == 35 and book.shortest_goal_run == 7 and book.p_stuck == 0


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
@needs_storm
@crosscheck
def test_random_missions_agree_with_storm() -> None:
    kinds = {"forever": 0, "stuck": 0, "finite": 0}

    @settings(max_examples=200, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one(data: st.DataObject) -> None:
        mission = data.draw(missions(max_rows=5))
        rates = data.draw(rates_for(mission))
        a = _agree_with_storm(mission, rates)
        kinds["forever" if a.p_forever > 1e-12 else "finite"] += 1
        kinds["stuck"] += a.p_stuck > 0

    one()
    assert all(kinds.values()), kinds


@settings(max_examples=150, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))
@given(st.data())
def test_budget_reduction_is_exact(data: st.DataObject) -> None:
    mission = data.draw(missions(max_rows=5))
    rates = data.draw(rates_for(mission))
    a, b = analyze(mission, rates), analyze(mission, rates, reduce=False)
    assert a.states <= b.states
    for key in ("p_goal", "p_giveup", "p_stuck", "expected_runs", "longest_run",
                "shortest_goal_run"):
        x, y = getattr(a, key), getattr(b, key)
        assert (x is None and y is None) or _close(float(x), float(y)), key
    facts = model_facts(mission)
    if facts.complete and not facts.stuck:
        assert a.longest_run == (math.inf if facts.bound is None else facts.bound)
        assert (a.shortest_goal_run is not None) == facts.goal_reachable


def test_hand_computed_chain() -> None:
    """START -> A (ok 0.5 -> GOAL, fail 0.5 -> A, 2 retries, then GIVEUP)."""
    from spec.loader import load_mission_text
    m = load_mission_text("""\
mission: tiny
vars: {}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, ok: 2, fail: 1, retries: 2, rates: {ok: 0.5, fail: 0.5}, duration: 10}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
""", "tiny.yaml")
    a = analyze(m)
    assert a.p_goal == pytest.approx(1 - 0.5 ** 3, abs=1e-15)
    assert a.p_giveup == pytest.approx(0.5 ** 3, abs=1e-15)
    assert a.expected_runs == pytest.approx(1 + 1 + 0.5 + 0.25, abs=1e-14)
    assert a.expected_time == pytest.approx(10 * (1 + 0.5 + 0.25), abs=1e-12)
    assert a.longest_run == 4 and a.longest_time == 30 and a.shortest_goal_run == 2
    data = json.loads(a.to_json())
    assert data["p_goal"] == a.p_goal and data["longest_run"] == 4
    assert "P(GOAL)   = 0.875000000" in a.summary_text()


def test_unbounded_runs_are_inf() -> None:
    (m,) = [m for m in shipped() if m.name == "book_fetch_table1"]
    a = analyze(m, parse_rates("default: {ok: 0.5, fail: 0.5}"))
    assert math.isinf(a.longest_run)
    assert json.loads(a.to_json())["longest_run"] == "inf"
    assert a.expected_time is None and a.missing_durations  # no durations given
    assert a.p_stuck > 0  # row 10 CHANGE has no successor


def test_missing_rates_is_a_located_error() -> None:
    (m,) = [m for m in shipped() if m.name == "book_fetch"]
    with pytest.raises(SpecError) as e:
        analyze(m)
    assert "no outcome rates for row 1 (MOVE_TO(TARGET_POS))" in e.value.one_line()
    assert e.value.location.line > 0


@pytest.mark.parametrize(("text", "where", "message"), [
    ("default: {ok: 0.5, fail: 0.4}\n", "r.yaml:1:10: default", "sum to 0.9"),
    ("primitives:\n  MOVE_TO: {ok: 1.5}\n", "r.yaml:2:17: primitives.MOVE_TO.ok", "within 0..1"),
    ("primitives:\n  MOVE_TO: {ok: 1, maybe: 0}\n", "r.yaml:2:20: primitives.MOVE_TO.maybe",
     "unknown outcome"),
    ("rows:\n  x: {ok: 1}\n", "r.yaml:2:3: rows.x", "row id"),
    ("durations: {MOVE_TO: -3}\n", "r.yaml:1:22: durations.MOVE_TO", "negative"),
    ("kind: schedule\n", "r.yaml:1:7: kind", "kind 'rates'"),
    ("rate: {}\n", "r.yaml:1:1: rate", "unknown field"),
    ("default: [1, 2]\n", "r.yaml:1:10: default", "expected a mapping"),
])
def test_bad_rates_files(text: str, where: str, message: str) -> None:
    with pytest.raises(SpecError) as e:
        parse_rates(text, "r.yaml")
    line = e.value.one_line()
    assert line.startswith(where) and message in line, line


def test_rates_naming_unknown_rows_or_primitives() -> None:
    (m,) = [m for m in shipped() if m.name == "book_fetch"]
    for text, where in (("default: {ok: 1}\nprimitives:\n  FLY: {ok: 1}\n", "r.yaml:3:3"),
                        ("default: {ok: 1}\nrows:\n  99: {ok: 1}\n", "r.yaml:3:3")):
        with pytest.raises(SpecError) as e:
            analyze(m, parse_rates(text, "r.yaml"))
        assert e.value.one_line().startswith(where), e.value.one_line()


def test_precedence_rows_over_primitives_over_mission_over_default() -> None:
    (m,) = [m for m in shipped() if m.name == "book_fetch"]
    r = parse_rates("default: {ok: 0.1, fail: 0.9}\nprimitives:\n  MOVE_TO: {ok: 0.2, fail: 0.8}"
                    "\nrows:\n  1: {ok: 0.3, fail: 0.7}\n")
    assert r.for_row(m.row(1)).ok == 0.3
    assert r.for_row(m.row(5)).ok == 0.2
    assert r.for_row(m.row(2)).ok == 0.1
    assert r.weights(m.row(10)) == (1.0, 1.0, 1.0)  # CHANGE: a decision row
