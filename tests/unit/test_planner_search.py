"""Planning: most-likely plans, lazy expansion, statuses, agreement with a BFS oracle."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from planner_helpers import book, goal_reachable

from aprim.testing.strategies import missions
from planner.compiled import CompiledMission
from planner.model_graph import reachable_graph
from planner.search import Planner, PlanStatus, plan
from spec.loader import load_mission_text
from spec.model import Outcome, OutcomeRates
from spec.semantics import State

RISKY = """
mission: risky
vars:
  done: {type: bool, init: false, physical: true}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: GOAL, post: done, ok: 3, fail: 2,
     rates: {ok: 0.2, fail: 0.8}}
  - {id: 2, primitive: APPROACH, param: GOAL, post: done, ok: 3, fail: 4,
     rates: {ok: 0.99, fail: 0.01}}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
"""


def test_book_plan_is_the_nominal_sequence() -> None:
    result = plan(book())
    assert result.status is PlanStatus.FOUND
    assert result.rows == (0, 1, 2, 3, 4, 5, 6)
    assert all(s.outcome is Outcome.OK for s in result.steps)
    assert "GOAL" in result.render()


def test_most_likely_plan_beats_shortest() -> None:
    m = load_mission_text(RISKY)
    best = plan(m)
    assert [s.outcome for s in best.steps] == [Outcome.OK, Outcome.FAIL, Outcome.OK]
    assert math.isclose(best.probability, 0.8 * 0.99)
    # The same table without rates: the shortest plan wins.
    shortest = plan(m, rates={"MOVE_TO": OutcomeRates(1.0, 0.0, 0.0),
                              "APPROACH": OutcomeRates(1.0, 0.0, 0.0)})
    assert [s.outcome for s in shortest.steps] == [Outcome.OK, Outcome.OK]


def test_rates_override_changes_the_plan() -> None:
    m = load_mission_text(RISKY)
    r = plan(m, rates={"MOVE_TO": OutcomeRates(0.9, 0.1, 0.0)})
    assert [s.outcome for s in r.steps] == [Outcome.OK, Outcome.OK]
    assert math.isclose(r.probability, 0.9)


def test_no_plan_and_stuck_and_goal() -> None:
    m = book()
    c = CompiledMission(m)
    init = c.initial()
    # Row 9 (MOVE_TO START) only leads to GIVEUP.
    assert plan(m, State(9, init.values, init.spent)).status is PlanStatus.NO_PLAN
    # Row 5 needs 'holding': with the initial values its pre is false.
    stuck = plan(m, State(5, init.values, init.spent))
    assert stuck.status is PlanStatus.STUCK and "precondition" in stuck.reason
    at_goal = plan(m, State(7, init.values, init.spent))
    assert at_goal.found and at_goal.steps == ()


def test_expansion_is_lazy() -> None:
    m = book()
    p = Planner(m)
    assert p.plan(p.compiled.initial()).found
    full, _ = reachable_graph(p.compiled)
    assert p.graph.number_of_nodes() < full.number_of_nodes() / 10


def test_state_limit_gives_limit_status() -> None:
    m = book()
    p = Planner(m, max_states=3)
    assert p.plan(p.compiled.initial()).status is PlanStatus.LIMIT


@settings(max_examples=40, deadline=None)
@given(m=missions(), data=st.data())
def test_plan_found_iff_goal_reachable(m, data) -> None:  # type: ignore[no-untyped-def]
    c = CompiledMission(m)
    graph, _ = reachable_graph(c)
    states = sorted(graph.nodes, key=repr)
    state = data.draw(st.sampled_from(states))
    p = Planner(c)
    result = p.plan(state)
    reachable = goal_reachable(c.semantics, state)
    assert result.found == reachable, (result, state)
    if result.found:
        # The plan is a path of the model, step by step.
        cur = state
        for step in result.steps:
            assert step.row == cur.row
            nxt = [s.target for s in c.semantics.steps(cur) if s.outcome is step.outcome]
            assert nxt
            follow = [t for t in nxt if Planner(c).plan(t).found or
                      m.row(t.row).kind.value == "goal"]
            assert follow
            cur = follow[0]
    # A memoised answer equals a fresh one.
    assert p.plan(state) == Planner(c).plan(state)
