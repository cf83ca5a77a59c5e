"""Counterexample traces: building them from semantic states, and replaying them.

Every trace an engine reports is a path of :class:`spec.semantics.Semantics`; :func:`replay`
checks that (each step is a ``Step`` of the previous state, a lasso closes, a stuck state is
stuck for the stated reason), and :func:`follow` turns a solver's sequence of (row, values)
facts into such a path, computing the spent budgets along the way.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence

from proofs.verdict import Trace, TraceStep
from spec.expr import Value
from spec.model import Mission, Outcome
from spec.semantics import EnumerationLimit, Semantics, State, Step

__all__ = ["Fact", "bridge", "extend", "follow", "make_trace", "replay", "state_of",
           "trace_step"]

#: How many states :func:`bridge` may visit to close one gap between two facts.
MAX_BRIDGE = 50_000


def trace_step(sem: Semantics, state: State, outcome: Outcome | None,
               spent: tuple[tuple[int, int], ...] | None = None) -> TraceStep:
    row = sem.mission.row(state.row)
    if spent is None:
        spent = tuple((r, n) for r, n in zip(sem.budgeted, state.spent) if n)
    return TraceStep(row=state.row, label=row.label, values=tuple(zip(sem.names, state.values)),
                     spent=spent, outcome=outcome)


def make_trace(sem: Semantics, states: Sequence[State], outcomes: Sequence[Outcome],
               loop_start: int | None = None, stuck: str | None = None) -> Trace:
    """A trace from states s0..sn and the outcomes between them (one fewer, or as many for a
    lasso, whose last outcome leads back to ``states[loop_start]``)."""
    steps = []
    last: tuple[tuple[int, ...], tuple[tuple[int, int], ...]] | None = None
    for i, s in enumerate(states):
        if last is None or last[0] is not s.spent:  # steps mostly share one budget tuple
            last = (s.spent, tuple((r, n) for r, n in zip(sem.budgeted, s.spent) if n))
        steps.append(trace_step(sem, s, outcomes[i] if i < len(outcomes) else None, last[1]))
    return Trace(tuple(steps), loop_start, stuck)


def state_of(sem: Semantics, step: TraceStep) -> State:
    values = dict(step.values)
    spent = dict(step.spent)
    return State(step.row, tuple(values[n] for n in sem.names),
                 tuple(spent.get(r, 0) for r in sem.budgeted))


def _find(sem: Semantics, state: State, outcome: Outcome | None, target: State) -> Step | None:
    for step in sem.steps_to(state, target.row, target.values):
        if step.target == target and (outcome is None or step.outcome is outcome):
            return step
    return None


def replay(mission: Mission, trace: Trace, sem: Semantics | None = None) -> str | None:
    """None when ``trace`` is a real path of the model, else what is wrong with it."""
    sem = sem or Semantics(mission)
    if not trace.steps:
        return "empty trace"
    states = [state_of(sem, s) for s in trace.steps]
    if states[0] != sem.initial():
        return "the trace does not start in the initial state"
    for i in range(len(states) - 1):
        outcome = trace.steps[i].outcome
        if outcome is None or _find(sem, states[i], outcome, states[i + 1]) is None:
            return f"step {i}: no {outcome} transition from {states[i]} to {states[i + 1]}"
    last = trace.steps[-1]
    if trace.loop_start is not None:
        if last.outcome is None or not 0 <= trace.loop_start < len(states):
            return "a lasso needs a last outcome and a loop start inside the trace"
        if _find(sem, states[-1], last.outcome, states[trace.loop_start]) is None:
            return "the lasso does not close"
    if trace.stuck is not None:
        why = sem.stuck(states[-1])
        if why is None or why.message != trace.stuck:
            return f"the last state is not stuck as stated ({why})"
    return None


Fact = tuple[int, tuple[Value, ...], Mapping[int, int]]


def follow(sem: Semantics, facts: Sequence[Fact],
           loop_start: int | None = None) -> tuple[list[State], list[Outcome]] | None:
    """Turn solver facts (row, values, known spent budgets), the first being the initial state,
    into semantic states and outcomes; for a lasso the last fact repeats ``facts[loop_start]``
    and is dropped.

    None when some fact is not a successor of the one before (the encoding and the semantics
    disagree — a bug the caller reports as UNKNOWN rather than as a false counterexample).
    """
    state = sem.initial()
    if not facts or (facts[0][0], facts[0][1]) != (state.row, state.values):
        return None
    states = [state]
    outcomes: list[Outcome] = []
    if extend(sem, facts, states, outcomes) < len(facts):
        return None
    if loop_start is not None:
        if states[-1] != states[loop_start] or len(states) - 1 <= loop_start:
            return None
        states.pop()
    return states, outcomes


def extend(sem: Semantics, facts: Sequence[Fact], states: list[State],
           outcomes: list[Outcome]) -> int:
    """Follow ``facts`` on from ``states`` (the states of ``facts[:len(states)]``, already
    followed, with their outcomes), appending to both lists; the number of facts followed
    (``len(facts)`` when every one is a successor of the one before). Each state depends only
    on the facts up to it, so paths sharing a prefix can share its states."""
    state = states[-1]
    for row, values, known in facts[len(states):]:
        nxt = None
        for step in sem.steps_to(state, row, values):
            t = step.target
            if all(t.spent[sem.budget_index[b]] == n for b, n in known.items()):
                nxt = step
                break
        if nxt is None:
            return len(states)
        outcomes.append(nxt.outcome)
        state = nxt.target
        states.append(state)
    return len(states)


def _matches(sem: Semantics, state: State, fact: Fact) -> bool:
    row, values, known = fact
    return state.row == row and state.values == values and all(
        state.spent[sem.budget_index[b]] == n for b, n in known.items())


def _full(sem: Semantics, state: State) -> Fact:
    return state.row, state.values, dict(zip(sem.budgeted, state.spent))


def bridge(sem: Semantics, facts: Sequence[Fact], max_states: int = MAX_BRIDGE
           ) -> list[Fact] | None:
    """``facts`` (the first the initial state) with the gaps between them filled in.

    Spacer folds nullary predicates (a variable-free mission's rows outside budgeted SCCs)
    into the clauses that use them, so the derivation it reports may skip states. Each gap is
    closed by a breadth-first search on the semantics from the state reached so far to one
    that matches the next fact (at most ``max_states`` states per gap); every fact returned is
    a complete state, so :func:`follow` replays the result step by step. None when a gap
    cannot be closed."""
    state = sem.initial()
    if not facts or not _matches(sem, state, facts[0]):
        return None
    out: list[Fact] = [_full(sem, state)]
    for fact in facts[1:]:
        direct = next((st.target for st in sem.steps_to(state, fact[0], fact[1])
                       if _matches(sem, st.target, fact)), None)
        if direct is not None:
            state = direct
            out.append(_full(sem, state))
            continue
        parent: dict[State, State | None] = {state: None}
        todo = deque([state])
        hit = None
        while todo and hit is None and len(parent) <= max_states:
            cur = todo.popleft()
            try:
                succ = list(sem.steps(cur))
            except EnumerationLimit:
                return None
            for st in succ:
                if st.target in parent:
                    continue
                parent[st.target] = cur
                if _matches(sem, st.target, fact):
                    hit = st.target
                    break
                todo.append(st.target)
        if hit is None:
            return None
        path = [hit]
        while (p := parent[path[-1]]) is not None and p != state:
            path.append(p)
        out += [_full(sem, s) for s in reversed(path)]
        state = hit
    return out
