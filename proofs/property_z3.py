"""Certificates for temporal properties: an invariant and a ranking of the product, in z3.

A proof that the product of the mission with the automaton of ``not φ`` has no accepting run is
given as data the recheck needs no search for:

* ``I``: the product states (row, values, spent budgets, last outcome, automaton node), each
  tagged with a rank ``R``, a flag ``M`` and an acceptance-set index ``K``;
* *initiation*: every initial product state is in ``I``;
* *consecution and ranking*: every transition of the mission's symbolic transition relation
  (:class:`proofs.encoding.Encoding`'s effect per row and outcome, budgets counted, the stutter of
  states with no transition) combined with every automaton step from a state of ``I`` leads into
  ``I`` with a smaller rank, or the same rank when ``M`` holds and the target's node is outside
  acceptance set ``K``.

Any infinite run keeps its rank from some point on (ranks never grow), so from there on it
avoids acceptance set ``K`` and is not accepting: no run violates φ. One SMT-LIB script per
source row plus one for initiation; each must be ``unsat`` (the negated condition). Ranks are
the topological order of the product's strongly connected components.
"""

from __future__ import annotations

from proofs.property_product import NONE, Product, _sccs, budget_roles
from proofs.smt_text import SmtText, conj, disj
from proofs.verdict import Certificate
from spec.expr import (
    Arith,
    BoolOp,
    Compare,
    Const,
    EnumType,
    Expr,
    Neg,
    Not,
    Value,
    Var,
    evaluate,
)
from spec.model import Outcome, Row
from spec.properties import NO_PARAM, spent_name
from spec.semantics import State

__all__ = ["MAX_CERTIFIED_STATES", "product_certificate"]

#: Products larger than this are proved on the explicit product without a certificate: the
#: re-check costs about 1 s of z3 per 1,000 product states, and every verified run pays it
#: (docs/performance.md, issue 14). ``check_properties(certify_limit=...)`` raises it.
MAX_CERTIFIED_STATES = 1_000

#: Source states per consecution script (small scripts keep the solver's case split short).
CHUNK = 400

_OUT = {NONE: 0, "ok": 1, "fail": 2, "giveup": 3}


class _Text:
    """SMT-LIB text of the certificate's terms (printed directly, no solver API)."""

    def __init__(self, product: Product) -> None:
        self.p = product
        self.smt = SmtText(product.mission)
        self.budgeted = product.sem.budgeted
        self.spent = [f"spent_{r}" for r in self.budgeted]
        self.spent2 = [f"|spent_{r}'|" for r in self.budgeted]
        g = product.graph
        self.roles = budget_roles(g.mission, g.sem) if g.keep is not None else None
        self.names = set(self.smt.names)
        self.spent_names = {spent_name(r): i for i, r in enumerate(self.budgeted)}

    def declarations(self) -> str:
        lines = [self.smt.declarations()]
        for a, b in zip(self.spent, self.spent2):
            lines.append(f"(declare-fun {a} () Int)\n(declare-fun {b} () Int)\n")
        lines.append("(declare-fun out () Int)\n(declare-fun |out'| () Int)\n"
                     "(declare-fun q () Int)\n(declare-fun |q'| () Int)\n"
                     "(declare-fun R () Int)\n(declare-fun M () Bool)\n(declare-fun K () Int)\n")
        return "".join(lines)

    def label(self, i: int) -> tuple[State, str, int]:
        s, node = self.p.pairs[i]
        state, outcome = self.p.graph.labels[s]
        return state, outcome, node

    def spent_eq(self, state: State, nxt: bool) -> list[str]:
        """The spent counts a state stands for: exact in its row's SCC, 0 downstream, any
        value for rows left behind (the quotient forgot them)."""
        names = self.spent2 if nxt else self.spent
        roles = self.roles[state.row] if self.roles is not None else (1,) * len(names)
        return [f"(= {s} {n if role == 1 else 0})"
                for s, n, role in zip(names, state.spent, roles) if role is not None]

    def values_eq(self, state: State, nxt: bool) -> list[str]:
        return [self.smt.equals(k, x, nxt) for k, x in enumerate(state.values)]

    def cube(self, i: int, nxt: bool) -> str:
        state, outcome, node = self.label(i)
        tick = "'" if nxt else ""
        parts = self.values_eq(state, nxt) + self.spent_eq(state, nxt)
        parts.append(f"(= |out{tick}| {_OUT[outcome]})" if nxt else f"(= out {_OUT[outcome]})")
        parts.append(f"(= |q'| {node})" if nxt else f"(= q {node})")
        return conj(parts)

    def term(self, e: Expr, row: int, outcome: str) -> str:
        """An atom over the next state, reached at ``row`` by ``outcome`` (run atoms fixed)."""
        if isinstance(e, Const):
            if isinstance(e.type, EnumType):
                return str(e.type.values.index(str(e.value)))
            if isinstance(e.value, bool):
                return "true" if e.value else "false"
            return str(int(e.value)) if int(e.value) >= 0 else f"(- {-int(e.value)})"
        free = _vars(e)
        if not free & (self.names | set(self.spent_names)) and \
                not (isinstance(e, Var) and e.name in ("primitive", "param", "outcome")):
            r = self.p.mission.row(row)
            env: dict[str, Value] = {"row": row, "primitive": r.primitive, "outcome": outcome,
                   "param": r.param if r.param is not None else NO_PARAM}
            value = evaluate(e, env)
            if isinstance(value, bool):
                return "true" if value else "false"
            return str(int(value)) if int(value) >= 0 else f"(- {-int(value)})"
        if isinstance(e, Var):
            if e.name in self.names:
                return self.smt.nxt[e.name]
            if e.name in self.spent_names:
                return self.spent2[self.spent_names[e.name]]
            if e.name == "row":
                return str(row)
            raise ValueError(f"run atom {e.name} mixed with variables")
        if isinstance(e, Not):
            return f"(not {self.term(e.arg, row, outcome)})"
        if isinstance(e, BoolOp):
            args = " ".join(self.term(a, row, outcome) for a in e.args)
            op = {"and": "and", "or": "or"}.get(e.op, "=>")
            return f"({op} {args})"
        if isinstance(e, Compare):
            a, b = self.term(e.left, row, outcome), self.term(e.right, row, outcome)
            if e.op == "!=":
                return f"(not (= {a} {b}))"
            return f"({'=' if e.op == '==' else e.op} {a} {b})"
        if isinstance(e, Arith):
            return f"({e.op} {self.term(e.left, row, outcome)} {self.term(e.right, row, outcome)})"
        if isinstance(e, Neg):
            return f"(- {self.term(e.arg, row, outcome)})"
        raise TypeError(f"not an expression: {e!r}")

    def node_ok(self, row: int, outcome: str) -> str:
        """The next node is a node whose literals hold in the next state."""
        parts = []
        for node in self.p.aut.nodes:
            lits = [self.term(a.expr, row, outcome) for a in node.positive]
            lits += [f"(not {self.term(a.expr, row, outcome)})" for a in node.negative]
            parts.append(f"(=> (= |q'| {node.id}) {conj(lits)})")
        parts.append(f"(>= |q'| 0) (< |q'| {len(self.p.aut.nodes)})")
        return conj(parts)


def _vars(e: Expr) -> set[str]:
    if isinstance(e, Var):
        return {e.name}
    out: set[str] = set()
    if isinstance(e, (Not, Neg)):
        return _vars(e.arg)
    if isinstance(e, (Compare, Arith)):
        return _vars(e.left) | _vars(e.right)
    if isinstance(e, BoolOp):
        for kid in e.args:
            out |= _vars(kid)
    return out


def product_certificate(product: Product, limit: int = MAX_CERTIFIED_STATES
                        ) -> Certificate | None:
    """The certificate of an empty product; None where an atom cannot be encoded or the
    product has more than ``limit`` states."""
    if len(product.pairs) > limit:
        return None
    try:
        return _certificate(product)
    except ValueError:
        return None


def _certificate(product: Product) -> Certificate:
    t = _Text(product)
    n = len(product.pairs)
    sccs = _sccs(product.succ, frozenset(range(n)))  # sinks first
    rank = [0] * n
    flag = [False] * n
    kset = [0] * n
    for r, scc in enumerate(sccs):
        nontrivial = len(scc) > 1 or any(j == i for i in scc for j, _ in product.succ[i])
        missing = next((k for k, acc in enumerate(product.aut.accepting)
                        if not any(product.pairs[i][1] in acc for i in scc)), 0)
        for i in scc:
            rank[i], flag[i], kset[i] = r, nontrivial and bool(product.aut.accepting), missing
    by_row: dict[int, list[int]] = {}
    by_group: dict[tuple[int, int], list[int]] = {}
    for i in range(n):
        by_row.setdefault(t.label(i)[0].row, []).append(i)
        by_group.setdefault((t.label(i)[0].row, product.pairs[i][1]), []).append(i)
    in_acc = disj([f"(and (= K {k}) {disj([f'(= |q{chr(39)}| {x})' for x in sorted(a)])})"
                   for k, a in enumerate(product.aut.accepting)])
    scripts = [_initiation(t, by_row)]
    for (row_id, _), members in sorted(by_group.items()):
        for k in range(0, len(members), CHUNK):
            scripts.append(_consecution(t, row_id, members[k:k + CHUNK], by_row, rank, flag,
                                        kset, in_acc))
    return Certificate("ltl-rank", tuple(scripts),
                       (f"{n} product states in {len(sccs)} ranked components",
                        "ranks never grow; a run that keeps its rank avoids acceptance set K"))


def _script(t: _Text, title: str, defs: list[str], formula: str) -> str:
    return (f"; {title}\n(set-logic QF_LIA)\n{t.declarations()}{''.join(defs)}"
            f"(assert {formula})\n(check-sat)\n")


def _initiation(t: _Text, by_row: dict[int, list[int]]) -> str:
    m = t.p.mission
    start = m.start.id
    init = [t.smt.equals(k, v.init, True) for k, v in enumerate(m.variables)]
    init += [f"(= {s} 0)" for s in t.spent2] + ["(= |out'| 0)"]
    init.append(disj([f"(= |q'| {i})" for i in t.p.aut.initial]))
    init.append(t.node_ok(start, NONE))
    inside = disj([t.cube(i, True) for i in by_row.get(start, [])])
    return _script(t, "initiation: every initial product state is in the invariant", [],
                   f"(and {conj(init)} (not {inside}))")


def _consecution(t: _Text, row_id: int, members: list[int], by_row: dict[int, list[int]],
                 rank: list[int], flag: list[bool], kset: list[int], in_acc: str) -> str:
    """Every transition from these product states (one row, one node) lands on one of the
    states listed as its successors, with the rank condition (ground numerals) true."""
    p = t.p
    row = p.mission.row(row_id)
    node = p.pairs[members[0]][1]
    step = disj([f"(= |q'| {b})" for b in p.aut.succ[node]])
    cases: list[str] = []
    gsucc = p.graph.succ
    dead = [i for i in members if (p.pairs[i][0], None) in gsucc[p.pairs[i][0]]]
    if dead:  # the stutter: all unchanged
        same = [f"(= {t.smt.nxt[x]} {t.smt.cur[x]})" for x in t.smt.names]
        same += [f"(= {a} {b})" for a, b in zip(t.spent2, t.spent)] + ["(= |out'| out)"]
        for label, code in _OUT.items():
            here = disj([conj(t.values_eq(t.label(i)[0], False) + t.spent_eq(t.label(i)[0], False)
                              + [f"(= out {code})"])
                         for i in dead if t.label(i)[1] == label])
            if here != "false":
                cases.append(conj([here] + same + [t.node_ok(row_id, label)]))
    for outcome in Outcome:
        if row.terminal:
            break
        for target, spent_rel in _successors(t, row, outcome):
            if target is None:
                continue
            cases.append(conj([t.smt.effect(row, outcome), t.smt.bounds(True), spent_rel,
                               f"(= |out'| {_OUT[outcome.value]})",
                               t.node_ok(target, outcome.value)]))
    defs = [f"(define-fun trans () Bool {disj(cases)})\n"]
    branches = []
    for i in members:
        goods = []
        for j, _ in p.succ[i]:
            acc = in_acc.replace("K", str(kset[i])).replace("|q'|", str(p.pairs[j][1]))
            goods.append(f"(and {t.cube(j, True)} (or (< {rank[j]} {rank[i]}) (and (= {rank[j]} "
                         f"{rank[i]}) {'true' if flag[i] else 'false'} (not {acc}))))")
        branches.append(f"(and {t.cube(i, False)} (not {disj(goods)}))")
    return _script(t, f"consecution and ranking from row {row_id} {row.label}, node {node}",
                   defs, f"(and {step} trans {disj(branches)})")


def _successors(t: _Text, row: Row, outcome: Outcome) -> list[tuple[int | None, str]]:
    keep = [f"(= {a} {b})" for a, b in zip(t.spent2, t.spent)]
    if outcome is Outcome.OK:
        return [(row.ok, conj(keep))]
    if outcome is Outcome.GIVEUP:
        return [(t.p.mission.giveup.id, conj(keep))]
    if row.retries is None:
        return [(row.fail, conj(keep))]
    i = t.budgeted.index(row.id)
    bump = [f"(= {t.spent2[j]} (+ {t.spent[j]} 1))" if j == i else keep[j]
            for j in range(len(t.spent))]
    under = f"(< {t.spent[i]} {row.retries})"
    return [(row.fail, conj([under] + bump)),
            (row.exhausted, conj([f"(not {under})"] + keep))]
