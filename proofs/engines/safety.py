"""Safety obligations and reachability over the Horn encoding.

Each obligation is a set of *bad* clauses ``R_r(v, c) and bad_r(v, c) => Bad``. The
counter-free approximation is tried first; a proof there is a proof. Only when it finds the
bad states reachable is the exact system (SCC-local counters) asked, whose answer is final:
``sat`` yields a concrete trace (replayed on the semantics before it is reported), ``unsat``
an invariant. Every PROVED verdict carries its invariant as SMT-LIB2 verification conditions.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import z3

from proofs.engines.bmc import follow_rows, row_path, shortest_path
from proofs.engines.chc import ChcResult, solve, verification_conditions
from proofs.evidence.certificate_assembly import claims_from_horn
from proofs.evidence.certificates import scripts_for, vacuous_script
from proofs.evidence.traces import Fact, bridge, follow, make_trace
from proofs.model.encoding import Encoding
from proofs.model.horn import BuildTimeout, Clause, HornSystem
from proofs.model.structure import RowGraph
from proofs.verdict import Certificate, Trace
from spec.model import Mission, Outcome, Row, RowKind
from spec.semantics import Semantics

__all__ = ["SMALL_TABLE", "SafetyChecker", "SafetyResult"]

#: Tables up to this many rows get shortest witnesses from a full unrolling.
SMALL_TABLE = 40

BadFn = Callable[[HornSystem, Row], z3.BoolRef | None]


@dataclass(frozen=True)
class SafetyResult:
    """``holds`` True (proved, with certificate), False (with trace) or None (unknown)."""

    holds: bool | None
    reason: str = ""
    trace: Trace | None = None
    certificate: Certificate | None = None
    system: HornSystem | None = None
    chc: ChcResult | None = None


class SafetyChecker:
    """Shared encoding and graph for the safety queries of one mission."""

    def __init__(self, mission: Mission, enc: Encoding, graph: RowGraph, sem: Semantics,
                 deadline: Callable[[], float | None]) -> None:
        self.mission, self.enc, self.graph, self.sem = mission, enc, graph, sem
        self.deadline = deadline
        self._systems: dict[bool, HornSystem] = {}

    def system(self, exact: bool) -> HornSystem:
        if exact not in self._systems:
            self._systems[exact] = HornSystem(self.mission, self.enc, self.graph, exact=exact)
        return self._systems[exact]

    def ancestors(self, rows: Sequence[Row]) -> list[int]:
        """Rows from which some row of ``rows`` can be reached in the row graph."""
        pred: dict[int, list[int]] = {}
        for e in self.graph.edges:
            if e.dst is not None:
                pred.setdefault(e.dst, []).append(e.src)
        seen = {r.id for r in rows}
        todo = list(seen)
        while todo:
            for src in pred.get(todo.pop(), ()):
                if src not in seen:
                    seen.add(src)
                    todo.append(src)
        return sorted(seen)

    def check_exact(self, bad: BadFn, rows: Sequence[Row], title: str,
                    lemmas: Sequence[tuple[str, list[z3.BoolRef]]] = ()) -> SafetyResult:
        """The exact system (SCC-local counters) over the rows that can reach ``rows``."""
        left = self.deadline()
        try:
            hs = HornSystem(self.mission, self.enc, self.graph, exact=True,
                            rows=self.ancestors(rows),
                            stop=None if left is None else time.perf_counter() + left)
        except BuildTimeout as exc:
            return SafetyResult(None, str(exc))
        result, clauses = self.run(hs, bad, rows)
        if result.status == "unsat":
            return SafetyResult(True, certificate=self.certificate(
                hs, result, clauses, title, lemmas), system=hs, chc=result)
        if result.status == "unknown":
            return SafetyResult(None, result.reason)
        trace = self.trace(result)
        if trace is None:
            return SafetyResult(None, "the solver's counterexample does not replay "
                                "(encoding and semantics disagree)")
        return SafetyResult(False, trace=trace, chc=result)

    def lemma_scripts(self, lemmas: Sequence[tuple[str, list[z3.BoolRef]]]
                      ) -> tuple[str, ...]:
        return scripts_for([], list(lemmas))

    def counters(self, row: int) -> tuple[int, ...]:
        """The budget counters an exact predicate of ``row`` carries (its SCC's budgets)."""
        return tuple(b for b in self.graph.scc_members(row)
                     if self.mission.row(b).retries is not None)

    # ------------------------------------------------------------ bad states

    def stuck(self, hs: HornSystem, row: Row) -> z3.BoolRef | None:
        """Mirror of ``Semantics.stuck`` (successor values ``nxt`` are free: existential)."""
        if row.terminal:
            return None
        enc = self.enc
        parts: list[z3.BoolRef] = []
        if row.pre is not None:
            parts.append(z3.Not(enc.holds(row.pre.expr, enc.cur)))
        possible = [enc.possible(row, o) for o in Outcome]
        parts.append(z3.And(*[z3.Not(p) for p in possible]))
        if row.ok is None:
            parts.append(enc.effect(row, Outcome.OK, enc.cur, enc.nxt))
        if row.fail is None:
            fail = [enc.effect(row, Outcome.FAIL, enc.cur, enc.nxt)]
            if row.retries is not None and hs.exact:
                fail.append(hs.c[row.id] < row.retries)
            parts.append(enc.conj(fail))
        return z3.simplify(enc.conj([enc.bounds(enc.cur), enc.disj(parts)]))

    def stuck_lemmas(self) -> list[tuple[str, list[z3.BoolRef]]]:
        """Scripts that justify the quantifier-free 'outcome possible' formulas used above.

        (a) every real successor satisfies the formula; (b) the formula has a successor (this
        one needs a quantifier: it is the only non-QF_LIA part of a certificate).
        """
        enc = self.enc
        out: list[tuple[str, list[z3.BoolRef]]] = []
        alike: dict[tuple[str, ...], list[Row]] = {}
        for row in self.mission.rows:
            if not row.terminal and not row.can_give_up:
                alike.setdefault(enc.signature(row, Outcome.OK), []).append(row)
        for rows in alike.values():
            row = rows[0]
            ids = ", ".join(str(r.id) for r in rows)
            for o in (Outcome.OK, Outcome.FAIL):
                qf = enc.possible(row, o)
                eff = enc.effect(row, o, enc.cur, enc.nxt)
                a = z3.And(enc.bounds(enc.cur), eff, z3.Not(qf))
                if z3.is_false(z3.simplify(qf)):
                    out.append((f"rows[{ids}] {o.value} impossible", [a]))
                    continue
                b = z3.And(enc.bounds(enc.cur), qf, z3.ForAll(list(enc.nxt), z3.Not(eff))) \
                    if enc.nxt else z3.And(qf, z3.Not(eff))
                out.append((f"rows[{ids}] {o.value} possible exactly when (the same contracts)",
                            [a, b]))
        return out

    # ------------------------------------------------------------ queries

    def bad_clauses(self, hs: HornSystem, bad: BadFn, rows: Sequence[Row]) -> list[Clause]:
        out = []
        for row in rows:
            formula = bad(hs, row)
            if formula is not None and not z3.is_false(formula):
                out.append(Clause(f"{row.id} bad", hs.body(row.id), formula, None))
        return out

    def run(self, hs: HornSystem, bad: BadFn, rows: Sequence[Row]) -> tuple[ChcResult,
                                                                          list[Clause]]:
        clauses = self.bad_clauses(hs, bad, rows)
        if not clauses:
            return ChcResult("unsat", interpretation={}), clauses
        preds = [hs.pred[r] for r in hs.rows]
        result = solve(self.enc.ctx, preds, hs.clauses + clauses, hs.variables(),
                       self.deadline())
        return result, clauses

    def check(self, bad: BadFn, rows: Sequence[Row], title: str,
              lemmas: Sequence[tuple[str, list[z3.BoolRef]]] = ()) -> SafetyResult:
        """No reachable state at ``rows`` satisfies ``bad``."""
        result = None
        for exact in (False, True):
            hs = self.system(exact)
            result, clauses = self.run(hs, bad, rows)
            if result.status == "unsat":
                return SafetyResult(True, certificate=self.certificate(
                    hs, result, clauses, title, lemmas), system=hs, chc=result)
            if result.status == "unknown":
                return SafetyResult(None, result.reason)
        assert result is not None
        trace = self.trace(result)
        if trace is None:
            return SafetyResult(None, "the solver's counterexample does not replay "
                                "(encoding and semantics disagree)")
        return SafetyResult(False, trace=trace, chc=result)

    def reach(self, rows: Sequence[Row]) -> SafetyResult:
        """Is some state at ``rows`` reachable? holds=True with a witness trace.

        Bounded model checking first (the shortest row path, then in small tables a shortest
        run), then Spacer, whose ``unsat`` proves that no run gets there.
        """
        targets = {r.id for r in rows}
        path = row_path(self.graph, targets)
        witness = None if path is None else follow_rows(self.mission, self.enc, self.sem,
                                                        path, self.deadline())
        if witness is None and path is not None and len(self.mission.rows) <= SMALL_TABLE:
            witness = shortest_path(self.mission, self.enc, self.graph, self.sem, targets,
                                    2 * len(self.mission.rows) + 4, self.deadline())
        if witness is not None:
            return SafetyResult(True, trace=witness)
        def anything(hs: HornSystem, row: Row) -> z3.BoolRef:
            return self.enc.true()
        res = self.check(anything, rows, "unreachable")
        if res.holds is True:
            return SafetyResult(False, certificate=res.certificate)
        if res.holds is False:
            return SafetyResult(True, trace=res.trace)
        return res

    def trace(self, result: ChcResult) -> Trace | None:
        facts = [f for f in (self.fact(name, args) for name, args in result.facts) if f]
        bridged = bridge(self.sem, self.from_start(facts))
        got = None if bridged is None else follow(self.sem, bridged)
        if got is None:
            return None
        states, outcomes = got
        why = self.sem.stuck(states[-1])
        return make_trace(self.sem, states, outcomes, stuck=why.message if why else None)

    def from_start(self, facts: list[Fact]) -> list[Fact]:
        """``facts`` led by the initial state. Spacer folds a nullary START predicate (a
        variable-free mission's) into the clauses it feeds, so its fact is missing from the
        derivation it reports; the initial state is known, and :func:`follow` replays every
        step after it, so putting it back can never make a false counterexample."""
        init = self.sem.initial()
        if facts and (facts[0][0], facts[0][1]) == (init.row, init.values):
            return facts
        return [(init.row, init.values, {})] + facts

    def fact(self, name: str, args: Sequence[z3.ExprRef]) -> Fact | None:
        """A reachability fact ``R<row>(values, counters)`` as (row, values, spent)."""
        if not name.startswith("R"):
            return None
        row = int(name[1:])
        n = len(self.enc.names)
        known = {b: int(a.as_long()) for b, a in zip(self.counters(row), args[n:])}
        return row, self.enc.values(args[:n]), known

    def certificate(self, hs: HornSystem, result: ChcResult, bad: Sequence[Clause], title: str,
                    lemmas: Sequence[tuple[str, list[z3.BoolRef]]]) -> Certificate:
        if not bad:
            # still one script, so that an empty certificate is never accepted
            return Certificate("vacuous", (vacuous_script(f"{title}: no row can be bad"),),
                               (f"{title}: no row can be bad",))
        vcs = verification_conditions(result.interpretation, hs.clauses + list(bad))
        groups: dict[str, list[z3.BoolRef]] = {}
        for name, f in vcs:
            key = name.split(" ")[0] if name != "init" else "init"
            groups.setdefault(key, []).append(f)
        scripts = scripts_for([(f"{title}: clauses from row {k}", fs)
                               for k, fs in groups.items()], list(lemmas))
        mode = "exact budget counters" if hs.exact else "budgets abstracted away"
        return Certificate("inductive-invariant", scripts,
                           (f"{title}: one invariant per row ({mode}); each script is "
                            "init => Inv, Inv and step => Inv', or Inv => property, negated",),
                           invariant=claims_from_horn(self.enc.names, hs.counters,
                                                      result.interpretation, self.enc.ctx,
                                                      self.enc.sorts()))


def goal_rows(mission: Mission) -> list[Row]:
    return [r for r in mission.rows if r.kind is RowKind.GOAL]
