"""Stateful property test: random proved missions, random fault plans, many runs.

The machine keeps one executor per mission (so memo tables are shared across runs, as in a
campaign) and checks after every run that:

* it ended in GOAL or GIVEUP within the model's bound (the proved step limit);
* every executed step is a transition of the reference semantics;
* a Fail left every physical variable as it was;
* re-planning after a Fail found a plan exactly when GOAL is still reachable in the model.
"""

from __future__ import annotations

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule
from planner_helpers import goal_reachable

from aprim.testing.strategies import fault_plans, missions
from backends.abstract_backend import AbstractBackend
from planner.executor import Executor, RunResult, RunStatus
from planner.model_graph import model_facts
from planner.verification import Verification
from spec.model import Mission, Outcome
from spec.semantics import State, Step


class ExecutorMachine(RuleBasedStateMachine):
    mission: Mission
    executor: Executor
    bound: int

    def __init__(self) -> None:
        super().__init__()
        self.last: RunResult | None = None
        self.runs = 0

    @initialize(m=missions())
    def load(self, m: Mission) -> None:
        self.mission = m
        facts = model_facts(m)
        assert facts.proved and facts.bound is not None
        self.bound = facts.bound
        self.executor = Executor(m, verification=Verification.trusted("proved by the oracle"))

    @rule(data=st.data(), seed=st.integers(0, 2**32 - 1))
    def run(self, data: st.DataObject, seed: int) -> None:
        plan = data.draw(fault_plans(self.mission))
        world = AbstractBackend(self.executor.compiled, plan, seed)
        self.last = self.executor.run(world, seed=seed, record=True)
        self.runs += 1
        self.check_run(self.last)

    @rule(seed=st.integers(0, 100))
    def fresh_executor_agrees(self, seed: int) -> None:
        """Memo tables never change an answer: a fresh executor makes the same run."""
        if self.last is None:
            return
        from campaigns.fault_plans import Schedule

        choices = tuple(s.outcome for s in self.last.records)
        plan = Schedule(choices)
        a = self.executor.run(AbstractBackend(self.executor.compiled, plan, seed), seed=seed)
        b = Executor(self.mission, verification=Verification.trusted()).run(
            AbstractBackend(self.executor.compiled, plan, seed), seed=seed)
        assert (a.status, a.steps, a.final) == (b.status, b.steps, b.final)

    def check_run(self, r: RunResult) -> None:
        sem = self.executor.compiled.semantics
        assert r.status in (RunStatus.GOAL, RunStatus.GIVEUP), r.reason
        assert r.steps <= self.bound
        state = sem.initial()
        phys = [i for i, v in enumerate(self.mission.variables) if v.physical]
        for rec in r.records:
            assert rec.row == state.row and rec.before == state.values
            assert rec.next_row is not None
            target = State(rec.next_row, rec.after, rec.spent_after)
            assert Step(rec.outcome, target, rec.exhausted) in set(sem.steps(state)), rec
            if rec.outcome is Outcome.FAIL:
                assert all(rec.before[i] == rec.after[i] for i in phys)
                assert rec.replan is not None
                assert rec.replan.found == goal_reachable(sem, target)
            state = target
        assert state == r.final

    @invariant()
    def executor_is_verified(self) -> None:
        if hasattr(self, "executor"):
            assert self.executor.verification.allowed


ExecutorMachine.TestCase.settings = settings(
    max_examples=25, stateful_step_count=6, deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
TestExecutorMachine = ExecutorMachine.TestCase
