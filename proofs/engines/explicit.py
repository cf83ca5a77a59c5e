"""The explicit-state engine: breadth-first search over the full product state.

States are those of :class:`spec.semantics.Semantics` (row x values x spent budgets), so this
engine *is* the reference semantics, walked exhaustively; it is the independent oracle the z3
engine is tested against. Breadth-first order makes every reported path a shortest one (the
reachability witness is the nominal plan). A state cap and a timeout turn into UNKNOWN.

**Counter quotient** (on by default, ``quotient=False`` walks the plain product): a run never
re-enters an SCC of the row graph it has left, and the budgets of an SCC's rows are 0 when it
first enters it, so the spent budgets of rows outside the current row's SCC can no longer
matter. Each state is stored with them forgotten (set to 0); this is an exact bisimulation
quotient (``docs/checker.md``). Reported traces are mapped back onto real semantic states by
:func:`proofs.evidence.traces.follow` (the real spent budgets are determined by the path).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

from proofs import obligations as ob
from proofs.evidence.traces import make_trace
from proofs.model.structure import Edge, EdgeKind, RowGraph, elementary_cycles, strongly_connected
from proofs.verdict import Trace, Verdict, VerdictStatus
from spec.model import Mission, Outcome, RowKind
from spec.semantics import EnumerationLimit, Semantics, State

__all__ = ["DEFAULT_MAX_STATES", "ExplicitResult", "check_explicit"]

DEFAULT_MAX_STATES = 2_000_000
ENGINE = "explicit"
MAX_LASSOS = 16


@dataclass(frozen=True, slots=True)
class ExplicitResult:
    verdicts: tuple[Verdict, ...]
    warnings: tuple[str, ...]
    states: int
    complete: bool


class _Graph:
    """The explored state graph: states by id, BFS parents, labelled successors."""

    def __init__(self, sem: Semantics, forget: _Quotient | None) -> None:
        self.sem = sem
        self.forget = forget
        self.ids: dict[State, int] = {}
        self.states: list[State] = []
        self.parent: list[tuple[int, Outcome] | None] = []
        self.succ: list[list[tuple[int, EdgeKind]]] = []

    def add(self, state: State, parent: tuple[int, Outcome] | None) -> tuple[int, bool]:
        got = self.ids.get(state)
        if got is not None:
            return got, False
        i = len(self.states)
        self.ids[state] = i
        self.states.append(state)
        self.parent.append(parent)
        self.succ.append([])
        return i, True

    def path(self, i: int) -> tuple[list[State], list[Outcome]]:
        states: list[State] = []
        outcomes: list[Outcome] = []
        node: int | None = i
        while node is not None:
            states.append(self.states[node])
            link = self.parent[node]
            if link is None:
                node = None
            else:
                outcomes.append(link[1])
                node = link[0]
        return states[::-1], outcomes[::-1]

    def trace_to(self, i: int, stuck: str | None = None) -> Trace:
        states, outcomes = self.path(i)
        return self.trace(states, outcomes, stuck=stuck)

    def trace(self, states: list[State], outcomes: list[Outcome], *,
              loop_start: int | None = None, stuck: str | None = None) -> Trace:
        """A trace of real semantic states (quotiented states get their budgets back)."""
        if self.forget is not None:
            states = self.forget.unfold(self.sem, states, outcomes)
        return make_trace(self.sem, states, outcomes, loop_start=loop_start, stuck=stuck)


class _Quotient:
    """Forgets the spent budgets of rows outside the current row's SCC of the row graph."""

    def __init__(self, mission: Mission, sem: Semantics) -> None:
        graph = RowGraph(mission)
        self.keep: dict[int, tuple[bool, ...]] = {
            r.id: tuple(graph.same_scc(r.id, b) for b in sem.budgeted) for r in mission.rows}

    def __call__(self, state: State) -> State:
        keep = self.keep[state.row]
        if all(keep) or not any(state.spent):
            return state
        spent = tuple(n if k else 0 for n, k in zip(state.spent, keep))
        return state if spent == state.spent else State(state.row, state.values, spent)

    def unfold(self, sem: Semantics, states: list[State], outcomes: list[Outcome]
               ) -> list[State]:
        """The real states of a quotiented path: the outcome and the quotiented target fix
        each step (budgets change only as :meth:`Semantics.next_row` says)."""
        real = [sem.initial()]
        for outcome, target in zip(outcomes, states[1:]):
            step = next((s for s in sem.steps(real[-1])
                         if s.outcome is outcome and self(s.target) == target), None)
            if step is None:  # pragma: no cover - the quotient is exact (docs/checker.md)
                raise AssertionError("a quotiented path does not replay")
            real.append(step.target)
        return real


def _kind(mission: Mission, row_id: int, outcome: Outcome, exhausted: bool) -> EdgeKind:
    if outcome is Outcome.OK:
        return EdgeKind.OK
    if outcome is Outcome.GIVEUP:
        return EdgeKind.GIVEUP
    if mission.row(row_id).retries is None:
        return EdgeKind.FAIL
    return EdgeKind.EXHAUSTED if exhausted else EdgeKind.RETRY


def check_explicit(mission: Mission, *, timeout: float | None = None,
                   max_states: int = DEFAULT_MAX_STATES, quotient: bool = True
                   ) -> ExplicitResult:
    """Decide every obligation by exhaustive breadth-first search (see module docstring)."""
    t0 = time.perf_counter()
    sem = Semantics(mission)
    forget = _Quotient(mission, sem) if quotient else None
    g = _Graph(sem, forget)
    g.add(sem.initial(), None)
    queue = deque([0])
    first_goal: int | None = None
    first_stuck: tuple[int, str] | None = None
    bad_goal: int | None = None
    bad_inv: dict[str, int] = {}
    rows_seen: set[int] = set()
    complete = True
    reason = ""
    while queue:
        if len(g.states) > max_states:
            complete, reason = False, f"state cap of {max_states} states reached"
            break
        if timeout is not None and len(g.states) % 512 == 0 \
                and time.perf_counter() - t0 > timeout:
            complete, reason = False, f"timeout after {timeout:g} s"
            break
        i = queue.popleft()
        state = g.states[i]
        row = mission.row(state.row)
        rows_seen.add(row.id)
        for inv in mission.invariants:
            if inv.name not in bad_inv and not sem.holds(inv.contract.expr, state.values):
                bad_inv[inv.name] = i
        if row.kind is RowKind.GOAL:
            if first_goal is None:
                first_goal = i
            if bad_goal is None and mission.goal is not None \
                    and not sem.holds(mission.goal.expr, state.values):
                bad_goal = i
            continue
        if row.terminal:
            continue
        try:
            if first_stuck is None:
                why = sem.stuck(state)
                if why is not None:
                    first_stuck = (i, why.message)
            steps = list(sem.steps(state))
        except EnumerationLimit as exc:  # a contract too wide to enumerate: say which
            complete, reason = False, str(exc)
            break
        for step in steps:
            target = step.target if forget is None else forget(step.target)
            j, new = g.add(target, (i, step.outcome))
            g.succ[i].append((j, _kind(mission, row.id, step.outcome, step.exhausted)))
            if new:
                queue.append(j)
    elapsed = time.perf_counter() - t0

    def decided(name: str, refuted: bool, bad: str, good: str, traces: tuple[Trace, ...] = ()
                ) -> Verdict:
        if refuted:
            return ob.verdict(mission, name, ENGINE, VerdictStatus.REFUTED, bad, elapsed, traces)
        if complete:
            return ob.verdict(mission, name, ENGINE, VerdictStatus.PROVED, good, elapsed)
        return ob.unknown(mission, name, ENGINE, reason, elapsed)

    verdicts = [ob.well_formed(mission, ENGINE)]
    if first_goal is not None:
        plan = g.trace_to(first_goal)
        verdicts.append(ob.verdict(mission, ob.REACHABLE, ENGINE, VerdictStatus.PROVED,
                                   f"GOAL is reachable in {len(plan.steps) - 1} steps "
                                   "(nominal plan below)", elapsed, (plan,)))
    else:
        verdicts.append(decided(ob.REACHABLE, complete, "no run reaches a GOAL row", ""))
    stuck_traces = () if first_stuck is None else (g.trace_to(*first_stuck),)
    verdicts.append(decided(ob.NO_STUCK, first_stuck is not None,
                            first_stuck[1] if first_stuck else "",
                            f"no reachable state is stuck ({len(g.states)} states)",
                            stuck_traces))
    lassos = _lassos(g, mission) if complete else []
    term_traces = stuck_traces + tuple(lassos)
    verdicts.append(decided(
        ob.TERMINATION, bool(term_traces),
        _termination_message(stuck_traces, lassos),
        "every run ends in GOAL or GIVEUP", term_traces))
    if mission.goal is None:
        verdicts.append(ob.verdict(mission, ob.GOAL, ENGINE, VerdictStatus.PROVED,
                                   "no goal condition to check", elapsed))
    else:
        traces = () if bad_goal is None else (g.trace_to(bad_goal),)
        verdicts.append(decided(ob.GOAL, bad_goal is not None,
                                f"a run reaches GOAL where {mission.goal} is false",
                                f"{mission.goal} holds at every reachable GOAL", traces))
    for inv in mission.invariants:
        at = bad_inv.get(inv.name)
        traces = () if at is None else (g.trace_to(at),)
        verdicts.append(decided(ob.invariant_name(inv.name), at is not None,
                                f"a reachable state violates {inv.contract}",
                                f"{inv.contract} holds in every reachable state", traces))
    warnings: tuple[str, ...] = ()
    if complete:
        warnings = tuple(f"row {r.id} {r.label} is unreachable" for r in mission.rows
                         if r.id not in rows_seen)
    return ExplicitResult(tuple(verdicts), warnings, len(g.states), complete)


def _termination_message(stuck: tuple[Trace, ...], lassos: list[Trace]) -> str:
    parts = []
    if stuck:
        parts.append("a run gets stuck")
    if lassos:
        parts.append(f"{len(lassos)} cycle(s) can repeat forever")
    return "; ".join(parts)


def _lassos(g: _Graph, mission: Mission) -> list[Trace]:
    """One lasso per elementary row cycle that some state cycle follows exactly."""
    n = len(g.states)
    succ = {i: sorted({j for j, _ in g.succ[i]}) for i in range(n) if g.succ[i]}
    comps = strongly_connected(list(range(n)), succ)
    found: dict[frozenset[Edge], Trace] = {}
    for comp in reversed(comps):
        members = set(comp)
        loops = any(j == comp[0] for j, _ in g.succ[comp[0]])
        if len(comp) == 1 and not loops:
            continue
        edges = {Edge(g.states[i].row, k, g.states[j].row)
                 for i in comp for j, k in g.succ[i] if j in members}
        realised = False
        for cycle in elementary_cycles(sorted(edges, key=str)):
            key = frozenset(cycle)
            if key in found:
                realised = True
                continue
            trace = _follow_cycle(g, comp, members, cycle)
            if trace is not None:
                found[key] = trace
                realised = True
            if len(found) >= MAX_LASSOS:
                return list(found.values())
        if not realised:
            trace = _any_cycle(g, comp[0], members)
            found[frozenset(edges)] = trace
    return list(found.values())


def _close(g: _Graph, start: int, loop: list[tuple[int, Outcome]]) -> Trace:
    """The lasso init..start, then the cycle; ``loop`` lists (state entered, outcome taken to
    enter it) and ends with the return to ``start``."""
    states, outcomes = g.path(start)
    loop_start = len(states) - 1
    for j, outcome in loop[:-1]:
        states.append(g.states[j])
        outcomes.append(outcome)
    outcomes.append(loop[-1][1])
    return g.trace(states, outcomes, loop_start=loop_start)


def _follow_cycle(g: _Graph, comp: list[int], members: set[int],
                  cycle: tuple[Edge, ...]) -> Trace | None:
    """A state cycle inside ``comp`` whose rows follow ``cycle`` exactly (some laps of it)."""
    k = len(cycle)
    for start in [i for i in comp if g.states[i].row == cycle[0].src][:64]:
        parent: dict[tuple[int, int], tuple[tuple[int, int], Outcome]] = {}
        todo = deque([(start, 0)])
        seen = {(start, 0)}
        while todo:
            node, pos = todo.popleft()
            edge = cycle[pos]
            for j, kind in g.succ[node]:
                if j not in members or kind is not edge.kind or g.states[j].row != edge.dst:
                    continue
                nxt = (j, (pos + 1) % k)
                if nxt == (start, 0):
                    loop = [(j, kind.outcome)]
                    cur = (node, pos)
                    while cur != (start, 0):
                        prev, outcome = parent[cur]
                        loop.append((cur[0], outcome))
                        cur = prev
                    loop.reverse()
                    return _close(g, start, loop)
                if nxt not in seen:
                    seen.add(nxt)
                    parent[nxt] = ((node, pos), kind.outcome)
                    todo.append(nxt)
    return None


def _any_cycle(g: _Graph, start: int, members: set[int]) -> Trace:
    parent: dict[int, tuple[int, Outcome]] = {}
    todo = deque([start])
    seen = {start}
    while todo:
        node = todo.popleft()
        for j, kind in g.succ[node]:
            if j not in members:
                continue
            if j == start:
                loop = [(start, kind.outcome)]
                cur = node
                while cur != start:
                    prev, outcome = parent[cur]
                    loop.append((cur, outcome))
                    cur = prev
                loop.reverse()
                return _close(g, start, loop)
            if j not in seen:
                seen.add(j)
                parent[j] = (node, kind.outcome)
                todo.append(j)
    raise AssertionError("a nontrivial SCC has a cycle through every member")
