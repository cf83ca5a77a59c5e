"""Every obligation as an SMT-LIB2 Horn-clause script (logic HORN, CHC-COMP style): the one
SMT-LIB exporter, for ``check --out DIR`` (one file per obligation) and ``export --to smtlib``
(one text, the scripts joined by ``(reset)``).

Each script declares one predicate per row, asserts the exact reachability clauses (budget
counters included) and the obligation's query clauses ``... => false``. Any CHC solver (z3,
Eldarica, Golem) answers ``sat`` when the obligation holds (an invariant exists) and ``unsat``
when a bad state is reachable — except ``reachable``, whose query is "a GOAL row is reached":
there ``unsat`` means GOAL is reachable. In the joined text ``(reset)`` between two scripts
returns the solver to its start state, and a comment names each obligation.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import z3

from proofs import obligations as ob
from proofs.engines.safety import SafetyChecker
from proofs.engines.termination import TerminationChecker
from proofs.model.encoding import Encoding
from proofs.model.horn import Clause, HornSystem
from proofs.model.structure import RowGraph
from spec.model import Contract, Mission, Row, RowKind
from spec.semantics import Semantics

__all__ = ["ExportTimedOut", "obligation_scripts", "to_smtlib_text"]


def _script(title: str, preds: Sequence[z3.FuncDeclRef], clauses: Sequence[Clause],
            variables: Sequence[z3.ExprRef], ctx: z3.Context, leaves: _Leaves,
            deadline: float | None) -> str:
    solver = z3.Solver(ctx=ctx)
    position = {v.get_id(): k for k, v in enumerate(variables)}
    for n, cl in enumerate(clauses):
        if deadline is not None and n % 64 == 0 and time.perf_counter() >= deadline:
            raise ExportTimedOut(title)
        body = ([cl.body.term()] if cl.body is not None else []) + [cl.constraint]
        head = cl.head.term() if cl.head is not None else z3.BoolVal(False, ctx)
        rule = z3.Implies(z3.And(*body) if len(body) > 1 else body[0], head)
        used = [variables[k] for k in sorted(position[i] for i in leaves.of(rule)
                                             if i in position)]
        solver.add(z3.ForAll(used, rule) if used else rule)
    return f"; {title}\n(set-logic HORN)\n{solver.sexpr()}(check-sat)\n"


class _Leaves:
    """The ids of the leaves (constants) under each term, memoised across all the clauses of
    a mission's scripts: their terms share most of their sub-terms, and asking each clause for
    each variable in turn walked them again and again (a 27-row hard table took 150 s). Every
    term memoised is kept alive with its entry, so that z3 cannot hand its id to another."""

    def __init__(self) -> None:
        self.memo: dict[int, tuple[z3.ExprRef, frozenset[int]]] = {}

    def of(self, term: z3.ExprRef) -> frozenset[int]:
        memo = self.memo
        stack: list[tuple[z3.ExprRef, list[z3.ExprRef] | None]] = [(term, None)]
        while stack:
            t, kids = stack.pop()
            i = t.get_id()
            if i in memo:
                continue
            if kids is None:
                kids = t.children() if z3.is_app(t) else []
                if not kids:
                    memo[i] = (t, frozenset((i,)))
                    continue
                stack.append((t, kids))
                stack.extend((k, None) for k in kids if k.get_id() not in memo)
            else:
                memo[i] = (t, frozenset().union(*(memo[k.get_id()][1] for k in kids)))
        return memo[term.get_id()][1]


class ExportTimedOut(TimeoutError):
    """Writing the scripts ran past the caller's deadline (``script`` names the one cut)."""

    def __init__(self, script: str) -> None:
        super().__init__(f"the deadline passed while writing {script!r}")
        self.script = script


def obligation_scripts(mission: Mission, deadline: float | None = None) -> dict[str, str]:
    """Obligation name -> SMT-LIB2 HORN script (well-formed has none); past ``deadline`` (a
    ``time.perf_counter()`` reading, looked at every 64 clauses) :class:`ExportTimedOut`."""
    enc = Encoding(mission)
    graph = RowGraph(mission)
    safety = SafetyChecker(mission, enc, graph, Semantics(mission), lambda: None)
    hs = safety.system(True)
    preds = [hs.pred[r] for r in hs.rows]
    variables = hs.variables()
    out: dict[str, str] = {}
    leaves = _Leaves()
    goals = [r for r in mission.rows if r.kind is RowKind.GOAL]
    nonterminal = [r for r in mission.rows if not r.terminal]

    def emit(name: str, title: str, extra: Sequence[Clause], more_preds: Sequence[
            z3.FuncDeclRef] = (), more_vars: Sequence[z3.ExprRef] = ()) -> None:
        out[name] = _script(f"{mission.name}: {title}", list(preds) + list(more_preds),
                            list(hs.clauses) + list(extra), list(variables) + list(more_vars),
                            enc.ctx, leaves, deadline)

    emit(ob.REACHABLE, "a GOAL row is reachable (unsat = yes)",
         safety.bad_clauses(hs, lambda h, r: enc.true(), goals))
    stuck = safety.bad_clauses(hs, safety.stuck, nonterminal)
    emit(ob.NO_STUCK, "no reachable state is stuck (sat = holds)", stuck)
    term = TerminationChecker(safety)
    t_preds: list[z3.FuncDeclRef] = []
    t_clauses: list[Clause] = list(stuck)
    for rows, edges in graph.suffix_components():
        if deadline is not None and time.perf_counter() >= deadline:
            raise ExportTimedOut(ob.TERMINATION)
        cps, ccl, _ = term.trail_clauses(rows, edges, 3)
        t_preds += [p for p in cps if p.name().startswith("T")]
        t_clauses += [c for c in ccl if c not in hs.clauses]
    emit(ob.TERMINATION, "no stuck state and no reachable cycle of the suffix graph can "
         "repeat forever (liveness-to-safety; sat = holds)", t_clauses, t_preds,
         list(term.v0) + [term.r0])
    if mission.goal is not None:
        g = mission.goal
        emit(ob.GOAL, f"{g} holds at every reachable GOAL (sat = holds)",
             safety.bad_clauses(hs, lambda h, r: z3.Not(enc.holds(g.expr, enc.cur)), goals))
    for inv in mission.invariants:
        c = inv.contract

        def violated(h: HornSystem, r: Row, c: Contract = c) -> z3.BoolRef:
            return z3.Not(enc.holds(c.expr, enc.cur))
        emit(ob.invariant_name(inv.name), f"{c} holds in every reachable state (sat = holds)",
             safety.bad_clauses(hs, violated, list(mission.rows)))
    return out


def to_smtlib_text(mission: Mission) -> str:
    """Every obligation's script in one SMT-LIB2 text, separated by ``(reset)``."""
    parts = [f"; ==== obligation {name}\n{text}"
             for name, text in obligation_scripts(mission).items()]
    return "(reset)\n".join(parts)
