"""SMT-LIB2 text for a mission's contracts and transitions, printed directly (no solver).

The same encoding as :mod:`proofs.model.encoding` (booleans are ``Bool``; ints and enums are
``Int``, an enum value being its index), written as text so that certificates for large
tables cost string work rather than solver-API calls. A current-state variable ``x`` is the
constant ``x``, its next-state copy ``|x'|``. A fresh solver re-checks whatever is printed
here, so a mistake in this printer shows as a certificate that does not re-check.

>>> # SmtText(mission).expr(parse("at == shelf and not holding")) -> "(and (= at 1) (not holding))"
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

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
    Value,
    Var,
    mentioned,
)
from spec.model import Mission, Outcome, Row, RowKind

__all__ = ["SmtText", "conj", "disj", "in_ranges", "neg"]


def conj(parts: Sequence[str]) -> str:
    items = [p for p in parts if p != "true"]
    if "false" in items:
        return "false"
    if not items:
        return "true"
    return items[0] if len(items) == 1 else f"(and {' '.join(items)})"


def disj(parts: Sequence[str]) -> str:
    items = [p for p in parts if p != "false"]
    if "true" in items:
        return "true"
    if not items:
        return "false"
    return items[0] if len(items) == 1 else f"(or {' '.join(items)})"


def neg(part: str) -> str:
    if part == "true":
        return "false"
    if part == "false":
        return "true"
    return f"(not {part})"


def in_ranges(name: str, values: Iterable[int]) -> str:
    """``name`` is one of ``values``, printed as maximal runs of consecutive integers."""
    runs: list[list[int]] = []
    for v in sorted(set(values)):
        if runs and runs[-1][1] == v - 1:
            runs[-1][1] = v
        else:
            runs.append([v, v])
    return disj([f"(= {name} {_int(lo)})" if lo == hi
                 else f"(and (>= {name} {_int(lo)}) (<= {name} {_int(hi)}))"
                 for lo, hi in runs])


def _int(n: int) -> str:
    return str(n) if n >= 0 else f"(- {-n})"


class SmtText:
    """Printer for one mission's terms over the current (``cur``) and next (``nxt``) state."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.vars = mission.variables
        self.names = tuple(v.name for v in mission.variables)
        self.physical = frozenset(v.name for v in mission.variables if v.physical)
        self.cur = {n: n for n in self.names}
        self.nxt = {n: f"|{n}'|" for n in self.names}

    def declarations(self) -> str:
        lines = []
        for v in self.vars:
            sort = "Bool" if isinstance(v.type, BoolType) else "Int"
            lines.append(f"(declare-fun {self.cur[v.name]} () {sort})")
            lines.append(f"(declare-fun {self.nxt[v.name]} () {sort})")
        return "\n".join(lines) + "\n"

    def script(self, title: str, formulas: Sequence[str]) -> str:
        """A script asserting ``or(formulas)``: unsat iff every formula is unsat."""
        safe = title.replace("\n", " ")
        return (f"; {safe}\n(set-logic QF_LIA)\n{self.declarations()}"
                f"(assert {disj(list(formulas))})\n(check-sat)\n")

    # ------------------------------------------------------------ values and expressions

    def literal(self, i: int, value: Value) -> str:
        t = self.vars[i].type
        if isinstance(t, EnumType):
            return str(t.values.index(str(value)))
        if isinstance(t, IntType):
            return _int(int(value))
        return "true" if value else "false"

    def equals(self, i: int, value: Value, nxt: bool = False) -> str:
        name = (self.nxt if nxt else self.cur)[self.names[i]]
        if isinstance(self.vars[i].type, BoolType):
            return name if value else f"(not {name})"
        return f"(= {name} {self.literal(i, value)})"

    def member(self, i: int, allowed: Iterable[Value], nxt: bool = False) -> str:
        """Variable ``i`` takes one of ``allowed``: an int or enum as value ranges (``(and
        (>= x 0) (<= x 2))`` rather than three equalities), a bool as its literal."""
        if isinstance(self.vars[i].type, BoolType):
            return disj([self.equals(i, x, nxt) for x in sorted(allowed, key=bool)])
        name = (self.nxt if nxt else self.cur)[self.names[i]]
        codes = [int(self.literal_code(i, x)) for x in allowed]
        return in_ranges(name, codes)

    def literal_code(self, i: int, value: Value) -> int:
        t = self.vars[i].type
        if isinstance(t, EnumType):
            return t.values.index(str(value))
        return int(value)

    def bound(self, i: int, nxt: bool = False) -> str:
        name = (self.nxt if nxt else self.cur)[self.names[i]]
        t = self.vars[i].type
        if isinstance(t, EnumType):
            return f"(and (>= {name} 0) (< {name} {len(t.values)}))"
        if isinstance(t, IntType):
            return f"(and (>= {name} {_int(t.lo)}) (<= {name} {_int(t.hi)}))"
        return "true"

    def bounds(self, nxt: bool = False) -> str:
        return conj([self.bound(i, nxt) for i in range(len(self.names))])

    def expr(self, e: Expr, nxt: bool = False) -> str:
        """``e`` over ``cur`` (or ``nxt``, with ``old(x)`` read from ``cur``)."""
        if isinstance(e, Const):
            if isinstance(e.type, EnumType):
                return str(e.type.values.index(str(e.value)))
            if isinstance(e.value, bool):
                return "true" if e.value else "false"
            return _int(int(e.value))
        if isinstance(e, Var):
            return (self.nxt if nxt and not e.old else self.cur)[e.name]
        if isinstance(e, Not):
            return f"(not {self.expr(e.arg, nxt)})"
        if isinstance(e, BoolOp):
            args = " ".join(self.expr(a, nxt) for a in e.args)
            op = {"and": "and", "or": "or"}.get(e.op, "=>")
            return f"({op} {args})"
        if isinstance(e, Compare):
            a, b = self.expr(e.left, nxt), self.expr(e.right, nxt)
            if e.op == "!=":
                return f"(not (= {a} {b}))"
            return f"({'=' if e.op == '==' else e.op} {a} {b})"
        if isinstance(e, Arith):
            return f"({e.op} {self.expr(e.left, nxt)} {self.expr(e.right, nxt)})"
        if isinstance(e, Neg):
            return f"(- {self.expr(e.arg, nxt)})"
        raise TypeError(f"not an expression: {e!r}")

    def holds(self, e: Expr | None, nxt: bool = False) -> str:
        return "true" if e is None else self.expr(e, nxt)

    # ------------------------------------------------------------ outcomes

    def guard(self, row: Row, outcome: Outcome) -> str:
        """Mirror of ``Encoding.guard`` over ``cur`` (a false ``pre`` allows no outcome)."""
        if row.terminal:
            return "false"
        own = self._own_guard(row, outcome)
        return own if row.pre is None else conj([self.expr(row.pre.expr), own])

    def _own_guard(self, row: Row, outcome: Outcome) -> str:
        if outcome is Outcome.OK:
            return self.holds(row.ok_if.expr if row.ok_if else None)
        if outcome is Outcome.FAIL:
            if row.fail_if is not None:
                return self.expr(row.fail_if.expr)
            if row.kind is RowKind.ACTION:
                return "true"
            if row.ok_if is None:
                return "false"
            return neg(self.expr(row.ok_if.expr))
        return "true" if row.can_give_up else "false"

    def effect(self, row: Row, outcome: Outcome) -> str:
        """Mirror of ``Encoding.effect``: guard, frame rule, bounds, the contract."""
        if outcome is Outcome.OK:
            e = row.post.expr if row.post else None
            allowed = frozenset(self.names)
        elif outcome is Outcome.FAIL:
            e = row.on_fail.expr if row.on_fail else None
            allowed = frozenset(self.names) - self.physical
        else:
            e, allowed = None, frozenset()
        free = frozenset() if e is None else mentioned(e) & allowed
        parts = [self.guard(row, outcome)]
        for i, n in enumerate(self.names):
            parts.append(self.bound(i, nxt=True) if n in free
                         else f"(= {self.nxt[n]} {self.cur[n]})")
        if e is not None:
            parts.append(self.expr(e, nxt=True))
        return conj(parts)
