"""Budget refinement: what the counter-free value graph leaves open, decided per SCC.

The counter-free value graph (:mod:`proofs.model.valuesets`) lets every budgeted Fail take both its
``fail`` and its ``exhausted`` edge. When a bad node (or a GOAL node) is in that graph but none
of its first paths replays on the semantics, some budget is what blocks them. Instead of one
exact whole-table Spacer query, this module makes exactly those budgets exact:

1. walk each tried graph path with real budget counters (the semantics' rule: while a budget
   lasts a Fail *must* take ``fail``, after that ``exhausted``); a row where the path takes the
   other edge is a **blocking budget**;
2. rebuild the value graph with the blocking budgets *tracked*: their counters become part of
   the nodes of their own SCC of the row graph, starting at 0 on entry (the counter quotient of
   ``docs/checker.md``: a run never re-enters an SCC it has left), so they are composed along
   the SCC DAG — an SCC's exit values are what its exact counters allow, and every later SCC
   starts from those;
3. repeat on the refined graph. No bad node left: PROVED, with the refined node sets as an
   invariant over the exact Horn predicates (values and SCC-local counters); a path that
   replays: REFUTED with that trace (certificates: :mod:`proofs.evidence.counter_certificates`).

Every refined graph still over-approximates the real runs (untracked budgets stay abstract)
and each round tracks at least one more budget, so the loop ends; with every budget tracked the
graph is the quotiented state space itself. Past :data:`MAX_ROUNDS` or the node cap the caller
falls back to the exact z3 query.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from proofs.model.structure import EdgeKind
from proofs.model.valuesets import Images, ValueGraph
from proofs.verdict import Trace
from spec.model import Mission

__all__ = ["MAX_ROUNDS", "NodeTest", "Refined", "blocking_budgets", "refine"]

#: Refinement rounds (each tracks at least one more budget) before the exact z3 fallback.
MAX_ROUNDS = 8

_FREE = frozenset({EdgeKind.OK, EdgeKind.FAIL, EdgeKind.GIVEUP})

#: ``bad(graph, node)``: whether a node of a (refined) value graph is bad.
NodeTest = Callable[[ValueGraph, int], bool]


@dataclass(frozen=True)
class Refined:
    """The last graph of a refinement, its bad nodes (none: proved) and a real trace to one
    of them (refuted), or ``graph`` None when refinement gave up (the caller asks z3)."""

    graph: ValueGraph | None
    hits: tuple[int, ...] = ()
    trace: Trace | None = None
    rounds: int = 0


def blocking_budgets(mission: Mission, vg: ValueGraph, path: Sequence[int]) -> set[int]:
    """Budgeted rows at which ``path`` (node ids from the start) takes an edge its real
    counters forbid: a retry once the budget is spent, or an exhausted edge before."""
    spent: dict[int, int] = {}
    out: set[int] = set()
    for a, b in zip(path, path[1:]):
        kinds = {k for j, k in vg.succ[a] if j == b}
        if kinds & _FREE:
            continue
        row = mission.row(vg.nodes[a][0])
        if row.retries is None:
            continue
        n = spent.get(row.id, 0)
        if EdgeKind.RETRY in kinds and n < row.retries:
            spent[row.id] = n + 1
        elif EdgeKind.EXHAUSTED in kinds and n >= row.retries:
            continue
        else:
            out.add(row.id)
            if EdgeKind.RETRY in kinds:
                spent[row.id] = n + 1
    return out


def refine(mission: Mission, images: Images, scc_of: dict[int, int], start: ValueGraph,
           bad: NodeTest, rows: set[int], attempt: Callable[[ValueGraph, list[int]],
                                                            tuple[Trace | None, list[list[int]]]],
           *, max_nodes: int, deadline: float | None) -> Refined:
    """Track blocking budgets until the bad nodes at ``rows`` vanish or one replays.

    ``attempt(graph, hits)`` tries the graph paths to ``hits`` on the semantics and returns a
    real trace, or None and the paths it tried (their blocking budgets are tracked next).
    """
    vg = start
    tracked: set[int] = set(vg.tracked)
    for rounds in range(1, MAX_ROUNDS + 1):
        hits = [i for r in sorted(rows) for i in vg.by_row.get(r, ()) if bad(vg, i)]
        _trace, tried = attempt(vg, hits)
        votes: dict[int, int] = {}
        for k, path in enumerate(tried):
            found = blocking_budgets(mission, vg, path)
            last = mission.row(vg.nodes[path[-1]][0])
            if last.retries is not None:  # e.g. stuck only for some counter values
                found.add(last.id)
            for b in found - tracked:  # the first paths (fewest exhausted edges) weigh most
                votes[b] = votes.get(b, 0) + (len(tried) if k < 2 else 1)
        # the budgets that block the most paths tried: a small graph, few rounds
        top = max(votes.values(), default=0)
        new = {b for b, k in votes.items() if k == top}
        if not new:
            return Refined(None, rounds=rounds)
        tracked |= new
        vg = ValueGraph(mission, images, max_nodes=max_nodes, deadline=deadline,
                        tracked=sorted(tracked), scc_of=scc_of, base=vg)
        if not vg.complete:
            return Refined(None, rounds=rounds)
        hits = [i for r in sorted(rows) for i in vg.by_row.get(r, ()) if bad(vg, i)]
        if not hits:
            return Refined(vg, (), None, rounds)
        trace, _tried = attempt(vg, hits)
        if trace is not None:
            return Refined(vg, tuple(hits), trace, rounds)
    return Refined(None, rounds=MAX_ROUNDS)
