"""The counter-free value graph: reachable (row, values) pairs of a mission, explicitly.

A mission's variable vectors are small (a few booleans, enums and bounded ints); what makes
its state space large is the product of the budget counters. Dropping the counters gives a
finite graph over (row, values) nodes in which a budgeted Fail may take both its ``fail``
edge (while ``retries > 0``) and its ``exhausted`` edge. Every real run projects onto a path
of this graph, so:

* a row with no node is unreachable, and a property that holds at every node holds;
* an infinite run ends in a cycle of the graph's suffix part (see :mod:`proofs.model.structure`),
  so a suffix SCC whose value subgraph is acyclic hosts no infinite run, and a topological
  rank of that subgraph is a ranking function;
* a path of the graph that replays on the semantics (:func:`proofs.evidence.traces.follow`) is a real
  counterexample; one that does not is left to the exact (counter) queries of z3.

Successor values are computed here, independently of :mod:`spec.semantics` (the z3
certificates re-check the sets, and the differential tests compare the engines): each
contract's solutions are cached per projection of the old state onto the variables the
contract reads, so rows with the same local situation are solved once.
"""

from __future__ import annotations

import itertools
import time
from collections import deque
from collections.abc import Mapping, Sequence

from proofs.model.structure import EdgeKind, contract_signature, strongly_connected
from spec.expr import Expr, Value, evaluate, mentioned, uses_old
from spec.model import Mission, Outcome, Row
from spec.semantics import MAX_ENUMERATION, EnumerationLimit, guard_allows

__all__ = ["Images", "Node", "ValueGraph", "missing_successor"]

Node = tuple[int, tuple[Value, ...]]
_Solved = tuple[tuple[int, ...], tuple[tuple[Value, ...], ...]]


class Images:
    """Guards and successor values of every row's outcomes, memoised on what they read."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.names = tuple(v.name for v in mission.variables)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.domains = tuple(v.domain() for v in mission.variables)
        self.physical = frozenset(v.name for v in mission.variables if v.physical)
        self._reads: dict[int, tuple[int, ...]] = {}
        self._holds: dict[tuple[int, tuple[Value, ...]], bool] = {}
        self._solved: dict[tuple[int, str, tuple[Value, ...]], _Solved] = {}
        self._shapes: dict[tuple[int, str], tuple[tuple[int, ...], tuple[int, ...]]] = {}
        self._shape_ids: dict[tuple[int, Outcome], int] = {}
        self._shape_of: dict[tuple[str, ...], int] = {}
        self._targets: dict[tuple[int, tuple[Value, ...]], tuple[tuple[Value, ...], ...]] = {}

    def holds(self, expr: Expr | None, values: tuple[Value, ...]) -> bool:
        """``expr`` (no ``old``) on ``values``; memoised per expression and what it reads."""
        if expr is None:
            return True
        key = id(expr)
        reads = self._reads.get(key)
        if reads is None:
            reads = tuple(sorted(self.index[n] for n in mentioned(expr)))
            self._reads[key] = reads
        probe = (key, tuple(values[i] for i in reads))
        got = self._holds.get(probe)
        if got is None:
            got = bool(evaluate(expr, dict(zip(self.names, values))))
            self._holds[probe] = got
        return got

    def guard(self, row: Row, outcome: Outcome, values: tuple[Value, ...]) -> bool:
        """Whether the row's guards allow ``outcome`` (the post aside)."""
        return guard_allows(row, outcome, lambda expr: self.holds(expr, values))

    def targets(self, row: Row, outcome: Outcome, values: tuple[Value, ...]
                ) -> tuple[tuple[Value, ...], ...]:
        """Every value vector ``outcome`` can leave (empty when it is impossible); memoised
        per row shape (rows with the same contracts share answers: a table of repeated
        blocks asks each question once per block shape, not once per row)."""
        return self.shaped(self.shape(row, outcome), row, outcome, values)

    def shape(self, row: Row, outcome: Outcome) -> int:
        """The number of ``outcome``'s row shape (rows alike: the same
        :func:`~proofs.model.structure.contract_signature`)."""
        shape = self._shape_ids.get((row.id, outcome))
        if shape is None:
            sig = contract_signature(row, outcome)
            shape = self._shape_of.setdefault(sig, len(self._shape_of))
            self._shape_ids[(row.id, outcome)] = shape
        return shape

    def shaped(self, shape: int, row: Row, outcome: Outcome, values: tuple[Value, ...]
               ) -> tuple[tuple[Value, ...], ...]:
        """:meth:`targets` with ``shape`` = :meth:`shape` of (row, outcome) already known."""
        key = (shape, values)
        got = self._targets.get(key)
        if got is None:
            got = self._targets[key] = self._targets_of(row, outcome, values)
        return got

    def _targets_of(self, row: Row, outcome: Outcome, values: tuple[Value, ...]
                    ) -> tuple[tuple[Value, ...], ...]:
        if not self.guard(row, outcome, values):
            return ()
        if outcome is Outcome.GIVEUP:
            return (values,)
        if outcome is Outcome.OK:
            expr = row.post.expr if row.post else None
            changeable = frozenset(self.names)
        else:
            expr = row.on_fail.expr if row.on_fail else None
            changeable = frozenset(self.names) - self.physical
        if expr is None:
            return (values,)
        free, combos = self._solve(row.id, outcome, expr, changeable, values)
        out = []
        for combo in combos:
            new = list(values)
            for i, x in zip(free, combo):
                new[i] = x
            out.append(tuple(new))
        return tuple(out)

    def _solve(self, row_id: int, outcome: Outcome, expr: Expr, changeable: frozenset[str],
               values: tuple[Value, ...]) -> _Solved:
        """The free variables' indices and their solutions; they depend on the old state only
        through ``old(...)`` reads and the mentioned variables that may not change."""
        shape = self._shapes.get((row_id, outcome.value))
        if shape is None:
            said = mentioned(expr)
            shape = (tuple(sorted(self.index[n] for n in said & changeable)),
                     tuple(sorted(self.index[n] for n in uses_old(expr) | (said - changeable))))
            self._shapes[(row_id, outcome.value)] = shape
        free, reads = shape
        key = (row_id, outcome.value, tuple(values[i] for i in reads))
        got = self._solved.get(key)
        if got is not None:
            return got
        count = 1
        for i in free:
            count *= len(self.domains[i])
        if count > MAX_ENUMERATION:
            field = "post" if outcome is Outcome.OK else "on_fail"
            raise EnumerationLimit(f"rows[{row_id}].{field}", count)
        old = dict(zip(self.names, values))
        combos = []
        for combo in itertools.product(*(self.domains[i] for i in free)):
            new = dict(old)
            new.update((self.names[i], x) for i, x in zip(free, combo))
            if evaluate(expr, new, old):
                combos.append(combo)
        got = (free, tuple(combos))
        self._solved[key] = got
        return got


def _moves(mission: Mission, row: Row) -> dict[Outcome, tuple[tuple[EdgeKind, int], ...]]:
    """The counter-free edges each outcome may take (missing successors left out)."""
    fail: list[tuple[EdgeKind, int]] = []
    if row.retries is None:
        if row.fail is not None:
            fail.append((EdgeKind.FAIL, row.fail))
    else:
        if row.retries > 0 and row.fail is not None:
            fail.append((EdgeKind.RETRY, row.fail))
        if row.exhausted is not None:
            fail.append((EdgeKind.EXHAUSTED, row.exhausted))
    return {Outcome.OK: () if row.ok is None else ((EdgeKind.OK, row.ok),),
            Outcome.FAIL: tuple(fail),
            Outcome.GIVEUP: ((EdgeKind.GIVEUP, mission.giveup.id),)}


def missing_successor(row: Row, outcome: Outcome) -> bool:
    """Whether ``outcome`` may find no successor (for a budget: at some counter value)."""
    if outcome is Outcome.OK:
        return row.ok is None
    if outcome is Outcome.FAIL:
        if row.retries is None:
            return row.fail is None
        return (row.retries > 0 and row.fail is None) or row.exhausted is None
    return False


_OUTCOMES = tuple(Outcome)
#: the outcome each counter-free edge kind belongs to (see :func:`_moves`)
_OUTCOME = {EdgeKind.OK: Outcome.OK, EdgeKind.FAIL: Outcome.FAIL, EdgeKind.RETRY: Outcome.FAIL,
            EdgeKind.EXHAUSTED: Outcome.FAIL, EdgeKind.GIVEUP: Outcome.GIVEUP}


class _Reuse:
    """Rows whose edges a refined :class:`ValueGraph` copies from its base graph, and how
    the base's spent tuples map onto the refined graph's."""

    __slots__ = ("_width", "embedded", "places", "rows")

    def __init__(self, rows: frozenset[int], places: tuple[int, ...], width: int) -> None:
        #: ``places[k]``: where the base's k-th tracked budget sits in the refined tuple
        self.rows, self.places, self._width = rows, places, width
        #: base spent tuple -> this graph's (filled by :meth:`embed`)
        self.embedded: dict[tuple[int, ...], tuple[int, ...]] = {}

    def __contains__(self, row_id: int) -> bool:
        return row_id in self.rows

    def embed(self, old: tuple[int, ...]) -> tuple[int, ...]:
        """A base spent tuple as this graph's (the newly tracked budgets at 0)."""
        got = self.embedded.get(old)
        if got is None:
            new = [0] * self._width
            for p, n in zip(self.places, old):
                new[p] = n
            got = self.embedded[old] = tuple(new)
        return got


class ValueGraph:
    """Breadth-first exploration of the counter-free graph from the initial state.

    ``complete`` is False when ``max_nodes`` or the deadline (a ``time.perf_counter`` value,
    then ``timed_out``) cut it short; then nothing it says is a proof.

    ``tracked`` (budgeted row ids, with ``scc_of``: each row's SCC of the row graph) makes
    those budgets exact: a node then also carries how much of each tracked budget of its own
    SCC is spent (``spent[i]``, one entry per ``tracked`` row, 0 outside the node's SCC, reset
    on entering an SCC: the counter quotient of ``docs/checker.md``), so a tracked Fail takes
    its ``fail`` edge while the budget lasts and its ``exhausted`` edge after. Untracked
    budgets stay abstracted (both edges). Either way every real run projects onto a path;
    with every budget tracked the graph is the quotiented state space itself.
    """

    def __init__(self, mission: Mission, images: Images, *, max_nodes: int,
                 deadline: float | None = None, tracked: Sequence[int] = (),
                 scc_of: Mapping[int, int] | None = None,
                 base: ValueGraph | None = None) -> None:
        self.mission, self.images = mission, images
        self.tracked = tuple(sorted(tracked))
        self._scc_of = scc_of
        if self.tracked and scc_of is None:
            raise ValueError("tracked budgets need the rows' SCCs (scc_of)")
        self.nodes: list[Node] = []
        self.spent: list[tuple[int, ...]] = []
        self.ids: dict[tuple[int, tuple[Value, ...], tuple[int, ...]], int] = {}
        self.parent: list[tuple[int, Outcome] | None] = []
        self.succ: list[list[tuple[int, EdgeKind]]] = []
        self.maybe_stuck: list[int] = []  # nodes stuck for some counter values
        self.complete = True
        self.timed_out = False
        # searches asked twice (refinement's first round repeats its caller's): memoised
        self._paths: dict[tuple[str, frozenset[int], frozenset[EdgeKind]], list[int] | None] = {}
        reuse = self._reusable(base)
        pos = {b: k for k, b in enumerate(self.tracked)}
        zero = (0,) * len(self.tracked)
        start: Node = (mission.start.id, tuple(v.init for v in mission.variables))
        self._add(start, zero, None)
        queue = deque([0])
        popped = 0
        # per row: the row, its pre, and per outcome its shape (for Images) and edges
        plans = {r.id: (r, r.pre.expr if r.pre is not None else None,
                        tuple((o, images.shape(r, o), edges[o], missing_successor(r, o))
                              for o in _OUTCOMES))
                 for r in mission.rows if not r.terminal for edges in (_moves(mission, r),)}
        ids, nodes, spents, succs = self.ids, self.nodes, self.spent, self.succ
        embedded = reuse.embedded if reuse is not None else {}
        while queue:
            popped += 1
            if len(nodes) > max_nodes:
                self.complete = False
                break
            if deadline is not None and popped % 128 == 0 \
                    and time.perf_counter() > deadline:
                self.complete, self.timed_out = False, True
                break
            i = queue.popleft()
            row_id, values = nodes[i]
            spent = spents[i]
            plan = plans.get(row_id)
            if plan is None:  # GOAL, GIVEUP
                continue
            out = succs[i]
            if reuse is not None and row_id in reuse:
                # the same node of ``base`` has the same edges (see _reusable)
                assert base is not None
                old = base.ids[(row_id, values, tuple(spent[p] for p in reuse.places))]
                for j, kind in base.succ[old]:
                    was = base.spent[j]
                    dst, vec = base.nodes[j]
                    key = (dst, vec, embedded.get(was) or reuse.embed(was))
                    got = ids.get(key)
                    if got is None:
                        got = self._new(key, (i, _OUTCOME[kind]))
                        queue.append(got)
                    out.append((got, kind))
                if old in base.stuck_nodes:
                    self.maybe_stuck.append(i)
                continue
            row, pre, outcomes = plan
            stuck = pre is not None and not images.holds(pre, values)
            possible = False
            k = pos.get(row_id)
            for outcome, shape, edges, missing in outcomes:
                vecs = images.shaped(shape, row, outcome, values)
                if not vecs:
                    continue
                possible = True
                after = spent
                if k is not None and outcome is Outcome.FAIL:
                    assert row.retries is not None
                    if spent[k] < row.retries:
                        edges = ((EdgeKind.RETRY, row.fail),) if row.fail is not None else ()
                        stuck = stuck or row.fail is None
                        after = spent[:k] + (spent[k] + 1,) + spent[k + 1:]
                    else:
                        edges = ((EdgeKind.EXHAUSTED, row.exhausted),) \
                            if row.exhausted is not None else ()
                        stuck = stuck or row.exhausted is None
                else:
                    stuck = stuck or missing
                for kind, dst in edges:
                    nxt = after if not self.tracked or scc_of is None \
                        or scc_of[dst] == scc_of[row_id] else zero
                    for vec in vecs:
                        key = (dst, vec, nxt)
                        got = ids.get(key)
                        if got is None:
                            got = self._new(key, (i, outcome))
                            queue.append(got)
                        out.append((got, kind))
            if stuck or not possible:
                self.maybe_stuck.append(i)
        self.stuck_nodes: frozenset[int] = frozenset(self.maybe_stuck)
        self.by_row: dict[int, list[int]] = {}
        for i, (row_id, _) in enumerate(self.nodes):
            self.by_row.setdefault(row_id, []).append(i)

    def _reusable(self, base: ValueGraph | None) -> _Reuse | None:
        """What of ``base`` (a complete graph of the same mission tracking a subset of these
        budgets) this graph can copy: the edges of every row whose SCC has no budget tracked
        here but not there. Such a node's spent counters are ``base``'s (a newly tracked
        budget is 0 outside its own SCC, and entering an SCC resets it), its successors are
        computed from the same values and counters, so they are ``base``'s in the same
        order: the graph is the one a fresh exploration builds, node for node."""
        if base is None:
            return None
        if not base.complete or base.mission is not self.mission \
                or not set(base.tracked) <= set(self.tracked) \
                or (base.tracked and base._scc_of is not self._scc_of):
            raise ValueError("base must be a complete graph of the same mission whose "
                             "tracked budgets are a subset of these")
        scc_of = self._scc_of
        fresh = set(self.tracked) - set(base.tracked)
        if fresh and scc_of is None:
            raise ValueError("tracked budgets need the rows' SCCs (scc_of)")
        touched = {scc_of[b] for b in fresh} if scc_of is not None else set()
        rows = frozenset(r.id for r in self.mission.rows
                         if scc_of is None or scc_of[r.id] not in touched)
        where = {b: k for k, b in enumerate(self.tracked)}
        return _Reuse(rows, tuple(where[b] for b in base.tracked), len(self.tracked))

    def _add(self, node: Node, spent: tuple[int, ...], parent: tuple[int, Outcome] | None
             ) -> tuple[int, bool]:
        key = (node[0], node[1], spent)
        got = self.ids.get(key)
        if got is not None:
            return got, False
        return self._new(key, parent), True

    def _new(self, key: tuple[int, tuple[Value, ...], tuple[int, ...]],
             parent: tuple[int, Outcome] | None) -> int:
        """A node not seen yet (``key``: row, values, spent)."""
        i = len(self.nodes)
        self.ids[key] = i
        self.nodes.append((key[0], key[1]))
        self.spent.append(key[2])
        self.parent.append(parent)
        self.succ.append([])
        return i

    def values_at(self, row: int) -> list[tuple[Value, ...]]:
        """The distinct value vectors reached at ``row`` (whatever the tracked budgets)."""
        return list(dict.fromkeys(self.nodes[i][1] for i in self.by_row.get(row, ())))

    def known_spent(self, i: int) -> dict[int, int]:
        """The tracked budgets of node ``i``'s own SCC and how much of each is spent there
        (what a replay must match; the rest of ``spent`` is 0 by the quotient)."""
        if not self.tracked or self._scc_of is None:
            return {}
        here = self._scc_of[self.nodes[i][0]]
        return {b: n for b, n in zip(self.tracked, self.spent[i]) if self._scc_of[b] == here}

    def path(self, i: int) -> list[int]:
        """The breadth-first (shortest) path of node ids from the start to ``i``."""
        out = [i]
        while (link := self.parent[out[-1]]) is not None:
            out.append(link[0])
        return out[::-1]

    def path_avoiding(self, targets: set[int], avoid: frozenset[EdgeKind]) -> list[int] | None:
        """A shortest path of node ids from the start to a node of ``targets`` that uses no
        edge of the kinds in ``avoid`` (e.g. exhausted edges, which need a spent budget)."""
        key = ("avoiding", frozenset(targets), avoid)
        if key not in self._paths:
            self._paths[key] = self._path_avoiding(targets, avoid)
        got = self._paths[key]
        return None if got is None else list(got)

    def _path_avoiding(self, targets: set[int], avoid: frozenset[EdgeKind]
                       ) -> list[int] | None:
        parent: dict[int, int | None] = {0: None}
        todo = deque([0])
        while todo:
            i = todo.popleft()
            if i in targets:
                out = [i]
                while (p := parent[out[-1]]) is not None:
                    out.append(p)
                return out[::-1]
            for j, kind in self.succ[i]:
                if kind not in avoid and j not in parent:
                    parent[j] = i
                    todo.append(j)
        return None

    def path_fewest(self, targets: set[int], costly: frozenset[EdgeKind]) -> list[int] | None:
        """A path of node ids from the start to a node of ``targets`` that uses as few edges
        of the kinds in ``costly`` as possible (0-1 breadth-first search): with exhausted
        edges costly, the path a budget most likely allows."""
        key = ("fewest", frozenset(targets), costly)
        if key not in self._paths:
            self._paths[key] = self._path_fewest(targets, costly)
        got = self._paths[key]
        return None if got is None else list(got)

    def _path_fewest(self, targets: set[int], costly: frozenset[EdgeKind]) -> list[int] | None:
        cost: dict[int, int] = {0: 0}
        parent: dict[int, int | None] = {0: None}
        todo: deque[int] = deque([0])
        done: set[int] = set()
        while todo:
            i = todo.popleft()
            if i in done:
                continue
            done.add(i)
            if i in targets:
                out = [i]
                while (p := parent[out[-1]]) is not None:
                    out.append(p)
                return out[::-1]
            for j, kind in self.succ[i]:
                c = cost[i] + (kind in costly)
                if j not in cost or c < cost[j]:
                    cost[j], parent[j] = c, i
                    if kind in costly:
                        todo.append(j)
                    else:
                        todo.appendleft(j)
        return None

    def subgraph_sccs(self, rows: Sequence[int], kinds: frozenset[EdgeKind]
                      ) -> tuple[list[list[int]], dict[int, list[int]]]:
        """SCCs (sinks first) of the nodes at ``rows`` under edges of ``kinds`` among them."""
        members = {i for r in rows for i in self.by_row.get(r, ())}
        succ = {i: [j for j, k in self.succ[i] if k in kinds and j in members]
                for i in sorted(members)}
        return strongly_connected(sorted(members), succ), succ
