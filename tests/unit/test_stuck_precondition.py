"""A state whose row's ``pre`` is false is stuck and has no successors (issue #20, fix 5).

One bug, one story: in a mission whose first action row cannot start, no run reaches GOAL, the
stuck row is reported (at its ``pre``), and no witness runs on through the false
precondition — in the semantics, both engines, the planner's search and the SPIN and PRISM
exports alike. The control is the same mission with the precondition made true at START.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from proofs import VerdictStatus, check
from proofs.evidence.traces import replay
from proofs.export.crosscheck import spin_available, spin_check, storm_available, storm_verdicts
from proofs.export.prism import to_prism
from spec.loader import load_mission_text
from spec.model import Mission
from spec.semantics import Semantics

BUGGY = """\
mission: cannot_start
vars:
  holding: {type: bool, init: false, physical: true}
  at: {type: enum, values: [start, shelf], init: start, physical: true}
goal: at == shelf
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: PICK_OUT, pre: holding, post: holding, ok: 2, fail: 4}
  - {id: 2, primitive: MOVE_TO, post: at == shelf, ok: 3, fail: 4}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
"""
CONTROL = BUGGY.replace("pre: holding,", "pre: not holding,")


def _mission(text: str) -> Mission:
    return load_mission_text(text, "cannot_start.yaml")


def _status(mission: Mission, engine: str) -> dict[str, VerdictStatus]:
    return {v.obligation: v.status for v in check(mission, engine=engine).verdicts}


def test_the_semantics_gives_a_false_pre_no_successors() -> None:
    sem = Semantics(_mission(BUGGY))
    (step,) = list(sem.steps(sem.initial()))
    assert step.target.row == 1
    assert list(sem.steps(step.target)) == []
    why = sem.stuck(step.target)
    assert why is not None and why.kind == "pre"


@pytest.mark.parametrize("engine", ["z3", "explicit"])
def test_first_action_row_that_cannot_start(engine: str) -> None:
    mission = _mission(BUGGY)
    report = check(mission, engine=engine)
    got = {v.obligation: v for v in report.verdicts}
    assert got["reachable"].status is VerdictStatus.REFUTED, got["reachable"].message
    assert not got["reachable"].traces  # no GOAL witness through the false pre
    stuck = got["no-stuck"]
    assert stuck.status is VerdictStatus.REFUTED
    (trace,) = stuck.traces
    assert [s.row for s in trace.steps] == [0, 1]
    assert trace.stuck is not None and "precondition of row 1" in trace.stuck
    row1 = mission.row(1)
    assert row1.pre is not None and stuck.location == row1.pre.loc
    assert replay(mission, trace) is None
    assert got["termination"].status is VerdictStatus.REFUTED
    # judged on the runs that can happen: no GOAL is reachable, so the goal holds vacuously
    assert got["goal"].status is VerdictStatus.PROVED
    for v in report.verdicts:
        for t in v.traces:
            assert all(s.row != 2 for s in t.steps), (v.obligation, t.render())
    assert report.exit_code() == 1


@pytest.mark.parametrize("engine", ["z3", "explicit"])
def test_control_with_a_true_pre_proves(engine: str) -> None:
    assert set(_status(_mission(CONTROL), engine).values()) == {VerdictStatus.PROVED}


def test_symbolic_path_agrees() -> None:
    import proofs.engines.z3_engine as z3_engine

    saved = z3_engine.MAX_VALUE_NODES
    z3_engine.MAX_VALUE_NODES = 0
    try:
        got = _status(_mission(BUGGY), "z3")
    finally:
        z3_engine.MAX_VALUE_NODES = saved
    assert got == _status(_mission(BUGGY), "explicit")


def test_prism_export_has_no_move_out_of_a_false_pre() -> None:
    text = to_prism(_mission(BUGGY))
    row1 = [line for line in text.splitlines() if "row=1 &" in line and "->" in line]
    assert row1 and all("holding" in line for line in row1), row1


@pytest.mark.slow
@pytest.mark.skipif(not storm_available(), reason="stormpy is not installed")
def test_storm_on_the_prism_export_agrees() -> None:
    buggy, control = storm_verdicts(_mission(BUGGY)), storm_verdicts(_mission(CONTROL))
    assert (buggy.reachable, buggy.terminates) == (False, False)
    assert (control.reachable, control.terminates) == (True, True)


@pytest.mark.slow
@pytest.mark.skipif(not spin_available(), reason="SPIN needs 'spin' and 'gcc'")
def test_spin_on_the_promela_export_agrees(tmp_path: Path) -> None:
    (tmp_path / "b").mkdir()
    (tmp_path / "c").mkdir()
    buggy = spin_check(_mission(BUGGY), tmp_path / "b")
    control = spin_check(_mission(CONTROL), tmp_path / "c")
    assert (buggy.reachable, buggy.terminates) == (False, False)
    assert (control.reachable, control.terminates) == (True, True)
