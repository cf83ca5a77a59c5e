"""The row graph of a mission and the graph facts the checkers build on.

Pure graph work, no solver: labelled edges of the transition table, strongly connected
components (iterative Tarjan), the *suffix graph* whose cycles are the only places an infinite
run can stay, elementary cycles and a feedback vertex set.

The termination argument (see ``docs/checker.md``): a budgeted Fail edge ("retry" below) is
followed at most N times over a run, so every infinite run eventually uses only ok edges,
unbudgeted Fail edges and exhausted edges. Those edges form the suffix graph; only its
nontrivial SCCs can host an infinite run.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

from spec.model import Mission, Outcome, Row, RowKind

__all__ = [
    "Edge",
    "EdgeKind",
    "RowGraph",
    "contract_signature",
    "elementary_cycles",
    "feedback_vertices",
    "strongly_connected",
]


def contract_signature(row: Row, outcome: Outcome) -> tuple[str, ...]:
    """What a row's ``outcome`` does, whatever its id and successors: guard (kind, ``pre``,
    ``ok_if``, ``fail_if``, give-up), contract (``post`` or ``on_fail``). Rows with the same
    signature allow the same values and leave the same successor values. Contracts are
    compared by their source text (one mission's parser makes the same expression of the same
    text; ``repr`` of the expression tree cost seconds on 10,000 rows)."""
    texts = tuple("" if c is None else c.text
                  for c in (row.pre, row.ok_if, row.fail_if, row.post, row.on_fail))
    return (outcome.value, row.kind.value, str(row.can_give_up)) + texts


class EdgeKind(str, Enum):
    OK = "ok"
    FAIL = "fail"  # a Fail edge without budget
    RETRY = "retry"  # a budgeted Fail edge while the budget lasts
    EXHAUSTED = "exhausted"  # a budgeted Fail edge once the budget is spent
    GIVEUP = "giveup"

    @property
    def outcome(self) -> Outcome:
        if self is EdgeKind.OK:
            return Outcome.OK
        if self is EdgeKind.GIVEUP:
            return Outcome.GIVEUP
        return Outcome.FAIL


@dataclass(frozen=True, slots=True)
class Edge:
    """A labelled edge of the row graph (``dst`` is None where the table leaves it open)."""

    src: int
    kind: EdgeKind
    dst: int | None

    def __str__(self) -> str:
        return f"{self.src} -{self.kind.value}-> {self.dst}"


def strongly_connected(nodes: Sequence[int], succ: Mapping[int, Sequence[int]]
                       ) -> list[list[int]]:
    """SCCs in reverse topological order (sinks first), by an iterative Tarjan."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    out: list[list[int]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work: list[tuple[int, int]] = [(root, 0)]
        while work:
            node, i = work.pop()
            if i == 0:
                index[node] = low[node] = counter
                counter += 1
                stack.append(node)
                on_stack.add(node)
            kids = succ.get(node, ())
            recurse = False
            while i < len(kids):
                kid = kids[i]
                i += 1
                if kid not in index:
                    work.append((node, i))
                    work.append((kid, 0))
                    recurse = True
                    break
                if kid in on_stack:
                    low[node] = min(low[node], index[kid])
            if recurse:
                continue
            if low[node] == index[node]:
                comp: list[int] = []
                while True:
                    top = stack.pop()
                    on_stack.discard(top)
                    comp.append(top)
                    if top == node:
                        break
                out.append(sorted(comp))
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
    return out


def elementary_cycles(edges: Iterable[Edge], limit: int = 32) -> list[tuple[Edge, ...]]:
    """Up to ``limit`` elementary cycles (no row twice) of an edge set, smallest rows first.

    Each cycle starts at its smallest row; labelled edges make parallel edges distinct cycles.
    """
    out_edges: dict[int, list[Edge]] = {}
    for e in edges:
        if e.dst is not None:
            out_edges.setdefault(e.src, []).append(e)
    for lst in out_edges.values():
        lst.sort(key=lambda e: (e.dst if e.dst is not None else -1, e.kind.value))
    found: list[tuple[Edge, ...]] = []
    for start in sorted(out_edges):
        # DFS over simple paths from start through rows > start.
        path: list[Edge] = []
        on_path = {start}
        iters: list[tuple[int, int]] = [(start, 0)]
        while iters and len(found) < limit:
            node, i = iters.pop()
            lst = out_edges.get(node, [])
            if i < len(lst):
                iters.append((node, i + 1))
                e = lst[i]
                assert e.dst is not None
                if e.dst == start:
                    found.append(tuple(path) + (e,))
                elif e.dst > start and e.dst not in on_path:
                    path.append(e)
                    on_path.add(e.dst)
                    iters.append((e.dst, 0))
            elif path:
                last = path.pop()
                on_path.discard(last.dst if last.dst is not None else -1)
        if len(found) >= limit:
            break
    return found


def feedback_vertices(nodes: Sequence[int], edges: Iterable[Edge]) -> list[int]:
    """A set of rows that every cycle of ``edges`` passes through (greedy, not minimum)."""
    live = set(nodes)
    edge_list = [e for e in edges if e.dst is not None and e.src in live and e.dst in live]
    chosen: list[int] = []
    while True:
        succ: dict[int, list[int]] = {}
        loops: set[int] = set()
        for e in edge_list:
            assert e.dst is not None
            if e.src in live and e.dst in live:
                succ.setdefault(e.src, []).append(e.dst)
                if e.src == e.dst:
                    loops.add(e.src)
        comps = [c for c in strongly_connected(sorted(live), succ)
                 if len(c) > 1 or c[0] in loops]
        if not comps:
            return sorted(chosen)
        for comp in comps:
            members = set(comp)
            degree = {n: 0 for n in comp}
            for e in edge_list:
                if e.src in members and e.dst in members:
                    degree[e.src] += 1
                    degree[e.dst] += 1
            best = min(comp, key=lambda n: (-(n in loops), -degree[n], n))
            chosen.append(best)
            live.discard(best)


class RowGraph:
    """Labelled edges of a mission's table, its SCCs and its suffix graph."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        giveup = mission.giveup.id
        edges: list[Edge] = []
        for row in mission.rows:
            if row.terminal:
                continue
            edges.append(Edge(row.id, EdgeKind.OK, row.ok))
            # Outcomes the row's kind rules out whatever the state (see Semantics.guard).
            can_fail = row.kind is RowKind.ACTION or row.fail_if is not None \
                or row.ok_if is not None
            if not can_fail:
                pass
            elif row.retries is None:
                edges.append(Edge(row.id, EdgeKind.FAIL, row.fail))
            else:
                edges.append(Edge(row.id, EdgeKind.RETRY, row.fail))
                edges.append(Edge(row.id, EdgeKind.EXHAUSTED, row.exhausted))
            if row.can_give_up:
                edges.append(Edge(row.id, EdgeKind.GIVEUP, giveup))
        self.edges: tuple[Edge, ...] = tuple(edges)
        self.out: dict[int, tuple[Edge, ...]] = {}
        for e in edges:
            self.out[e.src] = self.out.get(e.src, ()) + (e,)
        ids = [r.id for r in mission.rows]
        succ = {r: sorted({e.dst for e in self.out.get(r, ()) if e.dst is not None})
                for r in ids}
        self.sccs: list[list[int]] = strongly_connected(ids, succ)
        self.scc_of: dict[int, int] = {r: i for i, c in enumerate(self.sccs) for r in c}
        self.reachable: frozenset[int] = _reach(mission.start.id, succ)

    def same_scc(self, a: int, b: int) -> bool:
        return self.scc_of[a] == self.scc_of[b]

    def scc_members(self, row: int) -> list[int]:
        return self.sccs[self.scc_of[row]]

    def suffix_edges(self) -> list[Edge]:
        """Edges an infinite run can keep using forever: ok, unbudgeted fail, exhausted."""
        keep = (EdgeKind.OK, EdgeKind.FAIL, EdgeKind.EXHAUSTED)
        return [e for e in self.edges if e.kind in keep and e.dst is not None
                and not self.mission.row(e.dst).terminal]

    def suffix_components(self) -> list[tuple[list[int], list[Edge]]]:
        """Nontrivial SCCs of the suffix graph that the start row can reach, with their edges."""
        edges = [e for e in self.suffix_edges() if e.src in self.reachable]
        succ: dict[int, list[int]] = {}
        for e in edges:
            assert e.dst is not None
            succ.setdefault(e.src, []).append(e.dst)
        nodes = sorted({e.src for e in edges})
        comps = list(reversed(strongly_connected(nodes, succ)))
        comp_of = {r: k for k, comp in enumerate(comps) for r in comp}
        inner: dict[int, list[Edge]] = {}
        for e in edges:
            k = comp_of.get(e.src)
            if k is not None and k == comp_of.get(e.dst if e.dst is not None else -1):
                inner.setdefault(k, []).append(e)
        return [(comp, inner[k]) for k, comp in enumerate(comps) if k in inner]

    def cut_edges(self) -> list[Edge]:
        """Budgeted Fail edges: each runs at most ``retries`` times, so no cycle lives on them."""
        return [e for e in self.edges if e.kind is EdgeKind.RETRY and e.dst is not None]


def _reach(start: int, succ: Mapping[int, Sequence[int]]) -> frozenset[int]:
    seen = {start}
    todo = [start]
    while todo:
        node = todo.pop()
        for nxt in succ.get(node, ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return frozenset(seen)
