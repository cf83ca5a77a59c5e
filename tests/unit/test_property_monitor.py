"""Run-time monitoring of temporal obligations (issue 14): a campaign on a mission with a
violated safety property finds it, counts it per property (JSON, JUnit), shrinks it and prints
a replay command that reproduces it; the repaired book mission is the control."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from backends.abstract_campaign import replay_schedule, run_campaign
from campaigns.fault_plans import parse_schedule
from planner.executor import RunStatus
from planner.property_monitor import PropertyMonitor
from spec.loader import load_mission_text
from spec.model import Outcome
from spec.semantics import State
from tests.unit.property_helpers import book

PLANTED = """\
mission: search_while_holding
description: MOVE_TO(GOAL) fails back to SEARCH with the book in the hand (planted bug)
vars:
  at:      {type: enum, values: [start, shelf, goal], init: start, physical: true}
  holding: {type: bool, init: false, physical: true}
  located: {type: bool, init: false}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: TARGET_POS, post: at == shelf, ok: 2, fail: 1, retries: 2}
  - {id: 2, primitive: SEARCH, param: TARGET, post: located, ok: 3, fail: 8}
  - {id: 3, primitive: PICK_OUT, param: TARGET, post: holding, ok: 5, fail: 8}
  - {id: 5, primitive: MOVE_TO, param: GOAL, post: at == goal, ok: 6, fail: 2}
  - {id: 6, primitive: RELEASE, param: TARGET, post: not holding, ok: 7, fail: 8}
  - {id: 7, primitive: GOAL}
  - {id: 8, primitive: GIVEUP}
properties:
  search_never_holding: absence(primitive == SEARCH and holding)
  ends_at_goal: eventually primitive == GOAL
"""


def test_campaign_finds_counts_shrinks_and_replays_a_property_violation(tmp_path: Path) -> None:
    path = tmp_path / "planted.yaml"
    path.write_text(PLANTED)
    mission = load_mission_text(PLANTED, str(path))
    result = run_campaign(mission, 200, seed=1, unverified=True)
    counts = result.property_violations
    assert result.count(RunStatus.GOAL) > 0  # control: runs without the bug path pass
    assert counts.get("property:search_never_holding", 0) > 0
    assert result.to_dict()["property_violations"] == counts
    assert "temporal obligation property:search_never_holding" in result.to_junit()
    f = next(x for x in result.failures if x.check == "property:search_never_holding")
    assert f.steps <= f.original_steps and "--replay-schedule" in f.command
    assert "planted.yaml:" in f.reason and "properties.search_never_holding" in f.reason
    args = shlex.split(f.command)
    schedule = args[args.index("--replay-schedule") + 1]
    seed = int(args[args.index("--seed") + 1])
    again = replay_schedule(mission, parse_schedule(schedule), seed, unverified=True)
    assert again.result.status is RunStatus.VIOLATION
    assert again.result.violation is not None
    assert again.result.violation.check == "property:search_never_holding"


@pytest.mark.slow
def test_the_repaired_book_mission_has_no_property_violations() -> None:
    result = run_campaign(book(), 40, seed=3)
    assert result.verified and result.property_violations == {}
    assert result.count(RunStatus.VIOLATION) == 0


def test_liveness_is_judged_when_the_run_ends() -> None:
    mission = load_mission_text(PLANTED, "planted.yaml")
    mon = PropertyMonitor(mission)
    values = tuple(v.init for v in mission.variables)
    assert mon.start(State(0, values, (0,))) is None
    assert mon.step(State(1, values, (0,)), Outcome.OK) is None
    assert mon.step(State(8, values, (0,)), Outcome.GIVEUP) is None  # not yet: the run may go on
    end = mon.finish(State(8, values, (0,)))
    assert end is not None and end.obligation == "property:ends_at_goal"
    mon.start(State(0, values, (0,)))
    mon.step(State(7, values, (0,)), Outcome.OK)
    assert mon.finish(State(7, values, (0,))) is None
