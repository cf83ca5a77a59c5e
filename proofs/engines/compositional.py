"""Obligations decided on the value graph, with z3 for what the structure cannot decide.

The value graph (:mod:`proofs.model.valuesets`) is the counter-free abstraction over (row, values);
budgets only matter inside their SCC of the row graph (``docs/checker.md``, the counter
quotient), and the abstraction forgets them altogether. So:

* **proofs** come from the graph directly: a property that holds at every node holds; the
  node sets become per-row invariants that a fresh solver re-checks
  (:mod:`proofs.evidence.value_certificates`); a suffix SCC with an acyclic value subgraph cannot host
  an infinite run, and its topological ranks are the ranking function;
* **refutations** are graph paths replayed on the semantics (budgets included); when none of
  the first few replays (a budget is what blocks them), the exact z3 queries decide: Spacer
  with SCC-local counters, restricted to the rows that can reach the bad rows, and the exact
  liveness-to-safety tier for cycles.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import z3

from proofs.engines.refinement import NodeTest, Refined, refine
from proofs.engines.safety import BadFn, SafetyChecker, SafetyResult
from proofs.engines.termination import MAX_CYCLES, CycleResult, TerminationChecker
from proofs.evidence.certificates import vacuous_script
from proofs.evidence.counter_certificates import CounterCertificates
from proofs.evidence.traces import Fact, extend, make_trace
from proofs.evidence.value_certificates import ValueCertificates
from proofs.model.smt_text import conj, disj, neg
from proofs.model.structure import Edge, EdgeKind, elementary_cycles
from proofs.model.valuesets import ValueGraph, missing_successor
from proofs.verdict import Certificate, Trace
from spec.expr import Value
from spec.model import Mission, Outcome, Row
from spec.semantics import Semantics, State

__all__ = ["ValueChecker"]

#: Graph paths tried on the semantics before asking z3 for an exact answer.
MAX_REPLAYS = 8
SUFFIX_KINDS = frozenset({EdgeKind.OK, EdgeKind.FAIL, EdgeKind.EXHAUSTED})


@dataclass(frozen=True)
class _Component:
    """A suffix SCC's verdict from the value graph: ranks (no cycle) or candidate lassos."""

    rows: tuple[int, ...]
    edges: tuple[Edge, ...]
    ranks: dict[int, dict[tuple[Value, ...], int]] | None


class ValueChecker:
    def __init__(self, safety: SafetyChecker, vg: ValueGraph, *, max_nodes: int,
                 deadline: float | None = None) -> None:
        self.safety, self.vg = safety, vg
        self.max_nodes, self.deadline = max_nodes, deadline
        #: how often budgets were refined, and how often that gave up for an exact z3 query
        self.refinements = 0
        self.fallbacks = 0
        self.mission: Mission = safety.mission
        self.sem: Semantics = safety.sem
        self.sets = {r.id: vg.values_at(r.id) for r in self.mission.rows}
        self.certs = ValueCertificates(self.mission, safety.graph, self.sets)
        self._stuck: dict[tuple[object, ...], str] = {}
        # replays of the last graph asked about (refinement's first round re-tries the
        # paths the caller just tried on the counter-free graph): graph, path -> trace
        self._replayed: tuple[ValueGraph | None, dict[tuple[object, ...], Trace | None]] = (
            None, {})
        self._followed: tuple[ValueGraph | None, tuple[int, ...], list[State],
                              list[Outcome]] = (None, (), [], [])

    # ------------------------------------------------------------ traces

    def replay(self, node: int, loop: Sequence[int] | None = None,
               path: Sequence[int] | None = None, vg: ValueGraph | None = None
               ) -> Trace | None:
        """The graph path to ``node`` (breadth-first unless ``path`` is given; then through
        ``loop`` back to ``node``: a lasso) as a real trace, or None when budgets rule it
        out. ``vg``: a refined graph instead of the counter-free one."""
        g = vg or self.vg
        ids = list(path) if path is not None else g.path(node)
        loop_start = None
        if loop is not None:
            loop_start = len(ids) - 1
            ids = ids + list(loop) + [node]
        if self._replayed[0] is not g:
            self._replayed = (g, {})
        memo = self._replayed[1]
        key = (loop_start, *ids)
        if key not in memo:
            memo[key] = self._replay(g, ids, loop_start)
        return memo[key]

    def _replay(self, g: ValueGraph, ids: Sequence[int], loop_start: int | None
                ) -> Trace | None:
        # paths tried one after the other share long prefixes: the states followed along
        # the last one are reused up to where the two part (a state depends only on the
        # facts up to it; ``proofs.evidence.traces.extend``)
        last_ids, last_states, last_outcomes = self._followed[1:] \
            if self._followed[0] is g else ((), [], [])
        same = 0
        for a, b in zip(ids, last_ids[:len(last_states)]):
            if a != b:
                break
            same += 1
        if same:
            states, outcomes = last_states[:same], last_outcomes[:same - 1]
        else:
            start = self.sem.initial()
            if not ids or g.nodes[ids[0]] != (start.row, start.values):
                return None
            states, outcomes = [start], []
        facts: list[Fact] = [(g.nodes[i][0], g.nodes[i][1], g.known_spent(i))
                             for i in ids[len(states):]]
        facts = [(0, (), {})] * len(states) + facts  # the followed part is not read again
        done = extend(self.sem, facts, states, outcomes)
        self._followed = (g, tuple(ids), states, outcomes)
        if done < len(ids):
            return None
        states, outcomes = list(states), list(outcomes)
        if loop_start is not None:
            if states[-1] != states[loop_start] or len(states) - 1 <= loop_start:
                return None
            states.pop()
        why = None if loop_start is not None else self.sem.stuck(states[-1])
        return make_trace(self.sem, states, outcomes, loop_start=loop_start,
                          stuck=why.message if why else None)

    def attempt(self, nodes: Sequence[int], stuck: bool = False, vg: ValueGraph | None = None
                ) -> tuple[Trace | None, list[list[int]]]:
        """A real trace to one of ``nodes``: a shortest path that takes no exhausted edge
        (those need budgets spent first), then the nodes' breadth-first paths; with the
        paths tried (for :func:`proofs.engines.refinement.refine`)."""
        g = vg or self.vg
        tried: list[list[int]] = []

        def real(trace: Trace | None) -> bool:
            return trace is not None and (not stuck or trace.stuck is not None)
        if not nodes:
            return None, tried
        path = g.path_avoiding(set(nodes), frozenset({EdgeKind.EXHAUSTED}))
        if path is not None:
            tried.append(path)
            trace = self.replay(path[-1], path=path, vg=g)
            if real(trace):
                return trace, tried
        fewest = g.path_fewest(set(nodes), frozenset({EdgeKind.EXHAUSTED}))
        if fewest is not None and fewest != path:
            tried.append(fewest)
            trace = self.replay(fewest[-1], path=fewest, vg=g)
            if real(trace):
                return trace, tried
        for i in list(nodes)[:MAX_REPLAYS]:
            tried.append(g.path(i))
            trace = self.replay(i, vg=g)
            if real(trace):
                return trace, tried
        return None, tried

    def first_real(self, nodes: Sequence[int], stuck: bool = False) -> Trace | None:
        return self.attempt(nodes, stuck)[0]

    def refined(self, bad_node: NodeTest, rows: set[int], stuck: bool = False) -> Refined:
        """Budgets made exact where they block every path tried (:mod:`proofs.engines.refinement`)."""
        self.refinements += 1
        return refine(self.mission, self.vg.images, self.safety.graph.scc_of, self.vg,
                      bad_node, rows, lambda g, hits: self.attempt(hits, stuck, g),
                      max_nodes=self.max_nodes, deadline=self.deadline)

    # ------------------------------------------------------------ safety

    def check(self, bad_node: NodeTest, bad_text: Callable[[Row], str],
              bad: BadFn, rows: Sequence[Row], title: str,
              lemmas: Callable[[], Sequence[tuple[str, list[z3.BoolRef]]]] = lambda: (),
              stuck: bool = False) -> SafetyResult:
        """No reachable state at ``rows`` is bad: ``bad_node`` on graph nodes, ``bad_text``
        for the certificate, ``bad`` (z3) for the refined certificate and the exact
        fallback."""
        wanted = {r.id for r in rows}
        hits = [i for r in sorted(wanted) for i in self.vg.by_row.get(r, ())
                if bad_node(self.vg, i)]
        if not hits:
            return SafetyResult(True, certificate=self.certificate(bad_text, rows, title,
                                                                   lemmas))
        trace = self.first_real(sorted(hits), stuck=stuck)
        if trace is not None:
            return SafetyResult(False, trace=trace)
        ref = self.refined(bad_node, wanted, stuck)
        if ref.graph is not None and ref.trace is not None:
            return SafetyResult(False, trace=ref.trace)
        if ref.graph is not None:
            certs = CounterCertificates(self.mission, self.safety.graph, ref.graph)
            return SafetyResult(True, certificate=certs.certificate(
                bad_text, rows, title, self.safety.lemma_scripts(lemmas())))
        self.fallbacks += 1
        return self.safety.check_exact(bad, [self.mission.row(self.vg.nodes[i][0])
                                            for i in hits], title, lemmas())

    def certificate(self, bad_text: Callable[[Row], str], rows: Sequence[Row], title: str,
                    lemmas: Callable[[], Sequence[tuple[str, list[z3.BoolRef]]]] = lambda: ()
                    ) -> Certificate:
        """Value-set invariants; ``lemmas`` (built only here) justify QE results used."""
        formulas = {row.id: bad_text(row) for row in rows}
        scripts = self.certs.inductive() + self.certs.bad(f"{title}: Inv => property",
                                                          formulas)
        scripts += self.safety.lemma_scripts(lemmas())
        if not scripts:
            scripts = (vacuous_script(title),)
        return Certificate("inductive-invariant", scripts, (
            f"{title}: one invariant per row, the values the counter-free abstraction reaches "
            "(budgets abstracted away; rows not listed are unreachable, Inv = false); each "
            "script is init => Inv, Inv and step => Inv', or Inv => property, negated",),
            invariant=self.certs.claims())

    def reach(self, rows: Sequence[Row]) -> SafetyResult:
        """Is some state at ``rows`` reachable? holds=True with a shortest witness."""
        hits = sorted(i for r in rows for i in self.vg.by_row.get(r.id, ()))
        if not hits:
            cert = self.certificate(lambda row: "true", rows, "unreachable")
            return SafetyResult(False, certificate=cert)
        trace = self.first_real(hits)
        if trace is not None:
            return SafetyResult(True, trace=trace)
        # Budgets block every path tried: make them exact, then ask z3 if that gives up.
        ref = self.refined(lambda g, i: True, {r.id for r in rows})
        if ref.graph is not None and ref.trace is not None:
            return SafetyResult(True, trace=ref.trace)
        if ref.graph is not None:
            certs = CounterCertificates(self.mission, self.safety.graph, ref.graph)
            return SafetyResult(False, certificate=certs.certificate(
                lambda row: "true", rows, "unreachable"))
        self.fallbacks += 1
        res = self.safety.check_exact(lambda hs, row: self.safety.enc.true(), rows,
                                      "unreachable")
        if res.holds is True:
            return SafetyResult(False, certificate=res.certificate)
        if res.holds is False:
            return SafetyResult(True, trace=res.trace)
        return res

    def stuck_text(self, row: Row) -> str:
        """Mirror of the value graph's 'maybe stuck' (and of ``Semantics.stuck``); rows alike
        (same contracts, same missing successors) share one text."""
        if row.terminal:
            return "false"
        key = (self.safety.enc.signature(row, Outcome.OK),
               self.safety.enc.signature(row, Outcome.FAIL),
               row.ok is None, missing_successor(row, Outcome.FAIL))
        got = self._stuck.get(key)
        if got is None:
            got = self._stuck[key] = self._stuck_text(row)
        return got

    def _stuck_text(self, row: Row) -> str:
        t = self.certs.text
        parts = [neg(t.holds(row.pre.expr if row.pre else None))]
        if not row.can_give_up:
            enc = self.safety.enc
            parts.append(conj([neg(enc.possible(row, o).sexpr())
                               for o in (Outcome.OK, Outcome.FAIL)]))
        if row.ok is None:
            parts.append(self.certs.effect(row.id, Outcome.OK))
        if missing_successor(row, Outcome.FAIL):
            parts.append(self.certs.effect(row.id, Outcome.FAIL))
        return conj([t.bounds(), disj(parts)])

    def unreachable_rows(self) -> list[int]:
        return [r.id for r in self.mission.rows if not self.sets[r.id]]

    # ------------------------------------------------------------ termination

    def component(self, rows: Sequence[int], edges: Sequence[Edge]) -> _Component:
        sccs, succ = self.vg.subgraph_sccs(rows, SUFFIX_KINDS)
        if any(len(c) > 1 or c[0] in succ[c[0]] for c in sccs):
            return _Component(tuple(rows), tuple(edges), None)
        ranks: dict[int, dict[tuple[Value, ...], int]] = {r: {} for r in rows}
        for pos, (i,) in enumerate(sccs):
            row, values = self.vg.nodes[i]
            ranks[row][values] = pos  # sinks first: every edge goes down
        return _Component(tuple(rows), tuple(edges), ranks)

    def lasso_for(self, cycle: Sequence[Edge]) -> tuple[bool, Trace | None]:
        """(some value cycle follows ``cycle`` exactly, a replayed lasso for it or None)."""
        k = len(cycle)
        starts = [i for i in self.vg.by_row.get(cycle[0].src, ())][:64]
        exists = False
        for start in starts:
            parent: dict[tuple[int, int], tuple[int, int]] = {}
            todo = deque([(start, 0)])
            seen = {(start, 0)}
            while todo:
                node, pos = todo.popleft()
                edge = cycle[pos]
                for j, kind in self.vg.succ[node]:
                    if kind is not edge.kind or self.vg.nodes[j][0] != edge.dst:
                        continue
                    nxt = (j, (pos + 1) % k)
                    if nxt == (start, 0):
                        exists = True
                        loop = []
                        cur = (node, pos)
                        while cur != (start, 0):
                            loop.append(cur[0])
                            cur = parent[cur]
                        trace = self.replay(start, loop[::-1])
                        if trace is None:
                            prefix = self.vg.path_avoiding({start},
                                                           frozenset({EdgeKind.EXHAUSTED}))
                            if prefix is not None:
                                trace = self.replay(start, loop[::-1], prefix)
                        if trace is not None:
                            return True, trace
                        todo.clear()
                        break
                    if nxt not in seen:
                        seen.add(nxt)
                        parent[nxt] = (node, pos)
                        todo.append(nxt)
        return exists, None

    def termination(self, checker: TerminationChecker, components: Sequence[
            tuple[list[int], list[Edge]]]) -> tuple[list[CycleResult], tuple[str, ...]]:
        """Per suffix SCC: ranked (no cycle), or lassos; the exact z3 tier for the rest."""
        results: list[CycleResult] = []
        # Ranked components are certified together (shared scripts, each condition once)
        # instead of a script per SCC (a 1,000-row table has ~170; each edge's condition
        # names only its own SCC's ranks, so merging changes no condition).
        ranked_edges: list[Edge] = []
        ranks: dict[int, dict[tuple[Value, ...], int]] = {}
        for rows, edges in components:
            comp = self.component(rows, edges)
            if comp.ranks is not None:
                ranked_edges += edges
                ranks.update(comp.ranks)
                results.append(CycleResult(False, tuple(rows), tier=0))
                continue
            found: list[CycleResult] = []
            for cycle in elementary_cycles(edges, MAX_CYCLES):
                crows = sorted({e.src for e in cycle})
                exists, trace = self.lasso_for(cycle)
                if trace is not None:
                    found.append(CycleResult(True, tuple(crows), (trace,), tier=0))
                elif exists:
                    res = checker.decide(crows, list(cycle), tiers=(3,))
                    if res.infinite is not False:
                        found.append(res)
            if not found:
                res = checker.decide(rows, edges, tiers=(3,))
                found.append(res)
            results += found
        scripts = self.certs.ranking("suffix SCCs without a value cycle: rank decreases",
                                     ranked_edges, ranks) if ranks else ()
        return results, scripts

