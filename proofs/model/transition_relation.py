"""A mission's transition relation as SMT-LIB2 text, written from :mod:`spec.semantics` alone.

This generator shares no code with the engines' encodings (:mod:`proofs.model.encoding`, and
:mod:`proofs.model.smt_text` but for its two string joins ``conj``/``disj``): it reads the rules of ``spec/semantics.py`` (guards, the frame rule,
bounds, a Fail restoring physical variables, budgets that never reset) and prints them as
definitions a certificate's checks are stated over. A stand-alone certificate
(:mod:`proofs.evidence.certificate_assembly`) is this text plus an invariant claim plus its checks, so a
mistake in an engine's encoding cannot make its own proof re-check.

The state is ``pc`` (the row id), one constant per variable (booleans are ``Bool``; ints and
enums are ``Int``, an enum value being its index in the declaration) and ``|spent@r|`` per
budgeted row r (Fails of r that went to its ``fail`` successor so far); the next state's
variables end in ``'`` (budgets after a move are terms, see ``move``). Definitions:

* ``dom`` — every current variable within its domain;
* ``init`` — the initial state (START row, initial values, no budget spent);
* ``|effect k|`` (parameters: current then next variables) — an outcome is allowed and
  leads from the current values to the next ones (guard with ``pre``, frame rule, bounds of
  the changed variables, the contract); one definition per distinct effect, in the prelude,
  named by every row outcome that has it (:meth:`TransitionRelation.eff_name`);
* ``|move r k|`` — the k-th transition out of row ``r``: an effect, the budget condition
  (a budgeted Fail goes to ``fail`` while ``spent@r < retries``, to ``exhausted`` after) and
  ``pc' = target``; :attr:`TransitionRelation.moves` lists them with their target and budget
  kind (a ``retry`` move spends one: ``spent@r' = spent@r + 1``; every other move leaves every
  budget as it is) so that checks can be stated per transition;
* ``|possible k|`` — an effect has some successor values (an ``exists`` over the next
  values when its contract leaves any free, otherwise quantifier-free), shared the same way
  (:meth:`TransitionRelation.can_name`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from proofs.model.smt_text import conj as _and
from proofs.model.smt_text import disj as _or
from spec.expr import (
    Arith,
    BoolOp,
    BoolType,
    Compare,
    Const,
    EnumType,
    Expr,
    IntType,
    Neg,
    Not,
    Var,
    mentioned,
)
from spec.model import Mission, Outcome, Row, RowKind

__all__ = ["FORMAT", "Move", "TransitionRelation", "quote"]

#: Named in every prelude, so that a change of this generator's output is visible.
FORMAT = "aprim-transition-relation/2"


def quote(name: str) -> str:
    """An SMT-LIB2 quoted symbol (``|x|`` is the same symbol as ``x``)."""
    if "|" in name or "\\" in name:
        raise ValueError(f"name {name!r} cannot be an SMT-LIB2 symbol")
    return f"|{name}|"


def _num(n: int) -> str:
    return str(n) if n >= 0 else f"(- {-n})"


@dataclass(frozen=True, slots=True)
class Move:
    """One transition of the relation: ``name`` is its definition, ``target`` the next row."""

    row: int
    outcome: Outcome
    target: int
    name: str
    budget: str  # "" (no budget), "retry" (spent < retries) or "exhausted" (spent = retries)


class TransitionRelation:
    """The relation of one mission: :meth:`prelude` text and the :attr:`moves` per row."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.vars = mission.variables
        self.cur = tuple(quote(v.name) for v in mission.variables)
        self.nxt = tuple(quote(v.name + "'") for v in mission.variables)
        self.sorts = tuple("Bool" if isinstance(v.type, BoolType) else "Int"
                           for v in mission.variables)
        self.budgeted = tuple(r for r in mission.rows if r.retries is not None)
        self.spent = {r.id: quote(f"spent@{r.id}") for r in self.budgeted}
        self.index = {v.name: i for i, v in enumerate(mission.variables)}
        self.physical = frozenset(v.name for v in mission.variables if v.physical)
        self.moves: dict[int, tuple[Move, ...]] = {}
        self._rows: dict[int, str] = {}
        self._eff_of: dict[tuple[int, Outcome], str] = {}
        self._can_of: dict[tuple[int, Outcome], str] = {}
        self._text = self._build()

    # ------------------------------------------------------------ terms

    def params(self, nxt: bool = False) -> str:
        """``(x Int) (b Bool) ...`` over the current (or next) variables."""
        names = self.nxt if nxt else self.cur
        return " ".join(f"({n} {s})" for n, s in zip(names, self.sorts))

    def call(self, name: str, args: str) -> str:
        return f"({name} {args})" if args else name

    def value(self, i: int, value: object) -> str:
        t = self.vars[i].type
        if isinstance(t, EnumType):
            return str(t.values.index(str(value)))
        if isinstance(t, IntType):
            return _num(int(str(value)))
        return "true" if value else "false"

    def in_domain(self, i: int, name: str) -> str:
        t = self.vars[i].type
        if isinstance(t, EnumType):
            return f"(and (<= 0 {name}) (<= {name} {len(t.values) - 1}))"
        if isinstance(t, IntType):
            return f"(and (<= {_num(t.lo)} {name}) (<= {name} {_num(t.hi)}))"
        return "true"

    def term(self, e: Expr, now: Sequence[str], before: Sequence[str]) -> str:
        """``e`` with variables read from ``now`` and ``old(x)`` from ``before``."""
        if isinstance(e, Const):
            if isinstance(e.type, EnumType):
                return str(e.type.values.index(str(e.value)))
            if isinstance(e.value, bool):
                return "true" if e.value else "false"
            return _num(int(e.value))
        if isinstance(e, Var):
            return (before if e.old else now)[self.index[e.name]]
        if isinstance(e, Not):
            return f"(not {self.term(e.arg, now, before)})"
        if isinstance(e, BoolOp):
            args = [self.term(a, now, before) for a in e.args]
            if e.op == "and":
                return "(and " + " ".join(args) + ")" if len(args) > 1 else args[0]
            if e.op == "or":
                return "(or " + " ".join(args) + ")" if len(args) > 1 else args[0]
            out = args[-1]  # implies, right-associative
            for a in reversed(args[:-1]):
                out = f"(=> {a} {out})"
            return out
        if isinstance(e, Compare):
            a, b = self.term(e.left, now, before), self.term(e.right, now, before)
            if e.op == "==":
                return f"(= {a} {b})"
            if e.op == "!=":
                return f"(not (= {a} {b}))"
            return f"({e.op} {a} {b})"
        if isinstance(e, Arith):
            return f"({e.op} {self.term(e.left, now, before)} {self.term(e.right, now, before)})"
        if isinstance(e, Neg):
            return f"(- {self.term(e.arg, now, before)})"
        raise TypeError(f"not an expression: {e!r}")

    def holds(self, e: Expr | None) -> str:
        """``e`` over the current state (true when absent)."""
        return "true" if e is None else self.term(e, self.cur, self.cur)

    # ------------------------------------------------------------ semantics.py, as text

    def guard(self, row: Row, outcome: Outcome) -> str:
        """``guard_allows``: no outcome when ``pre`` is false; then the outcome's own guard."""
        if row.terminal:
            return "false"
        if outcome is Outcome.OK:
            own = self.holds(row.ok_if.expr if row.ok_if else None)
        elif outcome is Outcome.FAIL:
            if row.fail_if is not None:
                own = self.holds(row.fail_if.expr)
            elif row.kind is RowKind.ACTION:
                own = "true"
            elif row.ok_if is None:
                own = "false"
            else:
                own = f"(not {self.holds(row.ok_if.expr)})"
        else:
            own = "true" if row.can_give_up else "false"
        return _and([self.holds(row.pre.expr if row.pre else None), own])

    def changed(self, row: Row, outcome: Outcome) -> tuple[Expr | None, frozenset[str]]:
        """The outcome's contract and the variables it may change (``Semantics._changeable``
        restricted to what the contract mentions: the frame rule)."""
        if outcome is Outcome.OK:
            e, allowed = (row.post.expr if row.post else None), frozenset(self.index)
        elif outcome is Outcome.FAIL:
            e = row.on_fail.expr if row.on_fail else None
            allowed = frozenset(self.index) - self.physical
        else:
            return None, frozenset()
        return e, (frozenset() if e is None else mentioned(e) & allowed)

    def _effect(self, row: Row, outcome: Outcome) -> str:
        e, free = self.changed(row, outcome)
        parts = [self.guard(row, outcome)]
        for i, v in enumerate(self.vars):
            if v.name in free:
                parts.append(self.in_domain(i, self.nxt[i]))
            else:
                parts.append(f"(= {self.nxt[i]} {self.cur[i]})")
        if e is not None:
            parts.append(self.term(e, self.nxt, self.cur))
        return _and(parts)

    def _can(self, row: Row, outcome: Outcome, eff: str) -> str:
        _, free = self.changed(row, outcome)
        if not free:
            return self.call(eff, " ".join(self.cur + self.cur))
        nxt = [self.nxt[i] if v.name in free else self.cur[i] for i, v in enumerate(self.vars)]
        bound = " ".join(f"({self.nxt[i]} {self.sorts[i]})" for i, v in enumerate(self.vars)
                         if v.name in free)
        return f"(exists ({bound}) {self.call(eff, ' '.join(self.cur + tuple(nxt)))})"

    def eff_name(self, row: int, outcome: Outcome) -> str:
        """The shared ``|effect k|`` that row ``row``'s ``outcome`` is."""
        return self._eff_of[(row, outcome)]

    def can_name(self, row: int, outcome: Outcome) -> str:
        """The shared ``|possible k|`` of row ``row``'s ``outcome``."""
        return self._can_of[(row, outcome)]

    def _moves(self, row: Row, effects: dict[Outcome, str]) -> list[tuple[Move, str]]:
        """``Semantics.next_row`` per outcome: (move, its defining formula)."""
        out: list[tuple[Move, str]] = []
        eff = self.call_eff(row.id)

        def add(outcome: Outcome, target: int | None, budget: str, extra: list[str]) -> None:
            if target is None:
                return  # the table leaves it open: no successor (stuck, see no-stuck)
            if effects[outcome] == "false":
                return  # the row's kind rules the outcome out whatever the state
            name = quote(f"move {row.id} {len(out)}")
            body = _and([eff[outcome], f"(= |pc'| {target})"] + extra)
            out.append((Move(row.id, outcome, target, name, budget), body))

        if row.terminal:
            return out
        add(Outcome.OK, row.ok, "", [])
        if row.retries is None:
            add(Outcome.FAIL, row.fail, "", [])
        else:
            s = self.spent[row.id]
            add(Outcome.FAIL, row.fail, "retry", [f"(< {s} {row.retries})"])
            add(Outcome.FAIL, row.exhausted, "exhausted", [f"(>= {s} {row.retries})"])
        add(Outcome.GIVEUP, self.mission.giveup.id, "", [])
        return out

    def call_eff(self, row: int) -> dict[Outcome, str]:
        args = " ".join(self.cur + self.nxt)
        return {o: self.call(self.eff_name(row, o), args) for o in Outcome}

    def _build(self) -> str:
        m = self.mission
        lines = [f"; transition relation of mission {m.name} ({FORMAT}, from spec/semantics.py)",
                 "(declare-fun pc () Int)", "(declare-fun |pc'| () Int)"]
        for names in (self.cur, self.nxt):
            lines += [f"(declare-fun {n} () {s})" for n, s in zip(names, self.sorts)]
        for r in self.budgeted:
            lines.append(f"(declare-fun {self.spent[r.id]} () Int)")
        lines.append("(define-fun dom () Bool "
                     + _and([self.in_domain(i, n) for i, n in enumerate(self.cur)]) + ")")
        init = [f"(= pc {m.start.id})"]
        init += [f"(= {self.cur[i]} {self.value(i, v.init)})" for i, v in enumerate(self.vars)]
        init += [f"(= {self.spent[r.id]} 0)" for r in self.budgeted]
        lines.append(f"(define-fun init () Bool {_and(init)})")
        pars = (self.params() + " " + self.params(nxt=True)).strip()
        # One definition per distinct effect (and its 'possible'): rows of the same contracts
        # name the same one, so a table of repeated blocks states each effect once.
        shared: dict[str, str] = {}
        possible: dict[str, str] = {}
        per_row: dict[int, dict[Outcome, str]] = {}
        for row in m.rows:
            if row.terminal:
                continue
            effects = per_row[row.id] = {o: self._effect(row, o) for o in Outcome}
            for o in Outcome:
                name = shared.get(effects[o])
                if name is None:
                    name = shared[effects[o]] = quote(f"effect {len(shared)}")
                    lines.append(f"(define-fun {name} ({pars}) Bool {effects[o]})")
                self._eff_of[(row.id, o)] = name
                can = self._can(row, o, name)
                cname = possible.get(can)
                if cname is None:
                    cname = possible[can] = quote(f"possible {len(possible)}")
                    lines.append(f"(define-fun {cname} () Bool {can})")
                self._can_of[(row.id, o)] = cname
        for row in m.rows:
            if row.terminal:
                self._rows[row.id] = ""
                self.moves[row.id] = ()
                continue
            effects = per_row[row.id]
            defs = [f"; row {row.id} {row.label}"]
            moves = self._moves(row, effects)
            self.moves[row.id] = tuple(mv for mv, _ in moves)
            defs += [f"(define-fun {mv.name} () Bool {body})" for mv, body in moves]
            self._rows[row.id] = "\n".join(defs)
        return "\n".join(lines) + "\n"

    def prelude(self) -> str:
        """The state's declarations, ``dom`` and ``init`` (no ``set-logic``, no assertion)."""
        return self._text

    def row_definitions(self, row: int) -> str:
        """Row ``row``'s ``move`` definitions (empty for terminal rows; the effects they name
        are shared, in the prelude):
        a certificate states them in the scope of the checks that use them, so that a solver
        holds a few rows' definitions at a time (cvc5's cost per check-sat grows with the
        number of definitions in scope)."""
        return self._rows[row]

    def stuck(self, row: Row) -> str:
        """``Semantics.stuck`` at ``row`` over the current state (false at terminal rows)."""
        if row.terminal:
            return "false"
        can = {o: self.can_name(row.id, o) for o in Outcome}
        parts = [f"(not {self.holds(row.pre.expr)})" if row.pre else "false",
                 "(not " + _or(list(can.values())) + ")"]
        if row.ok is None:
            parts.append(can[Outcome.OK])
        if row.retries is None:
            if row.fail is None:
                parts.append(can[Outcome.FAIL])
        else:
            s = self.spent[row.id]
            if row.fail is None:
                parts.append(f"(and {can[Outcome.FAIL]} (< {s} {row.retries}))")
            if row.exhausted is None:
                parts.append(f"(and {can[Outcome.FAIL]} (>= {s} {row.retries}))")
        return _or(parts)
