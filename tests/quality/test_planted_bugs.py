"""Campaigns must find planted bugs and shrink each to a handful of steps.

Each bug gets a control: the same campaign without the bug finds nothing, so these tests can
fail in both directions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))

from planner_helpers import book, book_without_budget, oracle_checker  # noqa: E402

from backends.abstract_backend import AbstractPrimitive, abstract_backend  # noqa: E402
from backends.abstract_campaign import run_campaign  # noqa: E402
from backends.abstract_run import run_abstract  # noqa: E402
from campaigns.fault_plans import RandomSchedules, Rates, parse_schedule  # noqa: E402
from campaigns.summary import CampaignResult  # noqa: E402
from planner.executor import RunStatus  # noqa: E402
from planner.verification import verify  # noqa: E402
from primitives.base import Status  # noqa: E402

RUNS = 400


class ForgetfulMoveTo(AbstractPrimitive):
    """The restore step was forgotten: a failed MOVE_TO leaves the robot where it got to."""

    def restore(self) -> None:
        pass


class LyingPickOut(AbstractPrimitive):
    """Reports Success but never closes the hand (post says ``holding``)."""

    def step(self) -> Status:
        status = super().step()
        if status is Status.SUCCESS:
            b = self.backend
            b.set_physical_part([False if n == "holding" else v
                                 for n, v in zip(b.compiled.physical_names, b.physical)])
        return status


def _only_failure(r: CampaignResult, status: str, check: str) -> None:
    assert r.violations > 0, r.summary_text()
    kinds = {(f.status, f.check) for f in r.failures}
    assert (status, check) in kinds, kinds


def _replays(r: CampaignResult, mission, backend) -> None:  # type: ignore[no-untyped-def]
    """The printed schedule + seed reproduces the failure."""
    for f in r.failures:
        run = run_abstract(mission, seed=f.seed, fault_plan=parse_schedule(
            ",".join(o.value for o in f.schedule)), backend=backend,
            verification=verify(mission, unverified=True), step_limit=r.step_limit)
        assert run.result.status.value == f.status
        assert run.result.steps == f.steps


def test_control_faithful_backend_finds_nothing() -> None:
    r = run_campaign(book(), RUNS, seed=11, checker=oracle_checker)
    assert r.violations == 0 and r.failures == ()


def test_executor_that_forgets_to_restore_is_found_and_shrunk() -> None:
    backend = abstract_backend(MOVE_TO=ForgetfulMoveTo)
    r = run_campaign(book(), RUNS, seed=11, checker=oracle_checker, backend=backend)
    _only_failure(r, "violation", "restore")
    restores = [f for f in r.failures if f.check == "restore"]
    assert {f.row for f in restores} == {1, 5, 9}        # every MOVE_TO row
    # Row 9 is only reached after a RELEASE fail or three failed SEARCHes: 8+ steps at best.
    assert all(f.steps <= 13 and len(f.schedule) <= 3 for f in restores), restores
    f = min(restores, key=lambda f: f.steps)
    assert f.row == 1 and f.steps == 2 and f.schedule == parse_schedule("fail").outcomes
    assert "--replay-schedule" in f.command and f"--seed {f.seed}" in f.command
    _replays(r, book(), backend)


def test_primitive_that_lies_about_its_post_is_found_and_shrunk() -> None:
    backend = abstract_backend(PICK_OUT=LyingPickOut)
    r = run_campaign(book(), RUNS, seed=12, checker=oracle_checker, backend=backend)
    _only_failure(r, "violation", "post")
    f = next(f for f in r.failures if f.check == "post")
    assert f.row == 4 and f.steps <= 5 and f.schedule == (parse_schedule("ok").outcomes)
    assert f.original_steps >= f.steps
    _replays(r, book(), backend)


def test_mission_whose_budget_was_removed_is_refused_then_found_unverified() -> None:
    m = book_without_budget(1)
    refused = run_campaign(m, RUNS, seed=13, checker=oracle_checker)
    assert refused.refused and "termination" in refused.verification
    r = run_campaign(m, RUNS, seed=13, unverified=True, step_limit=100,
                     fault_plan=RandomSchedules(6))
    _only_failure(r, "step-limit", "")
    f = next(f for f in r.failures if f.status == RunStatus.STEP_LIMIT.value)
    assert f.schedule == parse_schedule("fail").outcomes, f     # MOVE_TO fails forever
    assert "--unverified" in f.command
    _replays(r, m, None)


@pytest.mark.parametrize("plan", [Rates.failure(0.3), RandomSchedules(6)])
def test_control_budgeted_mission_has_no_step_limit_runs(plan) -> None:  # type: ignore
    r = run_campaign(book(), RUNS, seed=13, checker=oracle_checker, fault_plan=plan)
    assert r.count(RunStatus.STEP_LIMIT) == 0 and r.violations == 0
