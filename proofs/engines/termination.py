"""Termination: no reachable stuck state and no infinite run.

The structure decides most of it (see :mod:`proofs.model.structure`): only nontrivial SCCs of the
suffix graph can host an infinite run. For each such component z3 decides whether a run can
stay in it forever, by a liveness-to-safety reduction: a *trail* predicate
``T_r(r0, c, v0, v)`` says "a run saved state (r0, v0) at a row r0 of a feedback vertex set
and, following component edges only, is now at (r, v)"; a cycle exists iff some trail returns
to its saved state. Three tiers, cheapest first, each sound for "no cycle":

1. *free entry*: the saved state is any in-range state (no reachability at all); this is where
   contracts that cut a cycle (a counter decremented under a guard) are found;
2. *approximate entry*: the saved state is reachable in the counter-free approximation;
3. *exact*: reachable with exact SCC-local budget counters, exhausted edges only once their
   budget is spent. A ``sat`` here is a real lasso; its derivation gives the prefix and loop,
   which are replayed on the semantics before being reported.

A refuted component is then split into its elementary row cycles, each asked on its own, so
that every cycle that can repeat forever gets its own lasso.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import z3

from proofs.engines.chc import ChcResult, solve, verification_conditions
from proofs.engines.safety import SafetyChecker
from proofs.evidence.certificates import scripts_for
from proofs.evidence.traces import Fact, bridge, follow, make_trace
from proofs.model.horn import Atom, Clause, HornSystem
from proofs.model.structure import Edge, elementary_cycles, feedback_vertices
from proofs.verdict import Trace

__all__ = ["CycleResult", "TerminationChecker"]

MAX_CYCLES = 16


@dataclass(frozen=True)
class CycleResult:
    """``infinite`` True (with lassos), False (with VC scripts) or None (unknown)."""

    infinite: bool | None
    rows: tuple[int, ...]
    lassos: tuple[Trace, ...] = ()
    scripts: tuple[str, ...] = ()
    tier: int = 0
    reason: str = ""


class TerminationChecker:
    def __init__(self, safety: SafetyChecker) -> None:
        self.safety = safety
        self.enc = safety.enc
        self.mission = safety.mission
        self.v0 = self.enc.vector("@0")
        self.r0 = z3.Int("saved_row", self.enc.ctx)

    def trail_clauses(self, rows: Sequence[int], edges: Sequence[Edge], tier: int
                      ) -> tuple[list[z3.FuncDeclRef], list[Clause], HornSystem | None]:
        enc = self.enc
        ctx = enc.ctx
        hs = None if tier == 1 else self.safety.system(exact=tier == 3)
        counters: tuple[int, ...] = hs.counters[rows[0]] if hs is not None else ()
        c = self.safety.system(True).c if counters else {}
        sorts = enc.sorts()
        preds = {r: z3.Function(f"T{r}", z3.IntSort(ctx), *([z3.IntSort(ctx)] * len(counters)),
                                *sorts, *sorts, z3.BoolSort(ctx)) for r in rows}

        def trail(row: int, vec: Sequence[z3.ExprRef]) -> Atom:
            return Atom(preds[row], (self.r0,) + tuple(c[b] for b in counters) + tuple(self.v0)
                        + tuple(vec))

        saved = feedback_vertices(rows, edges)
        clauses: list[Clause] = []
        edge_sys = self.safety.system(exact=tier == 3)
        for e in edges:
            assert e.dst is not None
            step = edge_sys.edge_formula(e)
            head = trail(e.dst, enc.nxt)
            if e.src in saved:
                save = [self.r0 == e.src] + [a == b for a, b in zip(self.v0, enc.cur)]
                if hs is None:
                    clauses.append(Clause(f"save {e}", None,
                                          enc.conj([enc.bounds(enc.cur)] + save + [step]), head))
                else:
                    clauses.append(Clause(f"save {e}", hs.body(e.src),
                                          enc.conj(save + [step]), head))
            clauses.append(Clause(f"trail {e}", trail(e.src, enc.cur), step, head))
        for f in saved:
            back = [self.r0 == f] + [a == b for a, b in zip(self.v0, enc.cur)]
            clauses.append(Clause(f"loop {f}", trail(f, enc.cur), enc.conj(back), None))
        all_preds = list(preds.values())
        if hs is not None:
            all_preds = [hs.pred[r] for r in hs.rows] + all_preds
            clauses = hs.clauses + clauses
        return all_preds, clauses, hs

    def query(self, rows: Sequence[int], edges: Sequence[Edge], tier: int) -> tuple[
            ChcResult, list[Clause]]:
        preds, clauses, _ = self.trail_clauses(rows, edges, tier)
        variables = (self.safety.system(True).variables() + list(self.v0) + [self.r0])
        return solve(self.enc.ctx, preds, clauses, variables, self.safety.deadline()), clauses

    def decide(self, rows: Sequence[int], edges: Sequence[Edge], tiers: Sequence[int] = (1, 2, 3)
               ) -> CycleResult:
        """Can a run follow ``edges`` (a component, or one cycle) forever?"""
        result = None
        for tier in tiers:
            result, clauses = self.query(rows, edges, tier)
            if result.status == "unsat":
                vcs = verification_conditions(result.interpretation, clauses)
                scripts = scripts_for([(f"no cycle in rows {list(rows)} (tier {tier}): {n}",
                                        [f]) for n, f in vcs])
                return CycleResult(False, tuple(rows), scripts=scripts, tier=tier)
            if result.status == "unknown":
                return CycleResult(None, tuple(rows), tier=tier, reason=result.reason)
        assert result is not None
        lasso = self.lasso(result)
        if lasso is None:
            return CycleResult(None, tuple(rows), tier=3,
                               reason="the solver's lasso does not replay")
        return CycleResult(True, tuple(rows), (lasso,), tier=3)

    def lasso(self, result: ChcResult) -> Trace | None:
        enc = self.enc
        n = len(enc.names)
        prefix: list[Fact] = []
        trail: list[Fact] = []
        for name, args in result.facts:
            if name.startswith("R") and not trail:
                fact = self.safety.fact(name, args)
                if fact is not None:
                    prefix.append(fact)
            elif name.startswith("T"):
                row = int(name[1:])
                ncount = len(args) - 1 - 2 * n
                hs = self.safety.system(True)
                known = {b: int(a.as_long())
                         for b, a in zip(hs.counters[row], args[1:1 + ncount])}
                if not trail:  # the saved state the trail must return to
                    saved = (int(args[0].as_long()), enc.values(args[1 + ncount:1 + ncount + n]),
                             known)
                    if not prefix or prefix[-1] != saved:
                        prefix.append(saved)
                trail.append((row, enc.values(args[1 + ncount + n:]), known))
        if not trail:
            return None
        # Spacer may fold nullary predicates (a variable-free mission's) out of the prefix
        bridged = bridge(self.safety.sem, self.safety.from_start(prefix))
        if bridged is None:
            return None
        loop_start = len(bridged) - 1
        facts = bridged + trail
        got = follow(self.safety.sem, facts, loop_start)
        if got is None:
            return None
        states, outcomes = got
        return make_trace(self.safety.sem, states, outcomes, loop_start=loop_start)

    def component(self, rows: Sequence[int], edges: Sequence[Edge]) -> list[CycleResult]:
        """The component's verdict, split into one result per elementary cycle if refuted."""
        whole = self.decide(rows, edges)
        if whole.infinite is not True:
            return [whole]
        out: list[CycleResult] = []
        for cycle in elementary_cycles(edges, MAX_CYCLES):
            crows = sorted({e.src for e in cycle})
            res = self.decide(crows, list(cycle), tiers=(1, 3))
            if res.infinite is True:
                out.append(res)
        return out or [whole]
