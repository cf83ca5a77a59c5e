"""The product of a mission's state graph with a property's automaton, and its emptiness check.

A product state is a semantic state (row, values, spent budgets), the outcome that led into it
(the ``outcome`` run atom) and an automaton node whose literals the state satisfies. States with
no transition (GOAL, GIVEUP) and stuck states (a run may stop there, as in the Promela export)
repeat forever: the *stutter* edge. The automaton is that of
the property's negation, so an accepting cycle reachable from the start is a run that violates
the property: the counterexample, a lasso (or a finite path when the cycle is a stutter).

**Fair runs** (on request): a run is fair when every row it enters infinitely often in a state
whose Success is possible also succeeds infinitely often there. The check is the Streett
refinement: an SCC that enters such a row in a state whose Success is possible, without an ok
edge of that row inside it, loses those states (not the row's other states: a run may visit the
row forever where its Success is impossible and still be fair) and is split again.

Every verdict is computed by brute force over the explicit product;
``proofs/evidence/property_certificates.py`` states its PROVED verdicts as a certificate over the
mission's independent transition relation, which a fresh solver re-checks.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from proofs.engines.ltl_automaton import Automaton
from spec.expr import Expr, Value, evaluate
from spec.ltl import Atom
from spec.model import Mission, Outcome
from spec.properties import NO_PARAM, spent_name
from spec.semantics import Semantics, State

__all__ = ["NONE", "PState", "Product", "RunGraph", "budget_roles", "run_env"]

#: The outcome label of a state nobody stepped into yet (the ``outcome`` run atom's ``none``).
NONE = "none"


@dataclass(frozen=True, slots=True)
class PState:
    state: State
    outcome: str  # none | ok | fail | giveup
    node: int


def run_env(sem: Semantics, state: State, outcome: str) -> dict[str, Value]:
    """The values of variables and run atoms in ``state`` (mission variables win on a clash)."""
    row = sem.mission.row(state.row)
    env: dict[str, Value] = {"row": state.row, "primitive": row.primitive,
                             "param": row.param if row.param is not None else NO_PARAM,
                             "outcome": outcome}
    for rid, n in zip(sem.budgeted, state.spent):
        env[spent_name(rid)] = n
    env.update(zip(sem.names, state.values))
    return env


class RunGraph:
    """The mission's reachable *labelled* states — (state, outcome that led into it) — and
    their successors, built once and shared by every property of a mission.

    With ``quotient`` the spent budgets of rows outside the current row's SCC of the row graph
    are forgotten (an exact bisimulation, as in the explicit engine: a run never re-enters an
    SCC it has left); properties that read ``spent(N)`` use the plain graph.

    Raises:
        ValueError: more than ``max_states`` labelled states.
    """

    def __init__(self, mission: Mission, sem: Semantics | None = None, quotient: bool = True,
                 max_states: int = 2_000_000) -> None:
        self.mission = mission
        self.sem = sem or Semantics(mission)
        self.keep = _scc_keep(mission, self.sem) if quotient else None
        self.ids: dict[tuple[State, str], int] = {}
        self.labels: list[tuple[State, str]] = []
        self.succ: list[list[tuple[int, Outcome | None]]] = []
        self.ok_possible: list[bool] = []
        self._envs: list[dict[str, Value]] | None = None
        self._truth: dict[Expr, list[bool]] = {}
        self._build(max_states)

    def forget(self, state: State) -> State:
        if self.keep is None:
            return state
        keep = self.keep[state.row]
        if all(keep) or not any(state.spent):
            return state
        spent = tuple(n if k else 0 for n, k in zip(state.spent, keep))
        return State(state.row, state.values, spent)

    def _add(self, key: tuple[State, str], queue: deque[int]) -> int:
        got = self.ids.get(key)
        if got is None:
            got = len(self.labels)
            self.ids[key] = got
            self.labels.append(key)
            self.succ.append([])
            self.ok_possible.append(False)
            queue.append(got)
        return got

    def _build(self, max_states: int) -> None:
        queue: deque[int] = deque()
        self._add((self.sem.initial(), NONE), queue)
        while queue:
            i = queue.popleft()
            state, label = self.labels[i]
            steps = list(self.sem.steps(state))
            if not steps or self.sem.stuck(state) is not None:
                self.succ[i].append((i, None))  # the run may end here (and repeat it)
            for step in steps:
                if step.outcome is Outcome.OK:
                    self.ok_possible[i] = True
                j = self._add((self.forget(step.target), step.outcome.value), queue)
                self.succ[i].append((j, step.outcome))
            if len(self.labels) > max_states:
                raise ValueError(f"more than {max_states} labelled states")

    def truth(self, expr: Expr) -> list[bool]:
        """The value of one atom in every labelled state (cached per atom)."""
        got = self._truth.get(expr)
        if got is None:
            if self._envs is None:
                self._envs = [run_env(self.sem, st, lab) for st, lab in self.labels]
            got = [bool(evaluate(expr, env)) for env in self._envs]
            self._truth[expr] = got
        return got

    def unfold(self, ids: list[int]) -> list[State]:
        """Real semantic states along a path of labelled states from the initial one."""
        real = [self.sem.initial()]
        for a, b in zip(ids, ids[1:]):
            target, label = self.labels[b]
            if a == b and (a, None) in self.succ[a]:
                real.append(real[-1])
                continue
            step = next(s for s in self.sem.steps(real[-1])
                        if s.outcome.value == label and self.forget(s.target) == target)
            real.append(step.target)
        return real


def _scc_keep(mission: Mission, sem: Semantics) -> dict[int, tuple[bool, ...]]:
    """Per row: which budgets matter there (those of rows in the same SCC of the row graph)."""
    return {r: tuple(k == 1 for k in ks) for r, ks in budget_roles(mission, sem).items()}


def budget_roles(mission: Mission, sem: Semantics) -> dict[int, tuple[int | None, ...]]:
    """Per row, per budgeted row b: 1 when b is in the row's SCC of the row graph (its spent
    count matters), 0 when b's SCC is strictly downstream (not entered yet: spent is 0), None
    otherwise (left behind for good: forgotten by the quotient)."""
    rows = [r.id for r in mission.rows]
    pos = {r: i for i, r in enumerate(rows)}
    succ: list[list[tuple[int, Outcome | None]]] = [[] for _ in rows]
    for row in mission.rows:
        for t in (row.ok, row.fail, row.exhausted, None if row.terminal else mission.giveup.id):
            if t is not None and mission.has_row(t):
                succ[pos[row.id]].append((pos[t], None))
    comp: dict[int, int] = {}
    for k, scc in enumerate(_sccs(succ, frozenset(range(len(rows))))):
        for i in scc:
            comp[rows[i]] = k
    reach: dict[int, set[int]] = {}
    for r in rows:
        seen = {pos[r]}
        stack = [pos[r]]
        while stack:
            for j, _ in succ[stack.pop()]:
                if j not in seen:
                    seen.add(j)
                    stack.append(j)
        reach[r] = {rows[j] for j in seen}
    return {r: tuple(1 if comp[r] == comp[b] else 0 if b in reach[r] else None
                     for b in sem.budgeted) for r in rows}


class Product:
    """The reachable product of a :class:`RunGraph` with an automaton, built breadth-first.

    Raises:
        ValueError: more than ``max_states`` product states (the caller reports UNKNOWN).
    """

    def __init__(self, graph: RunGraph, automaton: Automaton,
                 max_states: int = 2_000_000) -> None:
        self.graph = graph
        self.mission = graph.mission
        self.sem = graph.sem
        self.aut = automaton
        self.ids: dict[tuple[int, int], int] = {}
        self.pairs: list[tuple[int, int]] = []
        self.parent: list[int | None] = []
        self.succ: list[list[tuple[int, Outcome | None]]] = []
        distinct: dict[Atom, list[bool]] = {}
        for n in automaton.nodes:
            for a in n.positive | n.negative:
                if a not in distinct:
                    distinct[a] = graph.truth(a.expr)
        lits = [([distinct[a] for a in n.positive], [distinct[a] for a in n.negative])
                for n in automaton.nodes]
        self._ok = [frozenset(k for k, (pos, neg) in enumerate(lits)
                              if all(t[i] for t in pos) and not any(t[i] for t in neg))
                    for i in range(len(graph.labels))]
        self._build(max_states)

    @property
    def states(self) -> list[PState]:
        g = self.graph
        return [PState(g.labels[s][0], g.labels[s][1], n) for s, n in self.pairs]

    def _add(self, pair: tuple[int, int], parent: int | None, queue: deque[int]) -> int:
        got = self.ids.get(pair)
        if got is None:
            got = len(self.pairs)
            self.ids[pair] = got
            self.pairs.append(pair)
            self.parent.append(parent)
            self.succ.append([])
            queue.append(got)
        return got

    def _build(self, max_states: int) -> None:
        queue: deque[int] = deque()
        for n in self.aut.initial:
            if n in self._ok[0]:
                self._add((0, n), None, queue)
        gsucc, asucc = self.graph.succ, self.aut.succ
        while queue:
            i = queue.popleft()
            s, n = self.pairs[i]
            out = self.succ[i]
            for t, outcome in gsucc[s]:
                ok = self._ok[t]
                for m in asucc[n]:
                    if m in ok:
                        out.append((self._add((t, m), i, queue), outcome))
            if len(self.pairs) > max_states:
                raise ValueError(f"more than {max_states} product states")

    # ------------------------------------------------------------ emptiness

    def accepting_cycle(self, fair: bool = False) -> tuple[list[int], list[int]] | None:
        """``(path, cycle)``: a path from an initial state to ``cycle[0]`` and a cycle through
        every acceptance set (``cycle[0]`` repeated at neither end); None when there is none."""
        found: list[frozenset[int]] = []
        todo = [frozenset(range(len(self.pairs)))]
        while todo:
            allowed = todo.pop()
            for scc in _sccs(self.succ, allowed):
                if not self._nontrivial(scc):
                    continue
                if not all(any(self.pairs[i][1] in acc for i in scc)
                           for acc in self.aut.accepting):
                    continue
                if fair:
                    unfair = self._unfair_rows(scc)
                    if unfair:  # a fair run leaves these rows' ok-possible states for good
                        labels, possible = self.graph.labels, self.graph.ok_possible
                        todo.append(frozenset(
                            i for i in scc if not (possible[self.pairs[i][0]]
                                                   and labels[self.pairs[i][0]][0].row in unfair)))
                        continue
                found.append(scc)
        if not found:
            return None
        # a genuine cycle (a lasso) says more than a run that stops; then the shallowest one
        best = min(found, key=lambda c: (self._stutter_only(c), min(c)))
        return self._lasso(best)

    def _stutter_only(self, scc: frozenset[int]) -> bool:
        return all(o is None for i in scc for j, o in self.succ[i] if j in scc)

    def _nontrivial(self, scc: frozenset[int]) -> bool:
        if len(scc) > 1:
            return True
        (i,) = scc
        return any(j == i for j, _ in self.succ[i])

    def _unfair_rows(self, scc: frozenset[int]) -> set[int]:
        """Rows entered in the SCC where Success is possible, with no ok edge inside it."""
        enabled: set[int] = set()
        succeeded: set[int] = set()
        labels, possible = self.graph.labels, self.graph.ok_possible
        for i in scc:
            s = self.pairs[i][0]
            row = labels[s][0].row
            if possible[s]:
                enabled.add(row)
            if any(o is Outcome.OK and j in scc for j, o in self.succ[i]):
                succeeded.add(row)
        return enabled - succeeded

    def _lasso(self, scc: frozenset[int]) -> tuple[list[int], list[int]]:
        entry = min(scc)
        path: list[int] = []
        node: int | None = entry
        while node is not None:
            path.append(node)
            node = self.parent[node]
        path.reverse()
        cycle: list[int] = [entry]
        at = entry
        for acc in self.aut.accepting:
            if self.pairs[at][1] in acc:
                continue
            leg = self._bfs(at, scc, lambda k, a=acc: self.pairs[k][1] in a)
            cycle.extend(leg)
            at = cycle[-1]
        back = self._bfs(at, scc, lambda k: k == entry, allow_start=True)
        cycle.extend(back[:-1])
        return path, cycle

    def _bfs(self, start: int, within: frozenset[int], goal: object,
             allow_start: bool = False) -> list[int]:
        """Shortest path (excluding ``start``) inside ``within`` to a state ``goal`` accepts."""
        test = goal  # a predicate on state ids
        assert callable(test)
        prev: dict[int, int] = {}
        queue = deque([start])
        seen = {start}
        while queue:
            i = queue.popleft()
            for j, _ in self.succ[i]:
                if j not in within:
                    continue
                if test(j) and (j != start or allow_start):
                    out = [j]
                    k = i
                    while k != start:
                        out.append(k)
                        k = prev[k]
                    return out[::-1]
                if j not in seen:
                    seen.add(j)
                    prev[j] = i
                    queue.append(j)
        raise AssertionError("no path inside a strongly connected component")

    def edge(self, i: int, j: int) -> Outcome | None:
        """The outcome of the edge i -> j (a real one when there are both)."""
        found = False
        for k, o in self.succ[i]:
            if k == j:
                if o is not None:
                    return o
                found = True
        if not found:
            raise KeyError((i, j))
        return None


def _sccs(succ: list[list[tuple[int, Outcome | None]]], allowed: frozenset[int]
          ) -> list[frozenset[int]]:
    """Tarjan's SCCs of the subgraph on ``allowed`` (iterative)."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on: set[int] = set()
    stack: list[int] = []
    out: list[frozenset[int]] = []
    counter = 0
    for root in sorted(allowed):
        if root in index:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on.add(root)
        while work:
            v, k = work[-1]
            edges = succ[v]
            while k < len(edges) and edges[k][0] not in allowed:
                k += 1
            if k < len(edges):
                work[-1] = (v, k + 1)
                w = edges[k][0]
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, 0))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                out.append(frozenset(comp))
    return out
