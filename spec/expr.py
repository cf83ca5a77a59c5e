"""The contract expression language: a tokenizer, a parser into our own AST, a type checker.

User text is never handed to Python's ``eval`` or parser. The grammar, loosest first::

    expr     := or_expr ('implies' expr)?
    or_expr  := and_expr ('or' and_expr)*
    and_expr := not_expr ('and' not_expr)*
    not_expr := 'not' not_expr | compare
    compare  := sum (('==' | '!=' | '<' | '<=' | '>' | '>=') sum)?
    sum      := unary (('+' | '-') unary)*
    unary    := '-' unary | atom
    atom     := INT | 'true' | 'false' | NAME | 'old' '(' NAME ')' | '(' expr ')'

A bare NAME is a variable if the mission declares one; otherwise it must be a value of the enum
it is compared with (``at == shelf``). Typed expressions are frozen dataclasses; evaluation is a
plain recursive walk (:func:`evaluate`), and ``proofs/`` translates the same tree to z3.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Union

from spec.errors import Location, SpecError

__all__ = [
    "BOOL",
    "INT",
    "Arith",
    "BoolOp",
    "BoolType",
    "Compare",
    "Const",
    "EnumType",
    "Expr",
    "IntType",
    "Neg",
    "Not",
    "Type",
    "Value",
    "Var",
    "evaluate",
    "mentioned",
    "parse_expr",
    "render",
    "uses_old",
]

MAX_EXPR_LENGTH = 4000
MAX_EXPR_DEPTH = 60

Value = Union[bool, int, str]


@dataclass(frozen=True, slots=True)
class BoolType:
    def __str__(self) -> str:
        return "bool"


@dataclass(frozen=True, slots=True)
class _Int:
    def __str__(self) -> str:
        return "int"


@dataclass(frozen=True, slots=True)
class IntType:
    """A bounded integer type ``lo..hi`` (inclusive)."""

    lo: int
    hi: int

    def __str__(self) -> str:
        return f"int[{self.lo}..{self.hi}]"


@dataclass(frozen=True, slots=True)
class EnumType:
    """An enumeration; two enum variables are comparable when they share the same values."""

    values: tuple[str, ...]

    def __str__(self) -> str:
        return "enum{" + ", ".join(self.values) + "}"


BOOL = BoolType()
INT = _Int()
Type = Union[BoolType, _Int, EnumType]


# ---------------------------------------------------------------- typed AST


@dataclass(frozen=True, slots=True)
class Const:
    value: Value
    type: Type


@dataclass(frozen=True, slots=True)
class Var:
    name: str
    old: bool = False


@dataclass(frozen=True, slots=True)
class Not:
    arg: Expr


@dataclass(frozen=True, slots=True)
class BoolOp:
    op: str  # 'and' | 'or' | 'implies'
    args: tuple[Expr, ...]


@dataclass(frozen=True, slots=True)
class Compare:
    op: str  # == != < <= > >=
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class Arith:
    op: str  # + -
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class Neg:
    arg: Expr


Expr = Union[Const, Var, Not, BoolOp, Compare, Arith, Neg]

# ---------------------------------------------------------------- tokens

_TOKEN = re.compile(
    r"\s*(?:(?P<int>[0-9]+)|(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>==|!=|<=|>=|<|>|\+|-|\(|\)))"
)
_KEYWORDS = {"and", "or", "not", "implies", "true", "false", "old"}


@dataclass(frozen=True, slots=True)
class _Tok:
    kind: str  # int | name | op | kw | end
    text: str
    pos: int


def _tokenize(text: str, loc: Location, field: str) -> list[_Tok]:
    toks: list[_Tok] = []
    i = 0
    while True:
        while i < len(text) and text[i].isspace():
            i += 1
        if i >= len(text):
            break
        m = _TOKEN.match(text, i)
        if m is None or m.end() == i:
            raise SpecError(loc.shifted(i), field, f"unexpected character {text[i]!r}")
        kind = m.lastgroup or "op"
        word = m.group(kind)
        start = m.start(kind)
        if kind == "name" and word in _KEYWORDS:
            kind = "kw"
        toks.append(_Tok(kind, word, start))
        i = m.end()
    toks.append(_Tok("end", "", len(text)))
    return toks


# ---------------------------------------------------------------- raw parse tree


@dataclass(frozen=True, slots=True)
class _Raw:
    kind: str  # int bool name old not and or implies cmp arith neg
    pos: int
    text: str = ""
    kids: tuple[_Raw, ...] = ()


class _Parser:
    def __init__(self, text: str, loc: Location, field: str) -> None:
        self.loc, self.field = loc, field
        self.toks = _tokenize(text, loc, field)
        self.i = 0
        self.depth = 0

    def error(self, pos: int, message: str) -> SpecError:
        return SpecError(self.loc.shifted(pos), self.field, message)

    def peek(self) -> _Tok:
        return self.toks[self.i]

    def take(self) -> _Tok:
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def accept(self, text: str) -> _Tok | None:
        tok = self.peek()
        if tok.kind in ("op", "kw") and tok.text == text:
            self.i += 1
            return tok
        return None

    def expect(self, text: str) -> _Tok:
        tok = self.accept(text)
        if tok is None:
            got = self.peek()
            raise self.error(got.pos, f"expected '{text}', found {_describe(got)}")
        return tok

    def parse(self) -> _Raw:
        node = self.expr()
        tok = self.peek()
        if tok.kind != "end":
            raise self.error(tok.pos, f"unexpected {_describe(tok)}")
        return node

    def nest(self) -> None:
        self.depth += 1
        if self.depth > MAX_EXPR_DEPTH:
            raise self.error(self.peek().pos, f"expression nested deeper than {MAX_EXPR_DEPTH}")

    def expr(self) -> _Raw:
        self.nest()
        left = self.or_expr()
        tok = self.accept("implies")
        if tok is not None:
            left = _Raw("implies", tok.pos, kids=(left, self.expr()))
        self.depth -= 1
        return left

    def or_expr(self) -> _Raw:
        kids = [self.and_expr()]
        pos = kids[0].pos
        while self.accept("or"):
            kids.append(self.and_expr())
        return kids[0] if len(kids) == 1 else _Raw("or", pos, kids=tuple(kids))

    def and_expr(self) -> _Raw:
        kids = [self.not_expr()]
        pos = kids[0].pos
        while self.accept("and"):
            kids.append(self.not_expr())
        return kids[0] if len(kids) == 1 else _Raw("and", pos, kids=tuple(kids))

    def not_expr(self) -> _Raw:
        tok = self.accept("not")
        if tok is not None:
            self.nest()
            node = _Raw("not", tok.pos, kids=(self.not_expr(),))
            self.depth -= 1
            return node
        return self.compare()

    def compare(self) -> _Raw:
        left = self.sum()
        tok = self.peek()
        if tok.kind == "op" and tok.text in ("==", "!=", "<", "<=", ">", ">="):
            self.take()
            right = self.sum()
            nxt = self.peek()
            if nxt.kind == "op" and nxt.text in ("==", "!=", "<", "<=", ">", ">="):
                raise self.error(nxt.pos, "chained comparisons are not allowed; use 'and'")
            return _Raw("cmp", tok.pos, tok.text, (left, right))
        return left

    def sum(self) -> _Raw:
        left = self.unary()
        terms = 1  # a chain of n terms is a tree n deep: it counts against the depth cap
        while True:
            tok = self.peek()
            if tok.kind == "op" and tok.text in ("+", "-"):
                terms += 1
                if self.depth + terms > MAX_EXPR_DEPTH:
                    raise self.error(tok.pos, f"a sum of more terms than the expression "
                                     f"depth limit ({MAX_EXPR_DEPTH}) allows")
                self.take()
                left = _Raw("arith", tok.pos, tok.text, (left, self.unary()))
            else:
                return left

    def unary(self) -> _Raw:
        tok = self.accept("-")
        if tok is not None:
            self.nest()
            node = _Raw("neg", tok.pos, kids=(self.unary(),))
            self.depth -= 1
            return node
        return self.atom()

    def atom(self) -> _Raw:
        tok = self.take()
        if tok.kind == "int":
            if len(tok.text) > 12:
                raise self.error(tok.pos, "integer literal too large")
            return _Raw("int", tok.pos, tok.text)
        if tok.kind == "kw" and tok.text in ("true", "false"):
            return _Raw("bool", tok.pos, tok.text)
        if tok.kind == "name":
            return _Raw("name", tok.pos, tok.text)
        if tok.kind == "kw" and tok.text == "old":
            self.expect("(")
            name = self.take()
            if name.kind != "name":
                raise self.error(name.pos, f"old(...) takes a variable name, found {_describe(name)}")
            self.expect(")")
            return _Raw("old", tok.pos, name.text)
        if tok.kind == "op" and tok.text == "(":
            inner = self.expr()
            self.expect(")")
            return inner
        raise self.error(tok.pos, f"expected a value, found {_describe(tok)}")


def _describe(tok: _Tok) -> str:
    return "end of expression" if tok.kind == "end" else f"'{tok.text}'"


# ---------------------------------------------------------------- type checking


class _Checker:
    def __init__(
        self, variables: Mapping[str, Type], loc: Location, field: str, allow_old: bool
    ) -> None:
        self.vars, self.loc, self.field, self.allow_old = variables, loc, field, allow_old

    def error(self, pos: int, message: str) -> SpecError:
        return SpecError(self.loc.shifted(pos), self.field, message)

    def check(self, raw: _Raw, hint: Type | None = None) -> tuple[Expr, Type]:
        k = raw.kind
        if k == "int":
            return Const(int(raw.text), INT), INT
        if k == "bool":
            return Const(raw.text == "true", BOOL), BOOL
        if k == "name":
            if raw.text in self.vars:
                return Var(raw.text), _widen(self.vars[raw.text])
            if isinstance(hint, EnumType) and raw.text in hint.values:
                return Const(raw.text, hint), hint
            if isinstance(hint, EnumType):
                raise self.error(
                    raw.pos, f"'{raw.text}' is not a value of {hint} nor a variable"
                )
            raise self.error(raw.pos, f"unknown variable '{raw.text}'")
        if k == "old":
            if not self.allow_old:
                raise self.error(raw.pos, "old(...) is only allowed in post and on_fail")
            if raw.text not in self.vars:
                raise self.error(raw.pos + 4, f"unknown variable '{raw.text}'")
            return Var(raw.text, old=True), _widen(self.vars[raw.text])
        if k == "not":
            arg = self.expect(raw.kids[0], BOOL)
            return Not(arg), BOOL
        if k in ("and", "or", "implies"):
            args = tuple(self.expect(kid, BOOL) for kid in raw.kids)
            return BoolOp(k, args), BOOL
        if k == "neg":
            arg = self.expect(raw.kids[0], INT)
            return Neg(arg), INT
        if k == "arith":
            left = self.expect(raw.kids[0], INT)
            right = self.expect(raw.kids[1], INT)
            return Arith(raw.text, left, right), INT
        if k == "cmp":
            return self.compare(raw), BOOL
        raise AssertionError(k)  # pragma: no cover

    def compare(self, raw: _Raw) -> Expr:
        lraw, rraw = raw.kids
        # Resolve the side that is not a bare enum literal first, so the literal gets its type.
        if lraw.kind == "name" and lraw.text not in self.vars:
            right, rtype = self.check(rraw)
            left, ltype = self.check(lraw, rtype)
        else:
            left, ltype = self.check(lraw)
            right, rtype = self.check(rraw, ltype)
        if ltype != rtype:
            raise self.error(raw.pos, f"cannot compare {ltype} with {rtype}")
        if raw.text in ("<", "<=", ">", ">=") and ltype != INT:
            raise self.error(raw.pos, f"'{raw.text}' needs integers, not {ltype}")
        return Compare(raw.text, left, right)

    def expect(self, raw: _Raw, want: Type) -> Expr:
        expr, got = self.check(raw, want)
        if got != want:
            raise self.error(raw.pos, f"expected {want}, found {got}")
        return expr


def _widen(t: Type | IntType) -> Type:
    return INT if isinstance(t, IntType) else t


def parse_expr(
    text: str,
    variables: Mapping[str, Type | IntType],
    loc: Location,
    field: str,
    *,
    want: Type = BOOL,
    allow_old: bool = False,
) -> Expr:
    """Parse and type-check ``text``; errors are :class:`SpecError` located inside the text.

    >>> from spec.errors import Location
    >>> parse_expr("not holding", {"holding": BOOL}, Location("m.yaml", 3, 10), "rows[1].pre")
    Not(arg=Var(name='holding', old=False))
    """
    if len(text) > MAX_EXPR_LENGTH:
        raise SpecError(loc, field, f"expression longer than {MAX_EXPR_LENGTH} characters")
    if not text.strip():
        raise SpecError(loc, field, "empty expression")
    raw = _Parser(text, loc, field).parse()
    checker = _Checker({k: _widen(v) for k, v in variables.items()}, loc, field, allow_old)
    return checker.expect(raw, want)


# ---------------------------------------------------------------- walking


def evaluate(expr: Expr, cur: Mapping[str, Value], old: Mapping[str, Value] | None = None) -> Value:
    """Value of ``expr`` with variables from ``cur`` and ``old(x)`` from ``old``."""
    if isinstance(expr, Const):
        return expr.value
    if isinstance(expr, Var):
        if expr.old:
            if old is None:
                raise ValueError(f"old({expr.name}) evaluated without an old state")
            return old[expr.name]
        return cur[expr.name]
    if isinstance(expr, Not):
        return not evaluate(expr.arg, cur, old)
    if isinstance(expr, BoolOp):
        if expr.op == "and":
            return all(evaluate(a, cur, old) for a in expr.args)
        if expr.op == "or":
            return any(evaluate(a, cur, old) for a in expr.args)
        return (not evaluate(expr.args[0], cur, old)) or bool(evaluate(expr.args[1], cur, old))
    if isinstance(expr, Compare):
        lv, rv = evaluate(expr.left, cur, old), evaluate(expr.right, cur, old)
        op = expr.op
        if op == "==":
            return lv == rv
        if op == "!=":
            return lv != rv
        li, ri = int(lv), int(rv)
        if op == "<":
            return li < ri
        if op == "<=":
            return li <= ri
        if op == ">":
            return li > ri
        return li >= ri
    if isinstance(expr, Arith):
        li, ri = int(evaluate(expr.left, cur, old)), int(evaluate(expr.right, cur, old))
        return li + ri if expr.op == "+" else li - ri
    if isinstance(expr, Neg):
        return -int(evaluate(expr.arg, cur, old))
    raise TypeError(f"not an expression: {expr!r}")


def _children(expr: Expr) -> tuple[Expr, ...]:
    if isinstance(expr, (Not, Neg)):
        return (expr.arg,)
    if isinstance(expr, BoolOp):
        return expr.args
    if isinstance(expr, (Compare, Arith)):
        return (expr.left, expr.right)
    return ()


def mentioned(expr: Expr) -> frozenset[str]:
    """Variables the expression constrains in the *new* state (not under ``old``).

    These are the variables a ``post`` may change; all others keep their values (frame rule).
    """
    if isinstance(expr, Var):
        return frozenset() if expr.old else frozenset({expr.name})
    out: frozenset[str] = frozenset()
    for kid in _children(expr):
        out |= mentioned(kid)
    return out


def uses_old(expr: Expr) -> frozenset[str]:
    """Variables read through ``old(...)``."""
    if isinstance(expr, Var):
        return frozenset({expr.name}) if expr.old else frozenset()
    out: frozenset[str] = frozenset()
    for kid in _children(expr):
        out |= uses_old(kid)
    return out


_PREC = {"implies": 1, "or": 2, "and": 3, "not": 4, "cmp": 5, "arith": 6, "neg": 7, "atom": 8}


def render(expr: Expr) -> str:
    """Readable text for an expression (for reports and exports); re-parses to the same tree."""
    return _render(expr, 0)


def _render(expr: Expr, outer: int) -> str:
    if isinstance(expr, Const):
        text = str(expr.value).lower() if isinstance(expr.value, bool) else str(expr.value)
        prec = _PREC["atom"]
    elif isinstance(expr, Var):
        text = f"old({expr.name})" if expr.old else expr.name
        prec = _PREC["atom"]
    elif isinstance(expr, Not):
        prec = _PREC["not"]
        text = "not " + _render(expr.arg, prec)
    elif isinstance(expr, BoolOp):
        prec = _PREC[expr.op]
        text = f" {expr.op} ".join(_render(a, prec + 1) for a in expr.args)
    elif isinstance(expr, Compare):
        prec = _PREC["cmp"]
        text = f"{_render(expr.left, prec + 1)} {expr.op} {_render(expr.right, prec + 1)}"
    elif isinstance(expr, Arith):
        prec = _PREC["arith"]
        text = f"{_render(expr.left, prec)} {expr.op} {_render(expr.right, prec + 1)}"
    else:
        prec = _PREC["neg"]
        text = "-" + _render(expr.arg, prec)
    return f"({text})" if prec < outer else text
