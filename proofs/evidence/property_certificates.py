"""Certificates for temporal properties that do not enumerate the product (issue 14).

A proof that the product of the mission with the automaton of ``not φ`` has no accepting run
is stated over the mission's *independent* transition relation
(:mod:`proofs.model.transition_relation`, the one the stand-alone certificates of
:mod:`proofs.evidence.certificate_assembly` use) and three claims per *triple* ``(row, outcome that led
into the state, automaton node)``:

* ``|pinv r o n|`` — an invariant over the variables and the budgets the row carries (those of
  its SCC of the row graph; every budget when a property reads ``spent``): the values the
  product reaches there, as a disjunction of merged cubes (:func:`proofs.evidence.value_certificates.
  merge_cubes`) — not one cube per product state;
* ``|prank r o n|`` — an Int rank over the same state (a constant but where a cycle of triples
  is broken only by values: then an ``ite`` over cubes) and ``|pacc r o n|`` — the index of an
  acceptance set the triple's component avoids; ``|prank-max|`` bounds the ranks.

Checks (each ``unsat``, generated here from the mission, the property's formula and the claims
alone):

* **initiation**: ``init`` and the literals of an initial node ``n`` imply ``|pinv START none n|``;
* **consecution and ranking**, per triple ``s``, per transition of its row (``|move r k|``, and
  the stutter of a terminal row or of a stuck state, where a run may stop and repeats its
  state), per automaton successor ``n'`` whose literals hold in the next state: the target
  triple ``t`` has ``|pinv t|`` in the next state, and unless the move is a *retry* (a
  budgeted Fail to ``fail``): ``rank_t > rank_s``, or ``rank_t = rank_s``, ``acc_t = acc_s``
  and ``n'`` is not in acceptance set ``acc_s``; always ``rank_t <= |prank-max|``.

Why that proves φ: every run has finitely many retries (each needs ``spent < retries`` and
spends one; budgets never reset, and a budget of an SCC not entered yet is 0: the SCC DAG is
left for good). After the last one the rank never decreases and is bounded, so it is constant
from some point on, hence so is ``acc``, and every later state avoids acceptance set ``acc``:
no run is accepting, no run violates φ. A safety property needs no ranking at all: the
invariant of every triple whose node reads a violation is ``false``.

**Fair runs** (``fair: true``): a *fairness ranking*. Each triple also claims a helpful row
per level, ``|pfair r o n|`` for level 0 and ``|prank<j> r o n|``/``|pfair<j> r o n|`` for the
inner levels j = 1, 2, ... (every triple the same number: it and which triples have claims fix
the checks). A non-retry move from row r meets level j when level j's rank rises; or it stays
with the helpful row h, h < 0 and the avoid condition above; or it stays with h, h >= 0, the
move is no Success of h, and either the state is at row h with h's Success possible
(``|possible k|`` of its ok effect) or the move meets level j + 1 (nothing past the last).
Every counterexample is then unfair: after its last retry each level settles; a settled
h < 0 avoids an acceptance set, a settled h >= 0 never succeeds again and either visits h with
its Success possible forever (unfair) or settles the next level (docs/properties.md).

What is trusted: the transition relation's generator, this generator and the LTL translation
(:mod:`proofs.engines.ltl_automaton`, printed in the file's comments). Counterexamples are checked
independently of all three (:mod:`proofs.engines.ltl_lasso`).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from proofs.engines.ltl_automaton import Automaton, translate
from proofs.engines.property_product import NONE, Product, budget_roles
from proofs.evidence.certificate_assembly import CHECK_MARK, CHUNK_MARK, claim_is_term
from proofs.evidence.value_certificates import merge_cubes
from proofs.model.smt_text import conj, disj
from proofs.model.structure import strongly_connected
from proofs.model.transition_relation import Move, TransitionRelation, quote
from proofs.verdict import Certificate
from spec import ltl
from spec.expr import (
    Arith,
    BoolOp,
    Compare,
    Const,
    EnumType,
    Expr,
    IntType,
    Neg,
    Not,
    Value,
    Var,
    evaluate,
)
from spec.model import Mission, Outcome
from spec.properties import NO_PARAM, OUTCOME_VALUES, spent_name
from spec.semantics import Semantics

__all__ = ["KIND", "Claim", "PropertyCertificates", "Triple", "certify", "read_claims"]

KIND = "ltl-invariant"
#: Source triples per check-sat (one disjunction each).
TRIPLES_PER_CHECK = 24
#: Check-sats per self-contained script (the in-process re-check) and per file chunk.
CHECKS_PER_CHUNK = 8
#: Inner levels of a fairness ranking at most (rounds of the Streett refinement written down;
#: each adds a nested disjunction to every consecution check). Past it: no certificate.
MAX_LEVELS = 32

Triple = tuple[int, str, int]  # row, outcome that led into the state, automaton node
_PINV = "(define-fun |pinv "
_PRANK = "(define-fun |prank "
_PACC = "(define-fun |pacc "
_PFAIR = "(define-fun |pfair "
#: any claim's head: its kind (``pinv``, ``prank``, ``pacc``, ``pfair``; ``prank<j>`` and
#: ``pfair<j>`` for a fairness ranking's inner level j >= 1)
_ANY = re.compile(r"\(define-fun \|(pinv|pacc|prank|pfair)([1-9][0-9]*)? ")
_PMAX = "(define-fun |prank-max| () Int "
_HEAD = re.compile(r"(\d+) (none|ok|fail|giveup) (\d+)\| \((.*?)\) (Bool|Int) (.*)\)$")


@dataclass(frozen=True, slots=True)
class Claim:
    """One triple's claims: its invariant (Bool term), rank and acceptance index (Int terms);
    for a fair-run obligation also its level's helpful row (``fair``: a row id, or negative
    for a level that avoids acceptance set ``acc``; empty for an all-runs obligation) and
    ``inner``: the (rank, helpful row) of each inner level 1, 2, ... (Int terms)."""

    inv: str
    rank: str
    acc: str
    fair: str = ""
    inner: tuple[tuple[str, str], ...] = ()


def _name(kind: str, t: Triple) -> str:
    return quote(f"{kind} {t[0]} {t[1]} {t[2]}")


def _int(n: int) -> str:
    return str(n) if n >= 0 else f"(- {-n})"


def _vars(e: Expr) -> set[str]:
    if isinstance(e, Var):
        return {e.name}
    if isinstance(e, (Not, Neg)):
        return _vars(e.arg)
    if isinstance(e, (Compare, Arith)):
        return _vars(e.left) | _vars(e.right)
    out: set[str] = set()
    if isinstance(e, BoolOp):
        for kid in e.args:
            out |= _vars(kid)
    return out


class PropertyCertificates:
    """The checks of one obligation's certificate: built from the mission and its formula;
    :meth:`chunks` adds a set of claims (from :func:`certify`, or read back from a file)."""

    def __init__(self, mission: Mission, formula: ltl.Formula,
                 aut: Automaton | None = None, fair: bool = False) -> None:
        self.mission = mission
        self.formula = formula
        self.fair = fair  # judged on fair runs: the checks of a fairness ranking
        self.depth = 0  # its inner levels (set from the claims: every triple states as many)
        self.aut = aut if aut is not None else translate(ltl.Not(formula))
        self.rel = TransitionRelation(mission)
        self.sem = Semantics(mission)
        self.budgeted = list(self.sem.budgeted)
        self.roles = budget_roles(mission, self.sem)
        self.spent_atoms = {spent_name(b): b for b in self.budgeted}
        self.names = {v.name for v in mission.variables}
        self.deadline: float | None = None  # a time.perf_counter() reading; ValueError past it
        self.cubes: dict[tuple[object, ...], str] = {}  # (row, budgets, points) -> formula
        reads_spent = any(n in self.spent_atoms for a in ltl.atoms(formula)
                          for n in _vars(a.expr) if n not in self.names)
        self.carried = {r.id: [b for k, b in enumerate(self.budgeted)
                               if reads_spent or self.roles[r.id][k] == 1]
                        for r in mission.rows}

    # ------------------------------------------------------------ terms

    def params(self, row: int) -> str:
        parts = [self.rel.params()] + [f"({self.rel.spent[b]} Int)" for b in self.carried[row]]
        return " ".join(p for p in parts if p)

    def call(self, kind: str, t: Triple, nxt: bool, spent: Mapping[int, str]) -> str:
        names = list(self.rel.nxt if nxt else self.rel.cur)
        names += [spent[b] for b in self.carried[t[0]]]
        return self.rel.call(_name(kind, t), " ".join(names))

    def spent_now(self) -> dict[int, str]:
        return {b: self.rel.spent[b] for b in self.budgeted}

    def spent_after(self, mv: Move) -> dict[int, str]:
        """Every budget after ``mv``: one more on a retry, 0 on entering its SCC (not visited
        before: the SCC DAG is left for good), else as it was."""
        out = {}
        src, dst = self.roles[mv.row], self.roles[mv.target]
        for k, b in enumerate(self.budgeted):
            if mv.budget == "retry" and mv.row == b:
                out[b] = f"(+ {self.rel.spent[b]} 1)"
            elif dst[k] == 1 and src[k] != 1:
                out[b] = "0"
            else:
                out[b] = self.rel.spent[b]
        return out

    def atom(self, e: Expr, row: int, out: str, nxt: bool, spent: Mapping[int, str]) -> str:
        """An atom in a state of ``row`` entered by ``out`` (run atoms are then constants)."""
        if isinstance(e, Const):
            if isinstance(e.type, EnumType):
                return str(e.type.values.index(str(e.value)))
            if isinstance(e.value, bool):
                return "true" if e.value else "false"
            return _int(int(e.value))
        free = _vars(e)
        if not free & (self.names | set(self.spent_atoms)):
            r = self.mission.row(row)
            env: dict[str, Value] = {"row": row, "primitive": r.primitive, "outcome": out,
                                     "param": r.param if r.param is not None else NO_PARAM}
            value = evaluate(e, env)
            if isinstance(value, bool):
                return "true" if value else "false"
            if isinstance(value, int):
                return _int(value)
            raise ValueError(f"run atom {_render_free(free)} outside a comparison")
        if isinstance(e, Var):
            if e.name in self.names:
                return (self.rel.nxt if nxt else self.rel.cur)[self.rel.index[e.name]]
            if e.name in self.spent_atoms:
                return spent[self.spent_atoms[e.name]]
            if e.name == "row":
                return str(row)
            raise ValueError(f"run atom {e.name} compared with a variable")
        if isinstance(e, Not):
            return f"(not {self.atom(e.arg, row, out, nxt, spent)})"
        if isinstance(e, BoolOp):
            args = [self.atom(a, row, out, nxt, spent) for a in e.args]
            if e.op == "implies":
                res = args[-1]
                for a in reversed(args[:-1]):
                    res = f"(=> {a} {res})"
                return res
            return f"({e.op} {' '.join(args)})"
        if isinstance(e, Compare):
            a, b = (self.atom(x, row, out, nxt, spent) for x in (e.left, e.right))
            if e.op == "!=":
                return f"(not (= {a} {b}))"
            return f"({'=' if e.op == '==' else e.op} {a} {b})"
        if isinstance(e, Arith):
            a, b = (self.atom(x, row, out, nxt, spent) for x in (e.left, e.right))
            return f"({e.op} {a} {b})"
        if isinstance(e, Neg):
            return f"(- {self.atom(e.arg, row, out, nxt, spent)})"
        raise TypeError(f"not an expression: {e!r}")

    def literals(self, node: int, row: int, out: str, nxt: bool,
                 spent: Mapping[int, str]) -> str:
        n = self.aut.nodes[node]
        lits = [self.atom(a.expr, row, out, nxt, spent) for a in sorted(n.positive, key=repr)]
        lits += [f"(not {self.atom(a.expr, row, out, nxt, spent)})"
                 for a in sorted(n.negative, key=repr)]
        return conj(lits)

    def watch(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise ValueError("past the timeout")

    # ------------------------------------------------------------ checks

    def enabled(self, row: int, helpful: str) -> str:
        """The current state is at ``row``, the level's helpful row, and its Success is
        possible there (an ok move exists: ``|possible k|`` of its ok effect)."""
        if not any(mv.outcome is Outcome.OK for mv in self.rel.moves.get(row, ())):
            return "false"
        return conj([f"(= {helpful} {row})", self.rel.can_name(row, Outcome.OK)])

    def _target(self, s: Triple, t: Triple, claims: Mapping[Triple, Claim], retry: bool,
                nxt: bool, spent: Mapping[int, str], ok: bool = False) -> str:
        """What the move from ``s`` to ``t`` owes (``ok``: it is a Success of ``s``'s row)."""
        if t not in claims:
            return "false"
        inv = self.call("pinv", t, nxt, spent)
        if retry:
            return inv
        now = self.spent_now()
        rs, rt = self.call("prank", s, False, now), self.call("prank", t, nxt, spent)
        ks, kt = self.call("pacc", s, False, now), self.call("pacc", t, nxt, spent)
        sets = [k for k, acc in enumerate(self.aut.accepting) if t[2] in acc]
        inside = disj([f"(= {ks} {k})" for k in sets])
        avoid = [f"(= {rt} {rs})", f"(= {kt} {ks})", f"(<= 0 {ks})",
                 f"(< {ks} {len(self.aut.accepting)})", f"(not {inside})"]
        if not self.fair:
            return conj([inv, f"(<= {rt} |prank-max|)", disj([f"(> {rt} {rs})", conj(avoid)])])
        # a fairness ranking (docs/checker.md): at each level j a move raises rank j, or
        # keeps it and the helpful row h_j, and then either avoids acceptance set acc
        # (h_j negative) or takes no Success of h_j and starts where h_j's Success is
        # possible or satisfies level j + 1 (none past the last level)
        def level(j: int) -> str:
            if j > self.depth:
                return "false"
            rank, help_ = ("prank", "pfair") if j == 0 else (f"prank{j}", f"pfair{j}")
            r0, r1 = self.call(rank, s, False, now), self.call(rank, t, nxt, spent)
            h0, h1 = self.call(help_, s, False, now), self.call(help_, t, nxt, spent)
            keep = [f"(= {r1} {r0})", f"(= {h1} {h0})"]
            shun = keep + [f"(< {h0} 0)"] + avoid[1:]
            helped = keep + [f"(<= 0 {h0})", f"(not (= {h0} {s[0]}))" if ok else "true",
                             disj([self.enabled(s[0], h0), level(j + 1)])]
            return conj([f"(<= {r1} |prank-max|)",
                         disj([f"(> {r1} {r0})", conj(shun), conj(helped)])])

        return conj([inv, level(0)])

    def _steps(self, s: Triple, claims: Mapping[Triple, Claim]) -> list[str]:
        """The negated conditions of every transition out of triple ``s``."""
        self.watch()
        row_id, out, node = s
        row = self.mission.row(row_id)
        now = self.spent_now()
        here = conj(["dom", self.call("pinv", s, False, now)])
        found: list[str] = []
        succ = self.aut.succ[node]
        if row.terminal or self.rel.stuck(row) != "false":
            stop = "true" if row.terminal else self.rel.stuck(row)
            for n2 in succ:
                lits = self.literals(n2, row_id, out, False, now)
                if lits == "false":
                    continue
                there = self._target(s, (row_id, out, n2), claims, False, False, now)
                found.append(conj([here, stop, lits, f"(not {there})"]))
        for mv in self.rel.moves.get(row_id, ()):
            after = self.spent_after(mv)
            o2 = mv.outcome.value
            for n2 in succ:
                lits = self.literals(n2, mv.target, o2, True, after)
                if lits == "false":
                    continue
                there = self._target(s, (mv.target, o2, n2), claims, mv.budget == "retry",
                                     True, after, mv.outcome is Outcome.OK)
                found.append(conj([here, mv.name, lits, f"(not {there})"]))
        return found

    def _initiation(self, claims: Mapping[Triple, Claim]) -> list[str]:
        start = self.mission.start.id
        now = self.spent_now()
        found = []
        for n in self.aut.initial:
            lits = self.literals(n, start, NONE, False, now)
            t = (start, NONE, n)
            there = "false" if t not in claims else self.call("pinv", t, False, now)
            if lits != "false":
                found.append(conj(["init", lits, f"(not {there})"]))
        return found

    def definitions(self, triples: Sequence[Triple], claims: Mapping[Triple, Claim]
                    ) -> list[str]:
        out = []
        for t in triples:
            c = claims.get(t)
            if c is None:
                continue
            p = self.params(t[0])
            out.append(f"{_PINV}{t[0]} {t[1]} {t[2]}| ({p}) Bool {c.inv})")
            out.append(f"{_PRANK}{t[0]} {t[1]} {t[2]}| ({p}) Int {c.rank})")
            out.append(f"{_PACC}{t[0]} {t[1]} {t[2]}| ({p}) Int {c.acc})")
            if self.fair:
                out.append(f"{_PFAIR}{t[0]} {t[1]} {t[2]}| ({p}) Int {c.fair})")
                for j, (rank, help_) in enumerate(c.inner, 1):
                    out.append(f"(define-fun |prank{j} {t[0]} {t[1]} {t[2]}| ({p}) Int {rank})")
                    out.append(f"(define-fun |pfair{j} {t[0]} {t[1]} {t[2]}| ({p}) Int {help_})")
        return out

    def chunks(self, claims: Mapping[Triple, Claim], rmax: int
               ) -> list[tuple[str, list[str], list[tuple[str, str]]]]:
        """``(title, definitions, [(label, negated formula)])`` per chunk, in file order."""
        out: list[tuple[str, list[str], list[tuple[str, str]]]] = []
        if self.fair:  # the checks' shape follows which claims are stated, never their text
            depths = {len(c.inner) for c in claims.values()}
            if any(not c.fair for c in claims.values()) or len(depths) > 1:
                raise ValueError("fair-run claims with no pfair, or with different numbers "
                                 "of inner levels")
            self.depth = depths.pop() if depths else 0
        elif any(c.fair or c.inner for c in claims.values()):
            raise ValueError("a fairness ranking for an obligation judged on all runs")
        start = self.mission.start.id
        init = self._initiation(claims)
        firsts = sorted(t for t in claims if t[0] == start and t[1] == NONE)
        out.append(("initiation", [f"{_PMAX}{rmax})"] + self.definitions(firsts, claims),
                    [("initiation: every initial product state is in the invariant",
                      disj(init))]))
        by_row: dict[int, list[Triple]] = {}
        for t in sorted(claims):
            if not self.mission.has_row(t[0]) or not 0 <= t[2] < len(self.aut.nodes):
                raise ValueError(f"a claim for a row or node that does not exist: {t}")
            by_row.setdefault(t[0], []).append(t)
        order = {r.id: k for k, r in enumerate(self.mission.rows)}
        for row_id in sorted(by_row, key=order.__getitem__):
            sources = by_row[row_id]
            row = self.mission.row(row_id)
            checks: list[tuple[Triple, Triple, str]] = []
            for k in range(0, len(sources), TRIPLES_PER_CHECK):
                group = sources[k:k + TRIPLES_PER_CHECK]
                found = [f for s in group for f in self._steps(s, claims)]
                checks.append((group[0], group[-1], disj(found)))
            for k in range(0, len(checks), CHECKS_PER_CHUNK):
                part = checks[k:k + CHECKS_PER_CHUNK]
                near = set(sources)
                for mv in self.rel.moves.get(row_id, ()):
                    near |= {t for t in claims if t[0] == mv.target}
                defs = [f"{_PMAX}{rmax})"]
                if self.rel.row_definitions(row_id):
                    defs.append(self.rel.row_definitions(row_id))
                defs += self.definitions(sorted(near), claims)
                labels = [(f"consecution and ranking from row {row_id} {row.label}, triples "
                           f"{a[1]}/{a[2]}..{b[1]}/{b[2]}", f) for a, b, f in part]
                out.append((f"row {row_id} {row.label}", defs, labels))
        return out

    def scripts(self, claims: Mapping[Triple, Claim], rmax: int) -> tuple[str, ...]:
        """One self-contained script per check (the in-process re-check; z3 or cvc5)."""
        head = "(set-logic ALL)\n" + self.rel.prelude()
        out = []
        for _title, defs, checks in self.chunks(claims, rmax):
            for label, f in checks:
                out.append(f"; {self.mission.name}: {label}\n{head}" + "\n".join(defs)
                           + f"\n(assert {f})\n(check-sat)\n")
        return tuple(out)

    def standalone(self, claims: Mapping[Triple, Claim], rmax: int, header: str
                   ) -> tuple[str, tuple[str, ...]]:
        """The whole problem as one file (the layout of :mod:`proofs.evidence.certificate_assembly`:
        prelude, then scopes of definitions and checks) and its check labels."""
        lines = [header, "(set-logic ALL)", self.rel.prelude().rstrip("\n"),
                 "; the automaton of the negated property (the claims are indexed by its nodes):"]
        lines += [f";   {line}" for line in self.describe().splitlines()]
        lines.append(CHECK_MARK)
        labels: list[str] = []
        for title, defs, checks in self.chunks(claims, rmax):
            lines += [f"{CHUNK_MARK}{title}", "(push 1)"] + defs
            for label, f in checks:
                labels.append(label)
                lines += [f"; check {len(labels)}: {label}", "(push 1)", f"(assert {f})",
                          "(check-sat)", "(pop 1)"]
            lines.append("(pop 1)")
        return "\n".join(lines) + "\n", tuple(labels)

    def describe(self) -> str:
        from spec.ltl import render_ltl

        out = [f"formula (negated): {render_ltl(ltl.Not(self.formula))}"]
        for n in self.aut.nodes:
            pos = " and ".join(render_ltl(a) for a in sorted(n.positive, key=repr)) or "true"
            neg = " ".join(f"not {render_ltl(a)}" for a in sorted(n.negative, key=repr))
            acc = [k for k, a in enumerate(self.aut.accepting) if n.id in a]
            out.append(f"node {n.id}{' initial' if n.initial else ''}: {pos}"
                       f"{' and ' + neg if neg else ''}; next {list(self.aut.succ[n.id])}; "
                       f"in acceptance sets {acc}")
        out.append(f"{len(self.aut.accepting)} acceptance sets")
        return "\n".join(out)


def _render_free(free: set[str]) -> str:
    return ", ".join(sorted(free))


# ---------------------------------------------------------------- claims from the product


def certify(product: Product, formula: ltl.Formula, deadline: float | None = None,
            cubes: dict[tuple[object, ...], str] | None = None, fair: bool = False
            ) -> tuple[Certificate | None, str]:
    """The certificate of an empty product (None with why when the claims cannot be stated,
    or when ``deadline``, a ``time.perf_counter()`` reading, passes while it is built).
    ``cubes``: merged-cube formulas already written for this mission (a cache the caller
    shares between the obligations of one mission: their triples often reach the same sets).
    ``fair``: the product has no *fair* accepting run; the certificate is a fairness ranking."""
    try:
        pc = PropertyCertificates(product.mission, formula, product.aut, fair=fair)
        pc.deadline = deadline
        if cubes is not None:
            pc.cubes = cubes
        claims, rmax = _claims(pc, product)
        scripts = pc.scripts(claims, rmax)
    except ValueError as exc:
        return None, str(exc)
    n = len(product.pairs)
    how = ("retries are finitely many; otherwise the rank never falls and a run that keeps it "
           "avoids acceptance set acc")
    if fair:
        how += (", or (a level with a helpful row h) never takes h's Success and comes back to "
                "a state where it is possible: an unfair run")
    return Certificate(KIND, scripts, (
        f"{n} product states claimed by {len(claims)} (row, outcome, node) invariants",
        how)), ""


def _claims(pc: PropertyCertificates, product: Product) -> tuple[dict[Triple, Claim], int]:
    g = product.graph
    sem = g.sem
    col = {b: k for k, b in enumerate(sem.budgeted)}
    triple: list[Triple] = []
    point: list[tuple[Value, ...]] = []
    for s, node in product.pairs:
        state, out = g.labels[s]
        triple.append((state.row, out, node))
        point.append(tuple(state.values) + tuple(state.spent[col[b]]
                                                  for b in pc.carried[state.row]))
    # the budget-free graph of triples (a retry may go anywhere: they are finitely many)
    tsucc: dict[Triple, set[Triple]] = {t: set() for t in triple}
    for i, edges in enumerate(product.succ):
        for j, outcome in edges:
            if not _retry(product, i, outcome):
                tsucc[triple[i]].add(triple[j])
    nodes = sorted(tsucc)
    num = {t: k for k, t in enumerate(nodes)}
    isucc = {num[t]: sorted(num[x] for x in v) for t, v in tsucc.items()}
    comps = [[nodes[k] for k in comp]
             for comp in reversed(strongly_connected(list(range(len(nodes))), isucc))]
    members: dict[Triple, list[int]] = {}
    for i, t in enumerate(triple):
        members.setdefault(t, []).append(i)
    rank_of: list[int] = [0] * len(triple)
    linear: dict[Triple, tuple[str, int]] = {}
    acc_of: list[int] = [0] * len(triple)
    helpful: list[int] = [-1] * len(triple)  # a fair-run level's helpful row (-1: it avoids)
    inner: list[list[tuple[int, int]]] = [[] for _ in triple]  # (rank, helpful) of levels 1..
    base = 0
    for comp in comps:
        cyclic = len(comp) > 1 or comp[0] in tsucc[comp[0]]
        avoid = _avoided(product, {t[2] for t in comp}) if cyclic else 0
        if avoid is not None:
            for t in comp:
                for i in members[t]:
                    rank_of[i], acc_of[i] = base, avoid
            base += 1
            continue
        # a cycle of triples meets every acceptance set: the values break it. First try a
        # rank linear in one int variable that never moves the wrong way inside it
        inside = frozenset(i for t in comp for i in members[t])
        got = _linear(pc, product, comp, inside, triple, base)
        if got is not None:
            terms, accs, width = got
            for t in comp:
                linear[t] = (terms[t], accs[t])
            base += width
            continue
        # else rank the product states of the component by their own budget-free SCCs
        succ = {i: sorted({j for j, o in product.succ[i]
                           if j in inside and not _retry(product, i, o)}) for i in inside}
        for sub in reversed(strongly_connected(sorted(inside), succ)):
            cyc = len(sub) > 1 or sub[0] in succ[sub[0]]
            k = _avoided(product, {product.pairs[i][1] for i in sub}) if cyc else 0
            if k is None:
                got_fair = (_fair_levels(product, frozenset(sub), succ, pc.watch)
                            if pc.fair else None)
                if got_fair is None:
                    raise ValueError(
                        "a budget-free cycle of the product meets every acceptance set"
                        + (f" and no row's fairness breaks it in {MAX_LEVELS} levels"
                           if pc.fair else
                           " (the product is not empty)"))
                h, deeper, shunned = got_fair
                for i in sub:
                    rank_of[i], helpful[i], inner[i] = base, h, deeper[i]
                    acc_of[i] = shunned.get(i, 0)
                base += 1
                continue
            for i in sub:
                rank_of[i], acc_of[i] = base, k
            base += 1
    domains: list[Sequence[Value]] = [v.domain() for v in pc.mission.variables]
    depth = max((len(x) for x in inner), default=0)
    padded = [x + [(0, -1)] * (depth - len(x)) for x in inner]
    columns = [([x[j][0] for x in padded], [x[j][1] for x in padded]) for j in range(depth)]
    base = max([base] + [r + 1 for x in inner for r, _ in x])  # |prank-max| bounds them too
    claims: dict[Triple, Claim] = {}
    for t, ids in members.items():
        pc.watch()
        doms = domains + [range(0, (pc.mission.row(b).retries or 0) + 1)
                          for b in pc.carried[t[0]]]
        inv = _cubes(pc, t[0], [point[i] for i in ids], doms)
        fair = ""
        levels: tuple[tuple[str, str], ...] = ()
        if pc.fair:
            fair = _valued(pc, t[0], ids, point, helpful, doms)
            levels = tuple((_valued(pc, t[0], ids, point, ranks_j, doms),
                            _valued(pc, t[0], ids, point, helps_j, doms))
                           for ranks_j, helps_j in columns)
        if t in linear:
            claims[t] = Claim(inv, linear[t][0], str(linear[t][1]), fair, levels)
            continue
        claims[t] = Claim(inv, _valued(pc, t[0], ids, point, rank_of, doms),
                          _valued(pc, t[0], ids, point, acc_of, doms), fair, levels)
    return claims, max(base - 1, 0)


def _linear(pc: PropertyCertificates, product: Product, comp: Sequence[Triple],
            inside: frozenset[int], triple: Sequence[Triple], base: int
            ) -> tuple[dict[Triple, str], dict[Triple, int], int] | None:
    """Ranks ``base + W * d(x) + pos(t)`` for a component of triples whose cycles only the
    values break: ``d(x)`` is ``hi - x`` (or ``x - lo``) for an int variable that never rises
    (never falls) along its budget-free edges, ``pos`` the position of the triple among the
    W components of the edges that leave ``x`` as it is. None when no variable does."""
    g = product.graph
    edges = [(i, j) for i in sorted(inside) for j, o in product.succ[i]
             if j in inside and not _retry(product, i, o)]
    for k, var in enumerate(pc.mission.variables):
        if not isinstance(var.type, IntType):
            continue
        lo, hi = var.type.lo, var.type.hi
        value = {i: int(str(g.labels[product.pairs[i][0]][0].values[k])) for i in inside}
        for sign in (-1, 1):
            if any(sign * (value[j] - value[i]) < 0 for i, j in edges):
                continue
            nodes = sorted(comp)
            num = {t: n for n, t in enumerate(nodes)}
            same: dict[int, set[int]] = {n: set() for n in range(len(nodes))}
            for i, j in edges:
                if value[i] == value[j]:
                    same[num[triple[i]]].add(num[triple[j]])
            subs = list(reversed(strongly_connected(list(range(len(nodes))),
                                                    {a: sorted(b) for a, b in same.items()})))
            accs: dict[Triple, int] = {}
            pos: dict[Triple, int] = {}
            for p, sub in enumerate(subs):
                cyclic = len(sub) > 1 or sub[0] in same[sub[0]]
                avoid = _avoided(product, {nodes[n][2] for n in sub}) if cyclic else 0
                if avoid is None:
                    break
                for n in sub:
                    accs[nodes[n]], pos[nodes[n]] = avoid, p
            else:
                width = len(subs)
                x = pc.rel.cur[k]
                d = f"(- {_int(hi)} {x})" if sign < 0 else f"(- {x} {_int(lo)})"
                terms = {t: f"(+ {base + pos[t]} (* {width} {d}))" for t in comp}
                return terms, accs, width * (hi - lo + 1)
    return None


def _fair_levels(product: Product, sub: frozenset[int], succ: Mapping[int, Sequence[int]],
                 watch: Callable[[], None], depth: int = 0
                 ) -> tuple[int, dict[int, list[tuple[int, int]]], dict[int, int]] | None:
    """A fairness ranking of a budget-free SCC ``sub`` of product states that meets every
    acceptance set (the Streett refinement, one helpful row per round): a row ``h`` entered
    in ``sub`` where its Success is possible (``E``, its enabled states) with no Success
    inside ``sub``; without ``E`` the rest splits into SCCs, ranked in topological order on
    the next level (``E`` above them all); each cyclic one avoids an acceptance set or is
    ranked the same way, one level deeper. Returns ``h``, per state the (rank, helpful row)
    of the deeper levels, and the avoided set of the states whose innermost level avoids one;
    None when no choice of rows works (then the SCC has a fair accepting run) or past
    :data:`MAX_LEVELS`. ``watch`` raises past the deadline."""
    if depth >= MAX_LEVELS:
        return None
    watch()
    g = product.graph
    enabled: dict[int, set[int]] = {}
    succeeded: set[int] = set()
    for i in sub:
        s = product.pairs[i][0]
        row = g.labels[s][0].row
        if g.ok_possible[s]:
            enabled.setdefault(row, set()).add(i)
        if any(o is Outcome.OK and j in sub for j, o in product.succ[i]):
            succeeded.add(row)
    for h in sorted(set(enabled) - succeeded):
        rest = sub - enabled[h]
        rsucc = {i: [j for j in succ[i] if j in rest] for i in rest}
        comps = list(reversed(strongly_connected(sorted(rest), rsucc)))
        deeper: dict[int, list[tuple[int, int]]] = {i: [(len(comps), -1)] for i in enabled[h]}
        accs: dict[int, int] = {}
        for k, comp in enumerate(comps):
            cyclic = len(comp) > 1 or comp[0] in rsucc[comp[0]]
            avoid = _avoided(product, {product.pairs[i][1] for i in comp}) if cyclic else 0
            if avoid is not None:
                for i in comp:
                    deeper[i], accs[i] = [(k, -1)], avoid
                continue
            got = _fair_levels(product, frozenset(comp), rsucc, watch, depth + 1)
            if got is None:
                break
            h2, below, inner_accs = got
            for i in comp:
                deeper[i] = [(k, h2)] + below[i]
            accs.update(inner_accs)
        else:
            return h, deeper, accs
    return None


def _retry(product: Product, i: int, outcome: Outcome | None) -> bool:
    """Whether the edge with ``outcome`` out of product state ``i`` spends a budget."""
    if outcome is not Outcome.FAIL:
        return False
    state = product.graph.labels[product.pairs[i][0]][0]
    row = product.mission.row(state.row)
    if row.retries is None:
        return False
    return state.spent[product.sem.budget_index[row.id]] < row.retries


def _avoided(product: Product, nodes: set[int]) -> int | None:
    for k, acc in enumerate(product.aut.accepting):
        if not nodes & acc:
            return k
    return None


def _cubes(pc: PropertyCertificates, row: int, points: Sequence[tuple[Value, ...]],
           doms: Sequence[Sequence[Value]]) -> str:
    key = (row, tuple(pc.carried[row]), frozenset(points))
    got = pc.cubes.get(key)
    if got is None:
        got = pc.cubes[key] = _merged(pc, row, points, doms)
    return got


def _merged(pc: PropertyCertificates, row: int, points: Sequence[tuple[Value, ...]],
            doms: Sequence[Sequence[Value]]) -> str:
    rel = pc.rel
    names = list(rel.cur) + [rel.spent[b] for b in pc.carried[row]]
    nvars = len(rel.cur)
    out = []
    for cube in merge_cubes(sorted(set(points), key=repr), doms):
        parts = []
        for i, allowed in enumerate(cube):
            if allowed is None:
                parts.append(rel.in_domain(i, names[i]) if i < nvars else
                             f"(and (<= 0 {names[i]}) (<= {names[i]} {max(doms[i])}))")
                continue
            vals = sorted(allowed, key=list(doms[i]).index)
            if i < nvars:
                parts.append(disj([f"(= {names[i]} {rel.value(i, x)})" for x in vals]))
            else:
                parts.append(disj([f"(= {names[i]} {x})" for x in vals]))
        out.append(conj(parts))
    return disj(out)


def _valued(pc: PropertyCertificates, row: int, ids: Sequence[int],
            point: Sequence[tuple[Value, ...]], value: Sequence[int],
            doms: Sequence[Sequence[Value]]) -> str:
    """An Int term: the constant when every state of the triple has the same value, else an
    ``ite`` over the cubes of each value."""
    by: dict[int, list[tuple[Value, ...]]] = {}
    for i in ids:
        by.setdefault(value[i], []).append(point[i])
    if len(by) == 1:
        return _int(next(iter(by)))
    keys = sorted(by)
    term = _int(keys[-1])
    for k in reversed(keys[:-1]):
        term = f"(ite {_cubes(pc, row, by[k], doms)} {_int(k)} {term})"
    return term


# ---------------------------------------------------------------- reading claims back


def read_claims(text: str) -> tuple[dict[Triple, Claim], int] | None:
    """The claims of a file or script written above (None when one is malformed, stated
    twice differently, or not one balanced term)."""
    parts: dict[Triple, dict[str, str]] = {}
    rmax: int | None = None
    for line in text.splitlines():
        if line.startswith(_PMAX):
            body = line[len(_PMAX):-1]
            if not body.isdigit() or (rmax is not None and rmax != int(body)):
                return None
            rmax = int(body)
            continue
        kind = _ANY.match(line)
        if kind is None:
            continue
        m = _HEAD.match(line[kind.end():])
        if m is None or not claim_is_term(m.group(6)):
            return None
        if (m.group(5) == "Bool") != (kind.group(1) == "pinv"):
            return None
        t = (int(m.group(1)), m.group(2), int(m.group(3)))
        got = parts.setdefault(t, {})
        key = kind.group(1) + (kind.group(2) or "")
        if got.setdefault(key, m.group(6)) != m.group(6):
            return None
    claims = {}
    for t, got in parts.items():
        depth = sum(1 for k in got if k.startswith("prank") and k != "prank")
        inner = [f"{a}{j}" for j in range(1, depth + 1) for a in ("prank", "pfair")]
        want = {"pinv", "prank", "pacc"} | ({"pfair"} if "pfair" in got else set()) | set(inner)
        if set(got) != want or (inner and "pfair" not in got) or t[1] not in OUTCOME_VALUES:
            return None
        claims[t] = Claim(got["pinv"], got["prank"], got["pacc"], got.get("pfair", ""),
                          tuple((got[f"prank{j}"], got[f"pfair{j}"])
                                for j in range(1, depth + 1)))
    if rmax is None:
        return None
    return claims, rmax


# ---------------------------------------------------------------- files (``check --out``)


def _pc_for(mission: Mission, obligation: str) -> PropertyCertificates | None:
    from proofs.engines.property_check import obligations

    for ob in obligations(mission):  # a fair one's certificate is a fairness ranking
        if ob.name == obligation:
            return PropertyCertificates(mission, ob.formula, fair=ob.fair)
    return None


def standalone_file(mission: Mission, obligation: str, cert: Certificate, header: str
                    ) -> tuple[str, tuple[str, ...]] | None:
    """The stand-alone file of a property's certificate, from the claims in its scripts."""
    claims: dict[Triple, Claim] = {}
    rmax = 0
    for text in cert.smtlib:
        got = read_claims(text)
        if got is None:
            return None
        claims.update(got[0])
        rmax = got[1]
    pc = _pc_for(mission, obligation)
    if pc is None:
        return None
    return pc.standalone(claims, rmax, header)


def regenerated(mission: Mission, obligation: str, text: str, header: str
                ) -> tuple[tuple[str, ...], str]:
    """The labels of a stand-alone property file that is exactly what ``mission``'s
    ``obligation`` and the claims read out of it give; else ``()`` and why not."""
    got = read_claims(text.split(CHECK_MARK, 1)[1] if CHECK_MARK in text else "")
    if got is None:
        return (), "has no readable claims (pinv/prank/pacc, one balanced term each)"
    pc = _pc_for(mission, obligation)
    if pc is None:
        return (), "names no temporal obligation of this mission"
    if any(not mission.has_row(t[0]) or not 0 <= t[2] < len(pc.aut.nodes) for t in got[0]):
        return (), "claims a row or automaton node this mission's property does not have"
    try:
        again, labels = pc.standalone(got[0], got[1], header)
    except (ValueError, KeyError) as exc:
        return (), f"cannot be regenerated ({exc})"
    if again != text:
        return (), ("is not this property's checks around its claims over this mission's "
                    "transition relation (edited outside the claims, or another property's?)")
    return labels, ""
