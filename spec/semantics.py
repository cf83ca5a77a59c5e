"""The meaning of a mission as a transition system, executable in plain Python.

This is the reference semantics that every engine must agree with: the explicit-state checker
in ``proofs/`` walks it, the z3 encoding is written to match it, and the planner's abstract
backend takes its steps from it.

A *state* is the current row, the values of all variables, and how much of each retry budget
has been spent. From a non-terminal row the world picks an outcome (adversarially):

* **ok** is possible when ``ok_if`` holds and some new state satisfies ``post`` (variables the
  post does not mention keep their values — the frame rule; ints stay in their bounds). The run
  goes to the ``ok`` successor.
* **fail** is possible when ``fail_if`` holds (action rows: default true; decision rows: default
  ``not ok_if``, or never when there is no ``ok_if``). Physical variables keep their values at
  the primitive's start (a Fail restores the start state); knowledge variables follow
  ``on_fail`` (frame rule again). With a budget of N retries, the first N Fails follow ``fail``
  and every later one goes to ``exhausted``; budgets never reset.
* **giveup** is possible on action rows (unless ``giveup: false``) and ends the run in the
  GIVEUP row, all variables unchanged.

A state is *stuck* when its row's precondition does not hold on entry, when no outcome is
possible, or when a possible outcome has no successor in the table. GOAL and GIVEUP rows are
terminal. A state whose row's ``pre`` is false has no successors at all (no outcome's guard
allows it): the primitive cannot start, so no run goes on through it, and reachability, goal,
invariants and properties are judged on the runs that can really happen.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache

from spec.expr import Expr, Value, evaluate, mentioned
from spec.model import Mission, Outcome, Row, RowKind

__all__ = [
    "MAX_ENUMERATION",
    "EnumerationLimit",
    "Semantics",
    "State",
    "Step",
    "Stuck",
    "guard_allows",
]

#: The largest number of candidate new states one post may make the explicit engine enumerate.
MAX_ENUMERATION = 1_000_000


class EnumerationLimit(ValueError):
    """A contract leaves more candidate new states than :data:`MAX_ENUMERATION`.

    Not bad input (the mission is valid): an engine that must enumerate reports its
    obligations UNKNOWN with this message, which names the contract (``rows[1].post``)."""

    def __init__(self, field: str, count: int) -> None:
        self.field, self.count = field, count
        super().__init__(f"{field} leaves {count} candidate states to enumerate, more than "
                         f"the {MAX_ENUMERATION} an explicit engine will")


def _field(row: Row, expr: Expr) -> str:
    for name, contract in (("post", row.post), ("on_fail", row.on_fail)):
        if contract is not None and contract.expr is expr:
            return f"rows[{row.id}].{name}"
    return f"rows[{row.id}]"


@dataclass(frozen=True, slots=True)
class State:
    """Row, variable values (in the mission's declaration order), spent budget per budgeted row."""

    row: int
    values: tuple[Value, ...]
    spent: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class Step:
    """One transition: the outcome the world chose and the state it leads to."""

    outcome: Outcome
    target: State
    exhausted: bool = False  # a budgeted Fail that went to the row's 'exhausted' successor


@dataclass(frozen=True, slots=True)
class Stuck:
    """Why a state cannot go on: ``kind`` is 'pre', 'no-outcome' or 'no-successor'."""

    kind: str
    message: str
    outcome: Outcome | None = None


def guard_allows(row: Row, outcome: Outcome, holds: Callable[[Expr | None], bool]) -> bool:
    """The guard rule, in one place: whether ``outcome`` is allowed at ``row`` when ``holds``
    tells whether an expression is true in the current state (None counts as true).

    A row whose precondition does not hold allows no outcome: the primitive cannot start, so
    the state is stuck and has no successors (a witness never runs on through a false pre)."""
    if row.terminal:
        return False
    if row.pre is not None and not holds(row.pre.expr):
        return False
    if outcome is Outcome.OK:
        return holds(row.ok_if.expr if row.ok_if else None)
    if outcome is Outcome.FAIL:
        if row.fail_if is not None:
            return holds(row.fail_if.expr)
        if row.kind is RowKind.ACTION:
            return True
        return row.ok_if is not None and not holds(row.ok_if.expr)
    return row.can_give_up


class Semantics:
    """Executable semantics of one mission (caches per-row work; holds no global state)."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.names = tuple(v.name for v in mission.variables)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.physical = frozenset(v.name for v in mission.variables if v.physical)
        self.budgeted = tuple(r.id for r in mission.rows if r.retries is not None)
        self.budget_index = {rid: i for i, rid in enumerate(self.budgeted)}
        self.domains = {v.name: v.domain() for v in mission.variables}
        self._ok_targets = lru_cache(maxsize=200_000)(self._ok_values)
        self._fail_targets = lru_cache(maxsize=200_000)(self._fail_values)

    # ------------------------------------------------------------ states

    def initial(self) -> State:
        m = self.mission
        return State(m.start.id, tuple(v.init for v in m.variables), (0,) * len(self.budgeted))

    def env(self, values: tuple[Value, ...]) -> dict[str, Value]:
        return dict(zip(self.names, values))

    def holds(self, expr: Expr | None, values: tuple[Value, ...],
              old: tuple[Value, ...] | None = None) -> bool:
        if expr is None:
            return True
        return bool(evaluate(expr, self.env(values), None if old is None else self.env(old)))

    def is_terminal(self, state: State) -> bool:
        return self.mission.row(state.row).terminal

    # ------------------------------------------------------------ outcomes

    def guard(self, row: Row, outcome: Outcome, values: tuple[Value, ...]) -> bool:
        """Whether ``outcome`` is allowed by the row's guards (before looking at the post)."""
        return guard_allows(row, outcome, lambda expr: self.holds(expr, values))

    def _solve(self, expr: Expr | None, changeable: frozenset[str],
               values: tuple[Value, ...], row: Row | None = None,
               first: bool = False) -> tuple[tuple[Value, ...], ...]:
        """All new value vectors (``first``: at most one): ``changeable`` vars free, the rest
        kept, ``expr`` true. Raises :class:`EnumerationLimit` past :data:`MAX_ENUMERATION`
        candidates (for ``first``: past that many evaluated without a solution)."""
        if expr is None:
            return (values,)
        free = sorted(mentioned(expr) & changeable, key=self.index.__getitem__)
        count = 1
        for name in free:
            count *= len(self.domains[name])
        where = _field(row, expr) if row is not None else "a contract"
        if count > MAX_ENUMERATION and not first:
            raise EnumerationLimit(where, count)
        old = self.env(values)
        out = []
        for k, combo in enumerate(itertools.product(*(self.domains[n] for n in free))):
            if k >= MAX_ENUMERATION:
                raise EnumerationLimit(where, count)
            new = dict(old)
            new.update(zip(free, combo))
            if evaluate(expr, new, old):
                out.append(tuple(new[n] for n in self.names))
                if first:
                    break
        return tuple(out)

    def _changeable(self, row: Row, outcome: Outcome) -> tuple[Expr | None, frozenset[str]]:
        if outcome is Outcome.OK:
            return (row.post.expr if row.post else None), frozenset(self.names)
        if outcome is Outcome.FAIL:
            return (row.on_fail.expr if row.on_fail else None), \
                frozenset(self.names) - self.physical
        return None, frozenset()

    def allows(self, row: Row, outcome: Outcome, values: tuple[Value, ...],
               new: tuple[Value, ...]) -> bool:
        """Whether ``outcome`` at ``row`` may lead from ``values`` to ``new`` (guard, frame rule,
        bounds, contract) — decided without enumerating, so it works on any domain size."""
        if not self.guard(row, outcome, values):
            return False
        expr, changeable = self._changeable(row, outcome)
        free = frozenset() if expr is None else mentioned(expr) & changeable
        for i, name in enumerate(self.names):
            if name in free:
                if new[i] not in self.domains[name]:
                    return False
            elif new[i] != values[i]:
                return False
        return expr is None or bool(evaluate(expr, self.env(new), self.env(values)))

    def steps_to(self, state: State, row: int, values: tuple[Value, ...]) -> Iterator[Step]:
        """The transitions from ``state`` to a state at ``row`` with ``values`` (any budgets),
        found without enumerating successors, so they work on any domain size."""
        here = self.mission.row(state.row)
        if here.terminal:
            return
        for outcome in Outcome:
            nxt, spent, exhausted = self.next_row(here, outcome, state.spent)
            if nxt == row and self.allows(here, outcome, state.values, values):
                yield Step(outcome, State(row, values, spent), exhausted)

    def _ok_values(self, row_id: int, values: tuple[Value, ...]) -> tuple[tuple[Value, ...], ...]:
        row = self.mission.row(row_id)
        return self._solve(row.post.expr if row.post else None, frozenset(self.names), values,
                           row)

    def _fail_values(self, row_id: int, values: tuple[Value, ...]) -> tuple[tuple[Value, ...], ...]:
        row = self.mission.row(row_id)
        knowledge = frozenset(self.names) - self.physical
        return self._solve(row.on_fail.expr if row.on_fail else None, knowledge, values, row)

    def outcome_values(self, row: Row, outcome: Outcome,
                       values: tuple[Value, ...]) -> tuple[tuple[Value, ...], ...]:
        """The variable vectors an outcome can leave (empty when it is impossible)."""
        if not self.guard(row, outcome, values):
            return ()
        if outcome is Outcome.OK:
            return self._ok_targets(row.id, values)
        if outcome is Outcome.FAIL:
            return self._fail_targets(row.id, values)
        return (values,)

    def possible(self, state: State) -> list[Outcome]:
        """The outcomes some successor exists for (past the enumeration limit: searched only
        up to the first solution)."""
        row = self.mission.row(state.row)
        out = []
        for o in Outcome:
            try:
                ok = bool(self.outcome_values(row, o, state.values))
            except EnumerationLimit:
                expr, changeable = self._changeable(row, o)
                ok = bool(self._solve(expr, changeable, state.values, row, first=True))
            if ok:
                out.append(o)
        return out

    def next_row(self, row: Row, outcome: Outcome, spent: tuple[int, ...]
                 ) -> tuple[int | None, tuple[int, ...], bool]:
        """Successor row id (None when the table leaves it open), new budgets, exhausted?"""
        if outcome is Outcome.OK:
            return row.ok, spent, False
        if outcome is Outcome.GIVEUP:
            return self.mission.giveup.id, spent, False
        if row.retries is None:
            return row.fail, spent, False
        i = self.budget_index[row.id]
        if spent[i] < row.retries:
            return row.fail, spent[:i] + (spent[i] + 1,) + spent[i + 1:], False
        return row.exhausted, spent, True

    # ------------------------------------------------------------ the system

    def stuck(self, state: State) -> Stuck | None:
        """Why ``state`` cannot go on, or None when it can (terminal states are not stuck)."""
        row = self.mission.row(state.row)
        if row.terminal:
            return None
        if row.pre is not None and not self.holds(row.pre.expr, state.values):
            return Stuck("pre", f"precondition of row {row.id} {row.label} does not hold: {row.pre}")
        outcomes = self.possible(state)
        if not outcomes:
            return Stuck("no-outcome", f"row {row.id} {row.label}: no outcome is possible")
        for outcome in outcomes:
            target, _, _ = self.next_row(row, outcome, state.spent)
            if target is None:
                return Stuck("no-successor",
                             f"row {row.id} {row.label} has no successor on {outcome.value}",
                             outcome)
        return None

    def steps(self, state: State) -> Iterator[Step]:
        """Every transition out of ``state`` (none from terminal rows; stuck edges are skipped)."""
        row = self.mission.row(state.row)
        if row.terminal:
            return
        for outcome in Outcome:
            vectors = self.outcome_values(row, outcome, state.values)
            if not vectors:
                continue
            target, spent, exhausted = self.next_row(row, outcome, state.spent)
            if target is None:
                continue
            for vec in vectors:
                yield Step(outcome, State(target, vec, spent), exhausted)

    def values_of(self, state: State) -> Mapping[str, Value]:
        return self.env(state.values)
