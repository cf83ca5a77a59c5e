"""Bounded model checking: short witnesses and counterexamples as concrete traces.

Two forms, both over the same transition formulas as the Horn encoding:

* :func:`shortest_path` unrolls the whole transition relation (row as an integer, every budget
  counter global) one step at a time on an incremental solver, so the first hit is a shortest
  path — the same length the explicit engine's breadth-first search finds;
* :func:`follow_rows` checks one given row path (a path of the row graph, e.g. the shortest
  one to GOAL) and fills in the values; it scales to long paths in big tables because each step
  is a single edge formula and the budget counters along a fixed path are known statically.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Sequence

import z3

from proofs.evidence.traces import Fact, follow, make_trace
from proofs.model.encoding import Encoding
from proofs.model.structure import Edge, EdgeKind, RowGraph
from proofs.verdict import Trace
from spec.model import Mission
from spec.semantics import Semantics

__all__ = ["follow_rows", "row_path", "shortest_path"]


def _solver(ctx: z3.Context, timeout: float | None) -> z3.Solver:
    s = z3.Solver(ctx=ctx)
    s.set("random_seed", 0)
    if timeout is not None:
        s.set("timeout", max(1, int(timeout * 1000)))
    return s


def _trace(sem: Semantics, facts: list[Fact]) -> Trace | None:
    got = follow(sem, facts)
    if got is None:
        return None
    states, outcomes = got
    why = sem.stuck(states[-1])
    return make_trace(sem, states, outcomes, stuck=why.message if why else None)


def shortest_path(mission: Mission, enc: Encoding, graph: RowGraph, sem: Semantics,
                  targets: Collection[int], max_depth: int, timeout: float | None = None
                  ) -> Trace | None:
    """A shortest run to a row in ``targets`` of at most ``max_depth`` steps, or None."""
    ctx = enc.ctx
    budgeted = [r.id for r in mission.rows if r.retries is not None]
    solver = _solver(ctx, timeout)

    def frame(k: int) -> tuple[z3.ArithRef, list[z3.ExprRef], dict[int, z3.ArithRef]]:
        return (z3.Int(f"row@{k}", ctx), enc.vector(f"@{k}"),
                {b: z3.Int(f"spent{b}@{k}", ctx) for b in budgeted})

    frames = [frame(0)]
    row0, v0, c0 = frames[0]
    solver.add(row0 == mission.start.id, enc.initial(v0), *[c == 0 for c in c0.values()])
    edges = [e for e in graph.edges if e.dst is not None]
    for k in range(max_depth + 1):
        row, v, c = frames[k]
        hit = z3.Or(*[row == t for t in targets]) if targets else z3.BoolVal(False, ctx)
        answer = solver.check(hit)
        if answer == z3.sat:
            model = solver.model()
            facts: list[Fact] = []
            for rk, vk, ck in frames:
                values = enc.values([model.eval(x, model_completion=True) for x in vk])
                known = {b: model.eval(x, model_completion=True).as_long()
                         for b, x in ck.items()}
                facts.append((model.eval(rk).as_long(), values, known))
            return _trace(sem, facts)
        if answer == z3.unknown or k == max_depth:
            return None
        frames.append(frame(k + 1))
        row2, v2, c2 = frames[k + 1]
        steps = []
        for e in edges:
            parts = [row == e.src, row2 == e.dst,
                     enc.effect(mission.row(e.src), e.kind.outcome, v, v2)]
            for b in budgeted:
                if e.kind is EdgeKind.RETRY and b == e.src:
                    retries = mission.row(b).retries
                    parts += [c[b] < retries, c2[b] == c[b] + 1]
                elif e.kind is EdgeKind.EXHAUSTED and b == e.src:
                    parts += [c[b] >= mission.row(b).retries, c2[b] == c[b]]
                else:
                    parts.append(c2[b] == c[b])
            steps.append(z3.And(*parts))
        solver.add(z3.Or(*steps))
    return None


def row_path(graph: RowGraph, targets: Collection[int]) -> list[Edge] | None:
    """A shortest path of the row graph from START to a row in ``targets`` (edges in order),
    avoiding exhausted edges (they need a spent budget) when it can."""
    return _row_path(graph, targets, False) or _row_path(graph, targets, True)


def _row_path(graph: RowGraph, targets: Collection[int], exhausted: bool
              ) -> list[Edge] | None:
    start = graph.mission.start.id
    parent: dict[int, Edge | None] = {start: None}
    todo = deque([start])
    while todo:
        row = todo.popleft()
        if row in targets:
            path: list[Edge] = []
            while (e := parent[row]) is not None:
                path.append(e)
                row = e.src
            return path[::-1]
        for e in graph.out.get(row, ()):
            if e.kind is EdgeKind.EXHAUSTED and not exhausted:
                continue
            if e.dst is not None and e.dst not in parent:
                parent[e.dst] = e
                todo.append(e.dst)
    return None


def follow_rows(mission: Mission, enc: Encoding, sem: Semantics, path: Sequence[Edge],
                timeout: float | None = None) -> Trace | None:
    """Values for a run along ``path`` (None when the contracts rule it out)."""
    spent: dict[int, int] = {}
    for e in path:
        retries = mission.row(e.src).retries
        if e.kind is EdgeKind.RETRY:
            assert retries is not None
            if spent.get(e.src, 0) >= retries:
                return None
            spent[e.src] = spent.get(e.src, 0) + 1
        elif e.kind is EdgeKind.EXHAUSTED and spent.get(e.src, 0) < (retries or 0):
            return None
    vecs = [enc.vector(f"@{k}") for k in range(len(path) + 1)]
    solver = _solver(enc.ctx, timeout)
    solver.add(enc.initial(vecs[0]))
    for k, e in enumerate(path):
        solver.add(enc.effect(mission.row(e.src), e.kind.outcome, vecs[k], vecs[k + 1]))
    if solver.check() != z3.sat:
        return None
    model = solver.model()
    rows = [mission.start.id] + [e.dst for e in path if e.dst is not None]
    facts: list[Fact] = [
        (row, enc.values([model.eval(x, model_completion=True) for x in vec]), {})
        for row, vec in zip(rows, vecs)]
    return _trace(sem, facts)
