"""A mission as guarded commands over current-state variables: the common core of the exports.

Promela and the PRISM language both describe a system as guarded commands ``guard -> update``
over the *current* state, while a mission's ``post`` relates old and new values. This module
does that translation once, straight from the mission file's contracts (it does not walk
``spec/semantics.py``, so the exported models are an independent reading of
``docs/spec-format.md`` that the cross-checks can hold against the reference semantics):

* an outcome's new values are enumerated over the domains of the variables its contract may
  change (``mentioned(post)`` on Success, the knowledge part of ``mentioned(on_fail)`` on a
  Fail); each candidate vector becomes a :class:`Branch` whose guard is the contract with the
  new values substituted and ``old(x)`` read as the current ``x``, constant-folded;
* budgets become counters ``budget:<row>`` (a :class:`Var` name no mission can declare);
  a budgeted Fail splits into a ``retry`` move (``counter < N``, counter incremented) and an
  ``exhausted`` move (``counter >= N``);
* :meth:`GuardedMission.stuck` is the stuck condition of a row (pre false, no outcome
  possible, or a possible outcome without a successor) as a formula over the current state.

With ``local_budgets=True`` every move that leaves its row's strongly connected component of
the row graph also resets that component's counters to 0. A run never returns to a component
it left, and components it has yet to enter have spent nothing, so this keeps only the
counters that can still matter: the reachable (row, values) behaviour is unchanged (an exact
reduction, also used by the z3 engine), while the state space stops multiplying over budgets
that are over and done with.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from spec.errors import SpecError
from spec.expr import (
    BOOL,
    INT,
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
    mentioned,
)
from spec.model import Contract, Mission, Outcome, Row, RowKind

__all__ = [
    "FALSE",
    "MAX_BRANCHES",
    "TRUE",
    "Branch",
    "ExportLimit",
    "GuardedMission",
    "Move",
    "conj",
    "counter_name",
    "disj",
    "negate",
    "row_components",
    "simplify",
]

TRUE: Expr = Const(True, BOOL)
FALSE: Expr = Const(False, BOOL)

#: The largest number of candidate vectors one contract may make an export enumerate.
MAX_BRANCHES = 4096


class ExportLimit(SpecError, ValueError):
    """A contract leaves more than :data:`MAX_BRANCHES` new-value vectors to write out.

    Located at the contract (``file:line:col: rows[1].post: ...``; exit 2 on the command
    line): Promela and PRISM have no existential over new values, so an export must list
    them, and a list that long is not a model any tool would finish on."""


def counter_name(row_id: int) -> str:
    """The pseudo-variable of row ``row_id``'s spent budget (not a valid mission name)."""
    return f"budget:{row_id}"


def conj(parts: Sequence[Expr]) -> Expr:
    return simplify(BoolOp("and", tuple(parts))) if len(parts) != 1 else simplify(parts[0])


def disj(parts: Sequence[Expr]) -> Expr:
    return simplify(BoolOp("or", tuple(parts))) if len(parts) != 1 else simplify(parts[0])


def negate(expr: Expr) -> Expr:
    return simplify(Not(expr))


def _is(expr: Expr, value: bool) -> bool:
    return isinstance(expr, Const) and expr.value is value


def simplify(expr: Expr) -> Expr:
    """Constant folding and flattening (no other rewriting: the result reads like the input)."""
    if isinstance(expr, (Const, Var)):
        return expr
    if isinstance(expr, Not):
        arg = simplify(expr.arg)
        if isinstance(arg, Const):
            return Const(not arg.value, BOOL)
        if isinstance(arg, Not):
            return arg.arg
        return Not(arg)
    if isinstance(expr, BoolOp):
        args = [simplify(a) for a in expr.args]
        if expr.op == "implies":
            left, right = args
            if _is(left, False) or _is(right, True):
                return TRUE
            if _is(left, True):
                return right
            if _is(right, False):
                return negate(left)
            return BoolOp("implies", (left, right))
        unit, zero = (True, False) if expr.op == "and" else (False, True)
        flat: list[Expr] = []
        for a in args:
            if _is(a, zero):
                return Const(zero, BOOL)
            if _is(a, unit):
                continue
            if isinstance(a, BoolOp) and a.op == expr.op:
                flat.extend(a.args)
            elif a not in flat:
                flat.append(a)
        if not flat:
            return Const(unit, BOOL)
        return flat[0] if len(flat) == 1 else BoolOp(expr.op, tuple(flat))
    if isinstance(expr, Compare):
        left, right = simplify(expr.left), simplify(expr.right)
        if isinstance(left, Const) and isinstance(right, Const):
            return Const(_compare(expr.op, left.value, right.value), BOOL)
        return Compare(expr.op, left, right)
    if isinstance(expr, Arith):
        left, right = simplify(expr.left), simplify(expr.right)
        if isinstance(left, Const) and isinstance(right, Const):
            li, ri = int(left.value), int(right.value)
            return Const(li + ri if expr.op == "+" else li - ri, INT)
        return Arith(expr.op, left, right)
    arg = simplify(expr.arg)
    if isinstance(arg, Const):
        return Const(-int(arg.value), INT)
    return Neg(arg)


def _compare(op: str, lv: Value, rv: Value) -> bool:
    if op == "==":
        return lv == rv
    if op == "!=":
        return lv != rv
    li, ri = int(lv), int(rv)
    return {"<": li < ri, "<=": li <= ri, ">": li > ri, ">=": li >= ri}[op]


def _const(value: Value, vtype: object) -> Const:
    if isinstance(value, bool):
        return Const(value, BOOL)
    if isinstance(value, str):
        assert isinstance(vtype, EnumType)
        return Const(value, vtype)
    return Const(value, INT)


def _substitute(expr: Expr, new: Mapping[str, Const]) -> Expr:
    """New-state reads of variables in ``new`` become constants; ``old(x)`` becomes ``x``."""
    if isinstance(expr, Var):
        if expr.old:
            return Var(expr.name)
        return new.get(expr.name, expr)
    if isinstance(expr, Const):
        return expr
    if isinstance(expr, Not):
        return Not(_substitute(expr.arg, new))
    if isinstance(expr, Neg):
        return Neg(_substitute(expr.arg, new))
    if isinstance(expr, BoolOp):
        return BoolOp(expr.op, tuple(_substitute(a, new) for a in expr.args))
    if isinstance(expr, Compare):
        return Compare(expr.op, _substitute(expr.left, new), _substitute(expr.right, new))
    return Arith(expr.op, _substitute(expr.left, new), _substitute(expr.right, new))


@dataclass(frozen=True, slots=True)
class Branch:
    """One new-value vector an outcome may produce: possible exactly when ``guard`` holds."""

    guard: Expr
    assign: tuple[tuple[str, Value], ...]


@dataclass(frozen=True, slots=True)
class Move:
    """An outcome of a row together with its successor logic.

    ``kind`` is ok, fail, retry, exhausted or giveup; ``counter`` is ``"lt"``/``"ge"`` on the
    row's budget for retry/exhausted moves; ``target`` is None where the table leaves the edge
    open; ``resets`` lists budgeted rows whose counters the move sets back to 0.
    """

    row: int
    outcome: Outcome
    kind: str
    guard: Expr
    branches: tuple[Branch, ...]
    target: int | None
    counter: str | None = None
    increment: bool = False
    resets: tuple[int, ...] = ()

    def counter_guard(self, retries: int | None) -> Expr:
        if self.counter is None or retries is None:
            return TRUE
        c = Var(counter_name(self.row))
        op = "<" if self.counter == "lt" else ">="
        return Compare(op, c, Const(retries, INT))

    @property
    def possible(self) -> Expr:
        """The outcome can happen (from the contracts alone, counters aside)."""
        return conj([self.guard, disj([b.guard for b in self.branches])])


def row_components(mission: Mission) -> dict[int, int]:
    """Row id -> index of its strongly connected component of the row graph (all edges)."""
    ids = [r.id for r in mission.rows]
    pos = {rid: i for i, rid in enumerate(ids)}
    src: list[int] = []
    dst: list[int] = []
    for r in mission.rows:
        if r.terminal:
            continue
        targets = [r.ok, r.fail, r.exhausted] + ([mission.giveup.id] if r.can_give_up else [])
        for t in targets:
            if t is not None:
                src.append(pos[r.id])
                dst.append(pos[t])
    n = len(ids)
    graph = csr_matrix((np.ones(len(src)), (src, dst)), shape=(n, n))
    _, labels = connected_components(graph, directed=True, connection="strong")
    return {rid: int(labels[pos[rid]]) for rid in ids}


class GuardedMission:
    """The guarded-command reading of one mission (see the module docstring)."""

    def __init__(self, mission: Mission, *, local_budgets: bool = False) -> None:
        self.mission = mission
        self.local_budgets = local_budgets
        self.variables = mission.variables
        self.budgeted = tuple(r for r in mission.rows if r.retries is not None)
        comp = row_components(mission)
        self._scc_budgets: dict[int, tuple[int, ...]] = {}
        for r in mission.rows:
            self._scc_budgets[r.id] = tuple(
                b.id for b in self.budgeted if comp[b.id] == comp[r.id])
        self._comp = comp
        self.moves: dict[int, tuple[Move, ...]] = {
            r.id: self._moves(r) for r in mission.rows if not r.terminal}

    # ------------------------------------------------------------ contracts

    def pre(self, row: Row) -> Expr:
        return simplify(row.pre.expr) if row.pre is not None else TRUE

    def outcome_guard(self, row: Row, outcome: Outcome) -> Expr:
        """``ok_if`` / ``fail_if`` (or its default) / ``giveup`` as a formula, each under the
        row's ``pre``: a state whose precondition is false has no way on (it is stuck)."""
        return conj([self.pre(row), self._own_guard(row, outcome)])

    def _own_guard(self, row: Row, outcome: Outcome) -> Expr:
        if outcome is Outcome.OK:
            return simplify(row.ok_if.expr) if row.ok_if is not None else TRUE
        if outcome is Outcome.FAIL:
            if row.fail_if is not None:
                return simplify(row.fail_if.expr)
            if row.kind is RowKind.ACTION:
                return TRUE
            return negate(row.ok_if.expr) if row.ok_if is not None else FALSE
        return TRUE if row.can_give_up else FALSE

    def branches(self, contract: Expr | None, changeable: Sequence[str],
                 where: tuple[Contract, str] | None = None) -> tuple[Branch, ...]:
        if contract is None:
            return (Branch(TRUE, ()),)
        order = [v.name for v in self.variables]
        free = [n for n in order if n in mentioned(contract) and n in changeable]
        domains = [self.mission.var(n).domain() for n in free]
        count = 1
        for d in domains:
            count *= len(d)
        if count > MAX_BRANCHES and where is not None:
            raise ExportLimit(where[0].loc, where[1],
                              f"leaves {count} candidate new-value vectors, more than the "
                              f"{MAX_BRANCHES} an export writes out (docs/exports.md)")
        if count > MAX_BRANCHES:
            raise ValueError(f"a contract leaves {count} candidate vectors to enumerate "
                             f"(export limit {MAX_BRANCHES})")
        out = []
        for combo in itertools.product(*domains):
            new = {n: _const(v, self.mission.var(n).type) for n, v in zip(free, combo)}
            guard = simplify(_substitute(contract, new))
            if not _is(guard, False):
                out.append(Branch(guard, tuple(zip(free, combo))))
        return tuple(out)

    def _resets(self, row: Row, target: int | None) -> tuple[int, ...]:
        if not self.local_budgets or target is None or self._comp[target] == self._comp[row.id]:
            return ()
        return self._scc_budgets[row.id]

    def _moves(self, row: Row) -> tuple[Move, ...]:
        names = [v.name for v in self.variables]
        knowledge = [v.name for v in self.variables if not v.physical]
        moves: list[Move] = []
        ok_guard = self.outcome_guard(row, Outcome.OK)
        if not _is(ok_guard, False):
            br = self.branches(row.post.expr if row.post else None, names,
                               (row.post, f"rows[{row.id}].post") if row.post else None)
            moves.append(Move(row.id, Outcome.OK, "ok", ok_guard, br, row.ok,
                              resets=self._resets(row, row.ok)))
        fail_guard = self.outcome_guard(row, Outcome.FAIL)
        if not _is(fail_guard, False):
            br = self.branches(row.on_fail.expr if row.on_fail else None, knowledge,
                               (row.on_fail, f"rows[{row.id}].on_fail") if row.on_fail
                               else None)
            if row.retries is None:
                moves.append(Move(row.id, Outcome.FAIL, "fail", fail_guard, br, row.fail,
                                  resets=self._resets(row, row.fail)))
            else:
                moves.append(Move(row.id, Outcome.FAIL, "retry", fail_guard, br, row.fail,
                                  "lt", True, self._resets(row, row.fail)))
                moves.append(Move(row.id, Outcome.FAIL, "exhausted", fail_guard, br,
                                  row.exhausted, "ge", False,
                                  self._resets(row, row.exhausted)))
        if row.can_give_up:
            g = self.mission.giveup.id
            moves.append(Move(row.id, Outcome.GIVEUP, "giveup", self.pre(row),
                              (Branch(TRUE, ()),), g,
                              resets=self._resets(row, g)))
        return tuple(moves)

    # ------------------------------------------------------------ derived formulas

    def possible(self, row: Row, outcome: Outcome) -> Expr:
        """Whether ``outcome`` can happen at ``row`` in the current state."""
        moves = [m for m in self.moves[row.id] if m.outcome is outcome]
        return moves[0].possible if moves else FALSE

    def stuck(self, row: Row) -> Expr:
        """The stuck condition of a non-terminal row over the current state and counters."""
        if row.terminal:
            return FALSE
        parts: list[Expr] = [negate(self.pre(row))]
        parts.append(negate(disj([m.possible for m in self.moves[row.id]])))
        for m in self.moves[row.id]:
            if m.target is None:
                parts.append(conj([m.possible, m.counter_guard(row.retries)]))
        return disj(parts)

    def retries(self, row_id: int) -> int | None:
        return self.mission.row(row_id).retries

    def enum_index(self, value: str, vtype: EnumType) -> int:
        return vtype.values.index(value)
