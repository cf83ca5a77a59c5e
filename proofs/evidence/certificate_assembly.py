"""Stand-alone certificates: the independent transition relation, a claim, and its checks.

An engine's proof hands out an *invariant claim*: one SMT-LIB2 term per row over the variables
and the spent budgets of the row's SCC (:attr:`proofs.verdict.Certificate.invariant`). This
module trusts nothing else of it. It writes, for one obligation, a complete SMT-LIB2 problem:

1. the mission's transition relation from :mod:`proofs.model.transition_relation` (written from
   ``spec/semantics.py``, not from the engines' encodings);
2. the claim as ``(define-fun |inv r| ...)`` per row, and the SCC structure this module
   computes itself: ``S_r`` says each budget of r's SCC is spent between 0 and its retries
   (budgets of an SCC are 0 on entry: the SCC DAG is left for good, budgets never reset);
3. checks, each ``(push 1) (assert F) (check-sat) (pop 1)`` that must answer ``unsat``:
   ``init => S and Inv``; per transition ``S_r and Inv_r and move => S_d' and Inv_d'``; per
   row ``S_r and Inv_r and bad_r`` (no-stuck: ``Semantics.stuck``; goal: not goal at GOAL rows;
   an invariant: its negation; unreachability of GOAL: true at GOAL rows); for termination
   also a lexicographic ranking per transition: (SCC level up) or (same SCC and the budget it
   has left down) or (same budget left and the row's position in the SCC's budget-free DAG
   up) — derived here, not taken from the engine, and checked.

Because the checks are generated from the mission and the claim alone, ``aprim recheck``
regenerates every script from the claim it contains and compares it byte for byte before a
solver sees it: a script edited anywhere but in the claim is rejected outright, an edited claim
is judged by the solvers.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import z3

from proofs.model.smt_text import conj as _and
from proofs.model.smt_text import disj as _or
from proofs.model.structure import strongly_connected
from proofs.model.transition_relation import Move, TransitionRelation, quote
from spec.model import Mission, RowKind

__all__ = ["CHECKS_PER_SCRIPT", "CHECK_MARK", "CHUNK_MARK", "Assembler", "Standalone", "claim_is_term",
           "claims_from_horn", "read_claims"]

#: Rows whose checks share one ``check-sat`` (a disjunction): fewer solver calls.
CHECKS_PER_SCRIPT = 40
#: Ends the prelude shared by every script of a mission; each chunk of rows after it is a
#: scope with its rows' relation, the claims (``|inv r|``, ``|rank r|``) and checks.
CHECK_MARK = "; ---- chunks of rows: relation, claim and checks; each check must answer unsat"
#: Opens each chunk's scope.
CHUNK_MARK = "; ---- chunk: "
_INV = "(define-fun |inv "
_RANK = "(define-fun |rank "
_SPENT = re.compile(r"spent@(\d+)")


@dataclass(frozen=True, slots=True)
class Standalone:
    """One obligation's complete problem: ``text``, its ``labels`` (one per check-sat) and
    what it leaves to the engine's own scripts (``gaps``; empty when it stands alone)."""

    text: str
    labels: tuple[str, ...]
    gaps: tuple[str, ...] = ()


def claim_is_term(text: str) -> bool:
    """Whether ``text`` is one balanced SMT-LIB2 term (no command can hide in a claim)."""
    depth, items, i = 0, 0, 0
    while i < len(text):
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c in "\";":
            return False  # no strings, no comments
        if depth == 0:
            items += 1
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
            if depth < 0:
                return False
        elif c == "|":
            j = text.find("|", i + 1)
            if j < 0:
                return False
            i = j
        else:
            while i + 1 < len(text) and not text[i + 1].isspace() and text[i + 1] not in "()|":
                i += 1
        i += 1
    return depth == 0 and items == 1


def claims_from_horn(enc_names: Sequence[str], counters: Mapping[int, Sequence[int]],
                     interpretation: Mapping[str, z3.ExprRef], ctx: z3.Context,
                     sorts: Sequence[z3.SortRef]) -> tuple[tuple[int, str], ...]:
    """Spacer's interpretation of ``R<row>(vars..., counters of its SCC...)`` as claims."""
    out = []
    for row, cs in counters.items():
        f = interpretation.get(f"R{row}")
        if f is None:
            continue
        consts = [z3.Const(n, s) for n, s in zip(enc_names, sorts)]
        consts += [z3.Int(f"spent@{b}", ctx) for b in cs]
        term = z3.substitute_vars(f, *consts) if consts else f
        out.append((row, " ".join(term.sexpr().split())))
    return tuple(out)


def read_claims(text: str) -> tuple[dict[int, str], dict[int, str]] | None:
    """The invariant and ranking claims of a script written by :meth:`Assembler.script`
    (None when one is malformed or a row's claim is stated twice differently)."""
    if CHECK_MARK not in text:
        return None
    inv: dict[int, str] = {}
    rank: dict[int, str] = {}
    for line in text.split(CHECK_MARK, 1)[1].splitlines():
        if line.startswith(_INV):
            prefix, sort, into = _INV, ") Bool ", inv
        elif line.startswith(_RANK):
            prefix, sort, into = _RANK, ") Int ", rank
        else:
            continue
        head, _, rest = line[len(prefix):].partition("| ")
        if not head.isdigit() or not rest.endswith(")"):
            return None
        _params, sep, body = rest.partition(sort)
        if not sep or into.setdefault(int(head), body[:-1]) != body[:-1]:
            return None
    return inv, rank


def _mentioned(claim: str) -> set[int]:
    """The budgets a claim names (``spent@<row>``)."""
    return {int(n) for n in _SPENT.findall(claim)}


class Assembler:
    """Builds stand-alone problems for one mission (the relation is built once, shared)."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.rel = TransitionRelation(mission)
        succ: dict[int, list[int]] = {}
        for r in mission.rows:
            succ[r.id] = [m.target for m in self.rel.moves.get(r.id, ())]
        comps = list(reversed(strongly_connected([r.id for r in mission.rows], succ)))
        self.level = {row: k for k, comp in enumerate(comps) for row in comp}
        self.members = {k: sorted(comp) for k, comp in enumerate(comps)}
        self.budgets = {k: [b for b in comp_rows if mission.row(b).retries is not None]
                        for k, comp_rows in self.members.items()}
        self._carried: dict[int, list[int]] = {}
        self._order = {r.id: k for k, r in enumerate(mission.rows)}

    # ------------------------------------------------------------ the SCC structure

    def local(self, row: int) -> list[int]:
        """The budgeted rows of ``row``'s SCC (the budgets its state carries)."""
        return self.budgets[self.level[row]]

    def carried(self, row: int) -> list[int]:
        """The budgets ``Inv_row`` takes: those of the row's SCC that its claim mentions."""
        return self._carried.get(row, [])

    def inv_params(self, row: int) -> str:
        rel = self.rel
        parts = [rel.params()] + [f"({rel.spent[b]} Int)" for b in self.carried(row)]
        return " ".join(p for p in parts if p)

    def inv_call(self, row: int, nxt: bool, after: Mapping[int, str] | None = None) -> str:
        rel = self.rel
        names = list(rel.nxt if nxt else rel.cur)
        names += [(after or {}).get(b, rel.spent[b]) for b in self.carried(row)]
        return rel.call(quote(f"inv {row}"), " ".join(names))

    def bound(self, row: int, term: str | None = None) -> str:
        """``S_row``: a budgeted row's own budget is spent between 0 and its retries (every
        other move leaves it as it is, see :meth:`after`: this is its whole invariant)."""
        retries = self.mission.row(row).retries
        if retries is None:
            return "true"
        return f"(<= 0 {term or self.rel.spent[row]} {retries})"

    def after(self, move: Move) -> dict[int, str]:
        """Budget terms after ``move`` (of the target's SCC and the moving row): kept within
        an SCC, one more on a retry, 0 on entering another SCC (it was never visited)."""
        rel = self.rel
        if self.level[move.target] != self.level[move.row]:
            return {b: "0" for b in self.local(move.target)}
        out = {b: rel.spent[b] for b in self.local(move.target)}
        if move.budget == "retry":
            out[move.row] = f"(+ {rel.spent[move.row]} 1)"
        return out

    def ranking(self, inv: Mapping[int, str], ranks: Mapping[int, str]
                ) -> tuple[dict[int, int] | None, str]:
        """Each row's position in its SCC's budget-free graph, condensed (sinks last): a
        component with a cycle must have the engine's value ranking for every row of it
        (None with why, when it has not). Rows whose invariant is false are left out."""
        pos: dict[int, int] = {}
        for rows in self.members.values():
            live = [r for r in rows if inv.get(r, "true") != "false"]
            inside = set(live)
            succ = {r: [m.target for m in self.rel.moves.get(r, ())
                        if m.target in inside and m.budget != "retry"] for r in live}
            order = strongly_connected(live, succ)  # sinks first
            for i, comp in enumerate(reversed(order)):
                cyclic = len(comp) > 1 or comp[0] in succ[comp[0]]
                missing = [r for r in comp if r not in ranks]
                if cyclic and missing:
                    return None, (f"rows {sorted(comp)} form a cycle no budget cuts and no "
                                  "value ranking was handed out for rows "
                                  f"{missing}: the engine's scripts cover it")
                for r in comp:
                    pos[r] = i
        return pos, ""

    # ------------------------------------------------------------ bad states

    def bad(self, obligation: str) -> dict[int, str] | None:
        """Per row, the states the obligation forbids (None: not a state obligation)."""
        m, rel = self.mission, self.rel
        goals = [r for r in m.rows if r.kind is RowKind.GOAL]
        if obligation in ("no-stuck", "termination"):
            return {r.id: rel.stuck(r) for r in m.rows if not r.terminal}
        if obligation == "reachable":
            return {r.id: "true" for r in goals}
        if obligation == "goal":
            if m.goal is None:
                return None
            return {r.id: f"(not {rel.holds(m.goal.expr)})" for r in goals}
        if obligation.startswith("invariant:"):
            name = obligation.split(":", 1)[1]
            for inv in m.invariants:
                if inv.name == name:
                    return {r.id: f"(not {rel.holds(inv.contract.expr)})" for r in m.rows}
        return None

    # ------------------------------------------------------------ the problem

    def script(self, obligation: str, claims: Mapping[int, str], header: str,
               ranks: Mapping[int, str] | None = None) -> Standalone | None:
        """The whole problem for ``obligation`` from ``claims`` (a row left out: true) and,
        for termination, the value ``ranks`` of cycles no budget cuts.

        Rows are taken in chunks of :data:`CHECKS_PER_SCRIPT`; each chunk is one scope
        ``(push 1) ... (pop 1)`` holding its rows' relation, the claims of its rows and of
        their successors, and its checks."""
        bad = self.bad(obligation)
        if bad is None:
            return None
        m, rel = self.mission, self.rel
        inv = {r.id: claims.get(r.id, "true") for r in m.rows}
        self._carried = {r.id: [b for b in self.local(r.id) if b in _mentioned(inv[r.id])]
                         for r in m.rows}
        rank = dict(ranks or {}) if obligation == "termination" else {}
        gaps: tuple[str, ...] = ()
        pos: dict[int, int] | None = None
        if obligation == "termination":
            pos, why = self.ranking(inv, rank)
            gaps = (why,) if pos is None else ()
        lines = [header, "(set-logic ALL)", rel.prelude().rstrip("\n"), CHECK_MARK]
        labels: list[str] = []
        start = m.start.id
        rows = list(m.rows)
        for k in range(0, len(rows), CHECKS_PER_SCRIPT):
            chunk = rows[k:k + CHECKS_PER_SCRIPT]
            ids = [r.id for r in chunk]
            span = f"rows {min(ids)}..{max(ids)}"
            checks: list[tuple[str, list[str]]] = []
            if start in ids:
                here = _and([self.bound(start), self.inv_call(start, False)])
                checks.append(("init => S and Inv at START", [f"(and init (not {here}))"]))
            checks.append((f"Inv is inductive: {span}", self._inductive(inv, ids)))
            checks.append((f"Inv => not bad ({obligation}): {span}",
                           [f"(and dom {self._here(r)} {bad[r]})" for r in ids
                            if r in bad and bad[r] != "false" and inv[r] != "false"]))
            if pos is not None:
                checks.append((f"the ranking decreases: {span}",
                               self._decrease(inv, pos, rank, ids)))
            checks = [(label, fs) for label, fs in checks if fs]
            if not checks:
                continue
            near = sorted(set(ids) | {mv.target for r in ids for mv in rel.moves.get(r, ())},
                          key=self._order.__getitem__)
            lines += [f"{CHUNK_MARK}{span}", "(push 1)"]
            lines += [d for r in ids if (d := rel.row_definitions(r))]
            lines += [f"{_INV}{r}| ({self.inv_params(r)}) Bool {inv[r]})" for r in near]
            lines += [f"{_RANK}{r}| ({rel.params()}) Int {rank[r]})" for r in near if r in rank]
            for label, fs in checks:
                labels.append(label)
                lines += [f"; check {len(labels)}: {label}", "(push 1)",
                          f"(assert {_or(fs)})", "(check-sat)", "(pop 1)"]
            lines.append("(pop 1)")
        return Standalone("\n".join(lines) + "\n", tuple(labels), gaps)

    def _here(self, row: int) -> str:
        return _and([self.bound(row), self.inv_call(row, False)])

    def _inductive(self, inv: Mapping[int, str], ids: Sequence[int]) -> list[str]:
        out = []
        for rid in ids:
            r = self.mission.row(rid)
            if inv[r.id] == "false":
                continue
            for mv in self.rel.moves.get(r.id, ()):
                after = self.after(mv)
                own = self.bound(r.id, f"(+ {self.rel.spent[r.id]} 1)") \
                    if mv.budget == "retry" else "true"
                there = _and([own, self.inv_call(mv.target, True, after)])
                out.append(f"(and dom {self._here(r.id)} {mv.name} (not {there}))")
        return out

    def _decrease(self, inv: Mapping[int, str], pos: Mapping[int, int],
                  rank: Mapping[int, str], ids: Sequence[int]) -> list[str]:
        """Lexicographic (SCC level up, budget left in the SCC down, position in the SCC's
        budget-free condensation up, value rank down) per transition."""
        out = []
        for rid in ids:
            r = self.mission.row(rid)
            if inv[r.id] == "false":
                continue
            for mv in self.rel.moves.get(r.id, ()):
                if self.mission.row(mv.target).terminal:
                    continue  # the run ends
                if self.level[mv.target] > self.level[r.id]:
                    down = "true"  # leaves the SCC forward along the DAG
                elif self.level[mv.target] < self.level[r.id]:
                    down = "false"
                else:
                    after = self.after(mv)
                    left = self._left(mv, None)
                    left2 = self._left(mv, after)
                    if inv.get(mv.target, "true") == "false":
                        continue  # the target is never reached: inductiveness says so
                    if pos[mv.target] > pos[r.id]:
                        step = "true"
                    elif pos[mv.target] < pos[r.id] or r.id not in rank:
                        step = "false"
                    else:
                        there = self.inv_call(mv.target, True, after)
                        r2 = self.rel.call(quote(f"rank {mv.target}"), " ".join(self.rel.nxt))
                        r1 = self.rel.call(quote(f"rank {r.id}"), " ".join(self.rel.cur))
                        step = f"(and {there} (< {r2} {r1}))"
                    down = _or([f"(< {left2} {left})", _and([f"(= {left2} {left})", step])])
                out.append(f"(and dom {self._here(r.id)} {mv.name} (not {down}))")
        return out

    def _left(self, mv: Move, after: Mapping[int, str] | None) -> str:
        """The budget the SCC has left, sum of retries - spent over its budgeted rows; every
        term but the moving row's is the same before and after (:meth:`after`), so the
        comparison is printed over that term alone (the others cancel)."""
        if mv.budget != "retry":
            return "0"
        spent = self.rel.spent[mv.row]
        if after is not None:
            spent = f"(+ {spent} 1)"
        return f"(- {self.mission.row(mv.row).retries} {spent})"
