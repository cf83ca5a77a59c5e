"""Is what ran what was proved? A run's abstract trace checked against the model, after the fact.

The executor's monitor already checks every step while the run goes on. This is the second,
independent look, done on the finished :class:`~planner.executor.RunResult` with nothing but
:class:`spec.semantics.Semantics`:

1. the first step starts in the model's initial state (START row, every ``init``);
2. each step ``(row, before, spent_before) --outcome--> (next, after, spent_after)`` is one of
   ``Semantics.steps`` from its start state: the outcome is allowed, the successor row and
   budgets are the table's, and the new values are ones the contract allows. A Give up is
   matched on its row and budgets only: its end state is recorded but not held to the frame
   rule (the robot stopped where it was; nothing is planned from there);
3. each step starts where the previous one ended (nothing ran in between);
   A run that ends STUCK may end with a step the table has no successor for, when the model
   allows that outcome there (the stuck state of an unverified mission is the model's own);
4. a run that claims GOAL has its goal condition true *and* the backend's own evidence that the
   task was done (``delivered``: the binding's ``done`` predicates, e.g. the book resting on
   the goal desk).

The answer is a :class:`Conformance`: ``ok`` and, when not, the first problem found.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.executor import RunResult, RunStatus
from spec.model import Mission, Outcome
from spec.semantics import Semantics, State

__all__ = ["Conformance", "check_conformance"]


@dataclass(frozen=True, slots=True)
class Conformance:
    ok: bool
    steps: int
    problem: str = ""
    step: int | None = None

    def summary(self) -> str:
        if self.ok:
            return f"the run is a path of the model ({self.steps} steps)"
        where = "" if self.step is None else f"step {self.step}: "
        return f"NOT a path of the model: {where}{self.problem}"


def check_conformance(mission: Mission, result: RunResult, *,
                      delivered: bool | None = None, done_text: str = "") -> Conformance:
    """Check ``result`` (recorded with ``record=True``) against ``mission``'s semantics.

    ``delivered`` is the backend's ground truth that the task was done; with a GOAL result it
    must be True (None: nothing to add). ``done_text`` says what that evidence is (the
    binding's ``done`` predicates), for the message.
    """
    sem = Semantics(mission)
    records = result.records
    n = len(records)

    def bad(step: int | None, problem: str) -> Conformance:
        return Conformance(False, n, problem, step)

    if result.steps != n:
        return bad(None, f"the run has {result.steps} steps but {n} records (record=True?)")
    if n:
        init = sem.initial()
        first = records[0]
        start = State(first.row, first.before, first.spent_before)
        if start != init:
            return bad(0, f"the run did not start in the initial state: {start} vs {init}")
    prev: State | None = None
    for rec in records:
        here = State(rec.row, rec.before, rec.spent_before)
        if prev is not None and here != prev:
            return bad(rec.index, f"starts in {here}, but the previous step ended in {prev}")
        stuck = sem.stuck(here)
        if stuck is not None and stuck.kind == "pre":
            return bad(rec.index, stuck.message)
        if rec.next_row is None:
            # The model itself is stuck here (an unverified mission): the path ends in a state
            # the model reaches too, so it conforms; the run's status says STUCK.
            last = rec.index == n - 1 and result.status is RunStatus.STUCK
            if last and sem.guard(mission.row(rec.row), rec.outcome, rec.before):
                return Conformance(True, n)
            return bad(rec.index, f"row {rec.row} has no successor on {rec.outcome.value}")
        if rec.outcome is Outcome.GIVEUP:
            matched = any(s.outcome is Outcome.GIVEUP and s.target.row == rec.next_row
                          and s.target.spent == rec.spent_after for s in sem.steps(here))
        else:
            target = State(rec.next_row, rec.after, rec.spent_after)
            matched = any(s.outcome is rec.outcome and s.target == target
                          and s.exhausted == rec.exhausted for s in sem.steps(here))
        if not matched:
            return bad(rec.index, f"row {rec.row} {rec.primitive} {rec.outcome.value}: "
                                  f"{dict(zip(sem.names, rec.before))} -> "
                                  f"{dict(zip(sem.names, rec.after))} (row {rec.next_row}) is "
                                  f"not a transition of the model")
        prev = State(rec.next_row, rec.after, rec.spent_after)
    if result.status is RunStatus.GOAL:
        goal = mission.goal
        if goal is not None and prev is not None and not sem.holds(goal.expr, prev.values):
            return bad(None, f"GOAL claimed but the goal '{goal}' is false at the end")
        if delivered is False:
            what = f" ({done_text} is false)" if done_text else ""
            return bad(None, f"GOAL claimed but the task was not done in the world{what}")
    return Conformance(True, n)
