"""The executor: following edges, budgets, give up, step limit, monitoring, verification."""

from __future__ import annotations

from collections.abc import Mapping

import pytest
from planner_helpers import book, book_without_budget, oracle_checker

from backends.abstract_backend import AbstractBackend, AbstractPrimitive, abstract_backend
from backends.abstract_run import run_abstract
from campaigns.fault_plans import Rates, Schedule, parse_schedule
from planner.compiled import CompiledMission, Edge
from planner.executor import Executor, RunStatus, execute
from planner.registry import Registry
from planner.search import PlanStatus
from planner.verification import Verification, verify
from primitives.base import Call, PrimitiveResult, Status
from proofs.verdict import CheckReport, Verdict, VerdictStatus
from spec.errors import SpecError
from spec.expr import Value
from spec.model import Outcome

TRUSTED = Verification.trusted()


def run(schedule: str, mission=None, **kw):  # type: ignore[no-untyped-def]
    m = mission or book()
    return run_abstract(m, fault_plan=parse_schedule(schedule), verification=kw.pop(
        "verification", TRUSTED), trace_path=None, **kw)


def test_all_ok_reaches_goal_in_seven_steps() -> None:
    r = run("ok")
    assert r.result.status is RunStatus.GOAL and r.result.steps == 7
    assert r.result.plan is not None and r.result.plan.rows == (0, 1, 2, 3, 4, 5, 6)


def test_records_follow_the_table() -> None:
    m = book()
    ex = Executor(m, verification=TRUSTED)
    world = AbstractBackend(ex.compiled, parse_schedule("ok,fail,ok"), 0)
    r = ex.run(world, record=True)
    rows = [(s.row, s.outcome.value, s.next_row) for s in r.records]
    # START (decided), MOVE_TO ok, SEARCH fail -> CHANGE -> MOVE_TO ...
    assert rows[:4] == [(0, "ok", 1), (1, "ok", 2), (2, "fail", 10), (10, "ok", 1)]
    fail_step = r.records[2]
    assert fail_step.replan is not None and fail_step.replan.found
    assert fail_step.replan.rows[0] == 10
    assert r.status is RunStatus.GOAL


def test_budget_exhaustion_goes_to_exhausted_successor() -> None:
    r = run("fail,fail,fail,fail")
    res = r.result
    assert res.status is RunStatus.GIVEUP
    assert Edge(1, "exhausted", 8) in res.edges
    assert res.steps == 5  # START + 4 x MOVE_TO


def test_giveup_stops() -> None:
    r = run("giveup")
    assert r.result.status is RunStatus.GIVEUP and r.result.steps == 2


def test_step_limit_on_a_mission_without_budget() -> None:
    m = book_without_budget(1)
    r = run("fail", mission=m, verification=verify(m, unverified=True), step_limit=50)
    assert r.result.status is RunStatus.STEP_LIMIT and r.result.steps == 50
    assert "step limit 50" in r.result.reason and not r.result.verified


def test_default_step_limit_is_the_model_bound() -> None:
    ex = Executor(book(), verification=TRUSTED)
    assert ex.step_limit == 35  # issue 14: RELEASE retries twice, then row 11 puts down


def test_refused_when_a_verdict_is_not_proved() -> None:
    m = book()

    def refuting(mission):  # type: ignore[no-untyped-def]
        good = oracle_checker(mission)
        bad = Verdict("termination", VerdictStatus.REFUTED, "rows 1->1 repeat forever", mission.loc,
                      "test")
        return CheckReport(mission, good.verdicts + (bad,), "test")

    r = execute(m, AbstractBackend(CompiledMission(m), Rates.failure(0.3), 0), checker=refuting)
    assert r.status is RunStatus.REFUSED and r.steps == 0
    assert "termination" in r.reason and "REFUTED" in r.reason
    v = verify(m, checker=refuting)
    assert not v.allowed and v.failed == ("termination",) and v.exit_code == 1


def test_verified_with_a_real_checker() -> None:
    m = book()
    r = execute(m, AbstractBackend(CompiledMission(m), Rates.failure(0.3), 1),
                checker=oracle_checker)
    assert r.verified and r.ok


def test_unproved_mission_refused_by_real_checker_and_run_unverified() -> None:
    m = book_without_budget(1)
    v = verify(m, checker=oracle_checker)
    assert not v.allowed and "termination" in v.reason
    r = execute(m, AbstractBackend(CompiledMission(m), Rates.failure(0.3), 1), unverified=True,
                step_limit=200)
    assert r.status is not RunStatus.REFUSED and not r.verified


class LyingApproach(AbstractPrimitive):
    """Reports Success without getting near."""

    def step(self) -> Status:
        status = super().step()
        if status is Status.SUCCESS:
            b = self.backend
            b.set_physical_part([False if n == "near" else v
                                 for n, v in zip(b.compiled.physical_names, b.physical)])
        return status


class ForgetfulMoveTo(AbstractPrimitive):
    def restore(self) -> None:
        pass


def test_monitor_catches_a_lying_post() -> None:
    r = run("ok", backend=abstract_backend(APPROACH=LyingApproach))
    v = r.result.violation
    assert r.result.status is RunStatus.VIOLATION and v is not None
    assert v.check == "post" and v.row == 3 and "near" in v.message


def test_monitor_catches_a_missing_restore() -> None:
    r = run("fail", backend=abstract_backend(MOVE_TO=ForgetfulMoveTo))
    assert r.result.status is RunStatus.VIOLATION and r.result.steps == 2
    assert r.result.violation is not None and r.result.violation.check == "restore"
    assert "at" in r.result.violation.message


def test_faithful_backend_never_violates() -> None:
    m = book()
    ex = Executor(m, verification=TRUSTED)
    for seed in range(300):
        world = AbstractBackend(ex.compiled, Rates.failure(0.5, 0.05), seed)
        assert ex.run(world, seed=seed, record=False).ok


# ---------------------------------------------------------------- a hand-written backend


class World:
    """A tiny robot: physical values in a dict; knowledge is the executor's."""

    def __init__(self, registry: Mapping[str, object], drop: str | None = None) -> None:
        self.values: dict[str, Value] = {"at": "start", "holding": False, "near": False}
        self.drop = drop
        self._registry = Registry(registry)  # type: ignore[arg-type]

    @property
    def registry(self) -> Registry:
        return self._registry

    def abstract(self) -> Mapping[str, Value]:
        return {k: v for k, v in self.values.items() if k != self.drop}

    def sim_time(self) -> float:
        return 0.0


class Returns:
    def __init__(self, value: object) -> None:
        self.value = value

    def run(self, call: Call) -> object:
        return self.value


def test_unknown_primitive_in_registry_is_a_located_spec_error() -> None:
    m = book()
    world = World({"MOVE_TO": Returns(None)})
    with pytest.raises(SpecError) as err:
        Executor(m, verification=TRUSTED).run(world)
    text = err.value.one_line()
    assert "SEARCH" in text and "book_fetch.yaml:" in text and "rows[2].primitive" in text
    assert "\n" not in text


def test_wrong_result_type_is_an_error_status() -> None:
    m = book()
    names = ["MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE"]
    world = World({n: Returns("ok") for n in names})
    r = Executor(m, verification=TRUSTED).run(world)
    assert r.status is RunStatus.ERROR and "PrimitiveResult" in r.reason


def test_backend_that_hides_a_physical_variable_is_an_error() -> None:
    m = book()
    names = ["MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE"]
    world = World({n: Returns(PrimitiveResult(Outcome.OK)) for n in names}, drop="near")
    r = Executor(m, verification=TRUSTED).run(world)
    assert r.status is RunStatus.ERROR and "near" in r.reason


def test_post_not_established_by_a_real_primitive_is_a_violation() -> None:
    m = book()
    names = ["MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE"]
    world = World({n: Returns(PrimitiveResult(Outcome.OK)) for n in names})
    r = Executor(m, verification=TRUSTED).run(world)
    assert r.status is RunStatus.VIOLATION and r.violation is not None
    assert r.violation.row == 1 and r.violation.check == "post"


def test_knowledge_report_of_a_physical_variable_is_an_error() -> None:
    m = book()
    names = ["MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE"]
    world = World({n: Returns(PrimitiveResult(Outcome.FAIL, knowledge={"at": "goal"}))
                   for n in names})
    r = Executor(m, verification=TRUSTED).run(world)
    assert r.status is RunStatus.ERROR and "'at'" in r.reason


def test_replan_after_fail_with_goal_unreachable_is_no_plan() -> None:
    # SEARCH fails on every shelf: CHANGE runs out, the table leads to GIVEUP.
    m = book()
    ex = Executor(m, verification=TRUSTED)
    world = AbstractBackend(ex.compiled, Schedule((Outcome.OK, Outcome.FAIL)), 0)
    r = ex.run(world, record=True)
    assert r.status is RunStatus.GIVEUP
    replans = [s.replan for s in r.records if s.replan is not None]
    assert replans[-1].status is PlanStatus.NO_PLAN


def test_verified_by_default_with_the_real_checker() -> None:
    from planner_helpers import TABLE1

    import proofs
    from planner.verification import default_checker
    from spec.loader import load_mission

    assert default_checker() is proofs.check

    m = book()
    r = execute(m, AbstractBackend(CompiledMission(m), Rates.failure(0.3), 4))
    assert r.verified and r.ok
    table1 = load_mission(TABLE1)
    v = verify(table1)
    assert not v.allowed and "no-stuck" in v.failed and v.exit_code == 1
    assert "row 10" in v.reason
    assert not verify(book_without_budget(1)).allowed
