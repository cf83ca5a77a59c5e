"""The mission over z3: variable vectors, contracts as terms, one transition formula per edge.

Written to match :mod:`spec.semantics` exactly (the tests check that they agree):

* bools are z3 ``Bool``; ints and enums are ``Int`` (an enum value is its index), kept in range
  by :meth:`Encoding.bounds`;
* ``ok``: ``ok_if(v) and post(w, old=v)``, variables the post does not mention unchanged, the
  ones it mentions in range;
* ``fail``: the row's fail guard, physical variables unchanged (the restore), knowledge
  variables by ``on_fail`` and the frame rule;
* ``giveup``: allowed by the row, nothing changes.

Whether an outcome is *possible* at all (``ok_if`` and some ``w`` satisfying the post) is an
existential over ``w``; :meth:`Encoding.possible` eliminates it once per row (z3's ``qe``
tactic) so that every query and certificate stays quantifier-free.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import z3

from proofs.model.structure import contract_signature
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
    mentioned,
)
from spec.model import Mission, Outcome, Row, RowKind

__all__ = ["Encoding"]


class Encoding:
    """z3 terms for one mission; vectors are lists of z3 constants in declaration order."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.ctx = z3.Context()
        self.names = tuple(v.name for v in mission.variables)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.types = tuple(v.type for v in mission.variables)
        self.physical = frozenset(v.name for v in mission.variables if v.physical)
        self.cur = self.vector("")
        self.nxt = self.vector("'")
        self._possible: dict[tuple[str, ...], z3.BoolRef] = {}

    # ------------------------------------------------------------ vectors and values

    def sort(self, i: int) -> z3.SortRef:
        if isinstance(self.types[i], (IntType, EnumType)):
            return z3.IntSort(self.ctx)
        return z3.BoolSort(self.ctx)

    def sorts(self) -> list[z3.SortRef]:
        return [self.sort(i) for i in range(len(self.names))]

    def vector(self, suffix: str) -> list[z3.ExprRef]:
        return [z3.Const(n + suffix, self.sort(i)) for i, n in enumerate(self.names)]

    def int_const(self, name: str) -> z3.ArithRef:
        return z3.Int(name, self.ctx)

    def int_val(self, value: int) -> z3.ArithRef:
        return z3.IntVal(value, self.ctx)

    def true(self) -> z3.BoolRef:
        return z3.BoolVal(True, self.ctx)

    def false(self) -> z3.BoolRef:
        return z3.BoolVal(False, self.ctx)

    def literal(self, i: int, value: Value) -> z3.ExprRef:
        t = self.types[i]
        if isinstance(t, EnumType):
            return self.int_val(t.values.index(str(value)))
        if isinstance(t, IntType):
            return self.int_val(int(value))
        return z3.BoolVal(bool(value), self.ctx)

    def value(self, i: int, term: z3.ExprRef) -> Value:
        """The Python value of a z3 numeral or boolean for variable ``i``."""
        t = self.types[i]
        if isinstance(t, EnumType):
            return t.values[int(term.as_long())]
        if isinstance(t, IntType):
            return int(term.as_long())
        return bool(z3.is_true(term))

    def values(self, terms: Sequence[z3.ExprRef]) -> tuple[Value, ...]:
        return tuple(self.value(i, t) for i, t in enumerate(terms))

    def equals(self, vec: Sequence[z3.ExprRef], values: Sequence[Value]) -> z3.BoolRef:
        return self.conj([v == self.literal(i, x) for i, (v, x) in enumerate(zip(vec, values))])

    def conj(self, parts: Sequence[z3.BoolRef | bool]) -> z3.BoolRef:
        items = [p if isinstance(p, z3.BoolRef) else z3.BoolVal(p, self.ctx) for p in parts]
        if not items:
            return self.true()
        return items[0] if len(items) == 1 else z3.And(*items)

    def disj(self, parts: Sequence[z3.BoolRef]) -> z3.BoolRef:
        if not parts:
            return self.false()
        return parts[0] if len(parts) == 1 else z3.Or(*parts)

    def bound(self, i: int, term: z3.ExprRef) -> z3.BoolRef:
        t = self.types[i]
        if isinstance(t, EnumType):
            return z3.And(term >= 0, term < len(t.values))
        if isinstance(t, IntType):
            return z3.And(term >= t.lo, term <= t.hi)
        return self.true()

    def bounds(self, vec: Sequence[z3.ExprRef], only: frozenset[str] | None = None
               ) -> z3.BoolRef:
        return self.conj([self.bound(i, v) for i, v in enumerate(vec)
                          if isinstance(self.types[i], (IntType, EnumType))
                          and (only is None or self.names[i] in only)])

    def initial(self, vec: Sequence[z3.ExprRef]) -> z3.BoolRef:
        return self.equals(vec, [v.init for v in self.mission.variables])

    # ------------------------------------------------------------ expressions

    def term(self, expr: Expr, cur: Sequence[z3.ExprRef],
             old: Sequence[z3.ExprRef] | None = None) -> z3.ExprRef:
        """The z3 term of ``expr``: variables from ``cur``, ``old(x)`` from ``old``."""
        if isinstance(expr, Const):
            if isinstance(expr.type, EnumType):
                return self.int_val(expr.type.values.index(str(expr.value)))
            if isinstance(expr.value, bool):
                return z3.BoolVal(expr.value, self.ctx)
            return self.int_val(int(expr.value))
        if isinstance(expr, Var):
            src = old if expr.old else cur
            if src is None:
                raise ValueError(f"old({expr.name}) without an old state")
            return src[self.index[expr.name]]
        if isinstance(expr, Not):
            return z3.Not(self.term(expr.arg, cur, old))
        if isinstance(expr, BoolOp):
            args = [self.term(a, cur, old) for a in expr.args]
            if expr.op == "and":
                return z3.And(*args)
            if expr.op == "or":
                return z3.Or(*args)
            return z3.Implies(args[0], args[1])
        if isinstance(expr, Compare):
            lt, rt = self.term(expr.left, cur, old), self.term(expr.right, cur, old)
            ops = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b,
                   "<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
                   ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
            return ops[expr.op](lt, rt)
        if isinstance(expr, Arith):
            lt, rt = self.term(expr.left, cur, old), self.term(expr.right, cur, old)
            return lt + rt if expr.op == "+" else lt - rt
        if isinstance(expr, Neg):
            return -self.term(expr.arg, cur, old)
        raise TypeError(f"not an expression: {expr!r}")

    def holds(self, expr: Expr | None, cur: Sequence[z3.ExprRef],
              old: Sequence[z3.ExprRef] | None = None) -> z3.BoolRef:
        if expr is None:
            return self.true()
        t = self.term(expr, cur, old)
        assert isinstance(t, z3.BoolRef)
        return t

    # ------------------------------------------------------------ outcomes

    def guard(self, row: Row, outcome: Outcome, v: Sequence[z3.ExprRef]) -> z3.BoolRef:
        """Mirror of ``Semantics.guard`` (a false ``pre`` allows no outcome)."""
        if row.terminal:
            return self.false()
        own = self.own_guard(row, outcome, v)
        if row.pre is None:
            return own
        return self.conj([self.holds(row.pre.expr, v), own])

    def own_guard(self, row: Row, outcome: Outcome, v: Sequence[z3.ExprRef]) -> z3.BoolRef:
        """The outcome's own guard (``ok_if``, ``fail_if`` or its default, ``giveup``)."""
        if outcome is Outcome.OK:
            return self.holds(row.ok_if.expr if row.ok_if else None, v)
        if outcome is Outcome.FAIL:
            if row.fail_if is not None:
                return self.holds(row.fail_if.expr, v)
            if row.kind is RowKind.ACTION:
                return self.true()
            if row.ok_if is None:
                return self.false()
            return z3.Not(self.holds(row.ok_if.expr, v))
        return z3.BoolVal(row.can_give_up, self.ctx)

    def _changeable(self, row: Row, outcome: Outcome) -> tuple[Expr | None, frozenset[str]]:
        if outcome is Outcome.OK:
            expr = row.post.expr if row.post else None
            allowed = frozenset(self.names)
        elif outcome is Outcome.FAIL:
            expr = row.on_fail.expr if row.on_fail else None
            allowed = frozenset(self.names) - self.physical
        else:
            return None, frozenset()
        free = frozenset() if expr is None else mentioned(expr) & allowed
        return expr, free

    def effect(self, row: Row, outcome: Outcome, v: Sequence[z3.ExprRef],
               w: Sequence[z3.ExprRef]) -> z3.BoolRef:
        """The transition formula of ``outcome`` from ``v`` to ``w`` (guard included)."""
        expr, free = self._changeable(row, outcome)
        parts: list[z3.BoolRef] = [self.guard(row, outcome, v)]
        for i, name in enumerate(self.names):
            if name in free:
                parts.append(self.bound(i, w[i]))
            else:
                parts.append(w[i] == v[i])
        if expr is not None:
            # Unchanged variables read the same in w and v, so the post is evaluated on w.
            parts.append(self.holds(expr, w, v))
        return self.conj([p for p in parts if not z3.is_true(p)])

    @staticmethod
    def signature(row: Row, outcome: Outcome) -> tuple[str, ...]:
        """What :meth:`possible` and :meth:`effect` depend on (rows alike share one QE)."""
        return contract_signature(row, outcome)

    def possible(self, row: Row, outcome: Outcome) -> z3.BoolRef:
        """Quantifier-free: some successor values exist for ``outcome`` from ``self.cur``."""
        key = self.signature(row, outcome)
        got = self._possible.get(key)
        if got is not None:
            return got
        guard = self.guard(row, outcome, self.cur)
        expr, free = self._changeable(row, outcome)
        if expr is None or z3.is_false(guard):
            result = guard
        else:
            fresh = [z3.Const(f"{n}!e", self.sort(i)) if n in free else self.cur[i]
                     for i, n in enumerate(self.names)]
            body = self.conj([self.bound(i, fresh[i]) for i, n in enumerate(self.names)
                              if n in free] + [self.holds(expr, fresh, self.cur)])
            if free:
                bound_vars = [fresh[i] for i, n in enumerate(self.names) if n in free]
                goal = z3.Then(z3.Tactic("qe", self.ctx), z3.Tactic("simplify", self.ctx))(
                    z3.Exists(bound_vars, body))
                body = goal.as_expr()
            result = z3.simplify(z3.And(guard, body))
        self._possible[key] = result
        return result

    def successor(self, row: Row, outcome: Outcome) -> int | None:
        if outcome is Outcome.OK:
            return row.ok
        if outcome is Outcome.GIVEUP:
            return self.mission.giveup.id
        return row.fail

    def substitute(self, term: z3.ExprRef, pairs: Mapping[int, z3.ExprRef]) -> z3.ExprRef:
        """``term`` with ``self.cur[i]`` replaced by ``pairs[i]``."""
        subs = [(self.cur[i], t) for i, t in pairs.items()]
        return z3.substitute(term, *subs) if subs else term
