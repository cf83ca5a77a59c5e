"""Issue 8's planner side without a simulator: conformance of a run to the model, the Markov
prediction of the GOAL rate, counterexample files read back as outcome patterns, and Give up
recorded without the frame rule."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from backends.abstract_campaign import run_campaign
from campaigns.calibration import ObservedRates, predicted_goal_rate
from campaigns.fault_plans import Rates
from planner.compiled import CompiledMission
from planner.conformance import check_conformance
from planner.counterexample import load_counterexample
from planner.executor import RunStatus
from planner.monitor import Monitor
from spec.bundled import resolve_mission_path
from spec.errors import SpecError
from spec.loader import load_mission
from spec.model import Outcome

PRIMS = ("MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE")


def _book():  # type: ignore[no-untyped-def]
    return load_mission(resolve_mission_path("book_fetch"))


def test_an_abstract_run_conforms_and_a_doctored_one_does_not() -> None:
    m = _book()
    from backends.abstract_backend import BackendFactory
    from planner.executor import Executor

    ex = Executor(m, unverified=True)
    world = BackendFactory()(ex.compiled, Rates.failure(0.3), 4)
    r = ex.run(world, seed=4, record=True)
    assert check_conformance(m, r, delivered=True).ok
    if r.status is RunStatus.GOAL:
        assert not check_conformance(m, r, delivered=False).ok
    # A step whose after-state the model does not allow (SEARCH's Success moving the robot).
    k = next(i for i, s in enumerate(r.records) if s.primitive == "SEARCH")
    s = r.records[k]
    bad = dataclasses.replace(s, after=("goal",) + s.after[1:])
    doctored = dataclasses.replace(r, records=r.records[:k] + (bad,) + r.records[k + 1:])
    c = check_conformance(m, doctored)
    assert not c.ok and c.step == k, c.summary()


def test_giveup_is_recorded_not_held_to_the_frame_rule() -> None:
    m = _book()
    mon = Monitor(CompiledMission(m))
    before = ("shelf", False, False, False, 2)
    after = ("elsewhere", False, False, False, 2)
    checks, bad = mon.after(1, Outcome.GIVEUP, before, after)
    assert bad is None, checks
    giveup = next(c for c in checks if c.name == "giveup")
    assert "elsewhere" in giveup.message and "not held to the frame rule" in giveup.message


@pytest.mark.slow  # 2,000 abstract runs, for a 3.5-point agreement
def test_markov_prediction_matches_an_abstract_campaign() -> None:
    m = _book()
    rates = ObservedRates({}, {p: {"ok": 7, "fail": 3} for p in PRIMS}, {}, {})
    predicted = predicted_goal_rate(m, rates)
    observed = run_campaign(m, 2000, seed=2, fault_plan=Rates.failure(0.3))
    assert abs(predicted - observed.goal_rate) < 0.035, (predicted, observed.goal_rate)


def test_markov_prediction_at_the_extremes() -> None:
    m = _book()
    assert predicted_goal_rate(m, ObservedRates({}, {}, {}, {})) == pytest.approx(1.0)
    never = ObservedRates({}, {"SEARCH": {"fail": 1}}, {}, {})
    assert predicted_goal_rate(m, never) == pytest.approx(0.0)


def test_counterexamples_read_back_as_patterns(tmp_path: Path) -> None:
    from proofs import check, to_smtlib
    from proofs.report import write_out_dir

    m = load_mission(resolve_mission_path("book_fetch_table1"))
    write_out_dir(check(m), tmp_path, to_smtlib(m))
    stuck = load_counterexample(tmp_path / "counterexample-no-stuck-0.json", m)
    assert stuck.outcomes == ("ok", "fail") and stuck.loop_start is None and stuck.stuck
    lassos = [load_counterexample(p, m) for p in sorted(tmp_path.glob("counterexample-term*"))]
    move = next(c for c in lassos if c.outcomes == ("fail",))
    assert move.loop_start == 0 and move.step_limit() >= 4
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"mission": "other", "source": "x", "obligation": "t",
                               "trace": {"steps": []}}))
    with pytest.raises(SpecError, match="mission: a counterexample of 'other'"):
        load_counterexample(bad, m)
    bad.write_text("{not json")
    with pytest.raises(SpecError, match="bad.json:1:2"):
        load_counterexample(bad, m)
