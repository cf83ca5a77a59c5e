"""The property language: temporal formulas and specification patterns over a mission's runs.

Own tokenizer and parser (no eval). The grammar, loosest first::

    formula  := or ('implies' formula)?
    or       := and ('or' and)*
    and      := binary ('and' binary)*
    binary   := unary (('until' | 'release' | 'unless') binary)?
    unary    := 'not' unary | 'next' unary | 'eventually' unary | 'always' unary
              | 'within' INT 'steps' unary | pattern | primary
    pattern  := PATTERN '(' formula (',' formula)? ')' scope? ('within' INT 'steps')?
    scope    := 'globally' | 'before' '(' formula ')' | 'after' '(' formula ')'
              | 'between' '(' formula ',' formula ')' | 'after_until' '(' formula ',' formula ')'
    primary  := '(' formula ')' | 'true' | 'false' | atom
    atom     := sum (CMP sum)?          (a state expression of spec/expr.py)

PATTERN is one of Dwyer, Avrunin and Corbett's: ``absence(P)``, ``universality(P)``,
``existence(P)``, ``response(P, S)`` (S responds to P) and ``precedence(S, P)`` (S precedes P);
each expands to the LTL of the pattern catalogue for its scope (:mod:`spec.patterns`).

Atoms read the mission's variables and the *run atoms*: ``row`` (the current row id),
``primitive`` and ``param`` (the current row's; ``none`` when a row has no param), ``outcome``
(how the step into this state ended: ``none`` at the start, ``ok``, ``fail``, ``giveup``) and
``spent(N)`` (retries used so far on budgeted row N). A mission variable of the same name wins.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

from spec import ltl
from spec.errors import Location, SpecError
from spec.expr import EnumType, IntType, Type, parse_expr
from spec.patterns import PATTERNS, SCOPES, expand_pattern

__all__ = [
    "OUTCOME_VALUES",
    "RUN_ATOMS",
    "Property",
    "parse_formula",
    "run_atom_types",
    "spent_name",
]

MAX_FORMULA_LENGTH = 4000
MAX_FORMULA_DEPTH = 60
OUTCOME_VALUES = ("none", "ok", "fail", "giveup")
NO_PARAM = "none"
RUN_ATOMS = ("row", "primitive", "param", "outcome", "spent")

_TOKEN = re.compile(
    r"\s*(?:(?P<int>\d+)|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>==|!=|<=|>=|<|>|\+|-|\(|\)|,))"
)
_TEMPORAL = {"next", "eventually", "always", "until", "release", "unless", "within", "steps"}
_BOOL_WORDS = {"and", "or", "not", "implies", "true", "false"}
_CMP = {"==", "!=", "<", "<=", ">", ">="}


@dataclass(frozen=True, slots=True)
class Property:
    """A named temporal property of a mission file.

    ``formula`` is the expanded LTL (patterns already unfolded); ``text`` what the user wrote.
    With ``fair`` it is judged over fair runs only (a row entered infinitely often whose Success
    is possible succeeds infinitely often); otherwise over all runs.
    """

    name: str
    text: str
    formula: ltl.Formula
    loc: Location
    field: str
    fair: bool = False
    pattern: str | None = None

    @property
    def expanded(self) -> str:
        return ltl.render_ltl(self.formula)


def spent_name(row_id: int) -> str:
    """The name under which ``spent(N)`` reaches the expression checker."""
    return f"spent__{row_id}"


def run_atom_types(row_ids: tuple[int, ...], primitives: tuple[str, ...],
                   params: tuple[str, ...], budgets: Mapping[int, int],
                   taken: frozenset[str]) -> dict[str, Type | IntType]:
    """Types of the run atoms for a mission (names in ``taken`` are its variables and win)."""
    out: dict[str, Type | IntType] = {}
    if "row" not in taken:
        out["row"] = IntType(min(row_ids), max(row_ids))
    if "primitive" not in taken:
        out["primitive"] = EnumType(tuple(sorted(set(primitives))))
    if "param" not in taken:
        out["param"] = EnumType(tuple(sorted(set(params) | {NO_PARAM})))
    if "outcome" not in taken:
        out["outcome"] = EnumType(OUTCOME_VALUES)
    for rid, retries in budgets.items():
        out[spent_name(rid)] = IntType(0, retries)
    return out


@dataclass(frozen=True, slots=True)
class _Tok:
    kind: str  # int | name | op | end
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
        toks.append(_Tok(kind, m.group(kind), m.start(kind)))
        i = m.end()
    toks.append(_Tok("end", "", len(text)))
    return toks


def _describe(tok: _Tok) -> str:
    return "the end of the formula" if tok.kind == "end" else f"'{tok.text}'"


class _Parser:
    def __init__(self, text: str, types: Mapping[str, Type | IntType], loc: Location,
                 field: str, budgets: frozenset[int]) -> None:
        self.text, self.types, self.loc, self.field = text, types, loc, field
        self.budgets = budgets
        self.toks = _tokenize(text, loc, field)
        self.i = 0
        self.depth = 0
        self.patterns: list[str] = []

    def error(self, pos: int, message: str) -> SpecError:
        return SpecError(self.loc.shifted(pos), self.field, message)

    def peek(self, ahead: int = 0) -> _Tok:
        return self.toks[min(self.i + ahead, len(self.toks) - 1)]

    def word(self, text: str, ahead: int = 0) -> bool:
        tok = self.peek(ahead)
        return tok.kind in ("name", "op") and tok.text == text

    def take(self) -> _Tok:
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def expect(self, text: str) -> _Tok:
        if not self.word(text):
            got = self.peek()
            raise self.error(got.pos, f"expected '{text}', found {_describe(got)}")
        return self.take()

    def nest(self) -> None:
        self.depth += 1
        if self.depth > MAX_FORMULA_DEPTH:
            raise self.error(self.peek().pos, f"formula nested deeper than {MAX_FORMULA_DEPTH}")

    def parse(self) -> ltl.Formula:
        f = self.formula()
        tok = self.peek()
        if tok.kind != "end":
            raise self.error(tok.pos, f"unexpected {_describe(tok)}")
        return f

    def formula(self) -> ltl.Formula:
        self.nest()
        left = self.or_()
        if self.word("implies"):
            self.take()
            left = ltl.implies(left, self.formula())
        self.depth -= 1
        return left

    def or_(self) -> ltl.Formula:
        left = self.and_()
        while self.word("or"):
            self.take()
            left = ltl.Or(left, self.and_())
        return left

    def and_(self) -> ltl.Formula:
        left = self.binary()
        while self.word("and"):
            self.take()
            left = ltl.And(left, self.binary())
        return left

    def binary(self) -> ltl.Formula:
        self.nest()
        left = self.unary()
        for word, cls in (("until", ltl.Until), ("release", ltl.Release),
                          ("unless", ltl.Unless)):
            if self.word(word):
                self.take()
                left = cls(left, self.binary())
                break
        self.depth -= 1
        return left

    def steps(self) -> int:
        tok = self.take()
        if tok.kind != "int":
            raise self.error(tok.pos, f"expected a number of steps, found {_describe(tok)}")
        n = int(tok.text)
        if n > ltl.MAX_WITHIN:
            raise self.error(tok.pos, f"within at most {ltl.MAX_WITHIN} steps")
        self.expect("steps")
        return n

    def unary(self) -> ltl.Formula:
        self.nest()
        out: ltl.Formula
        tok = self.peek()
        if self.word("not"):
            self.take()
            out = ltl.Not(self.unary())
        elif self.word("next"):
            self.take()
            out = ltl.Next(self.unary())
        elif self.word("eventually"):
            self.take()
            out = ltl.Eventually(self.unary())
        elif self.word("always"):
            self.take()
            out = ltl.Always(self.unary())
        elif self.word("within"):
            self.take()
            n = self.steps()
            out = ltl.Within(n, self.unary())
        elif tok.kind == "name" and tok.text in PATTERNS and self.word("(", 1):
            out = self.pattern()
        else:
            out = self.primary()
        self.depth -= 1
        return out

    def pattern(self) -> ltl.Formula:
        head = self.take()
        self.expect("(")
        args = [self.formula()]
        while self.word(","):
            self.take()
            args.append(self.formula())
        self.expect(")")
        want = PATTERNS[head.text]
        if len(args) != want:
            raise self.error(head.pos, f"{head.text}(...) takes {want} formula"
                             f"{'s' if want > 1 else ''}, found {len(args)}")
        scope, scope_args = "globally", []
        tok = self.peek()
        if tok.kind == "name" and tok.text in SCOPES:
            self.take()
            scope = tok.text
            if SCOPES[scope]:
                self.expect("(")
                scope_args.append(self.formula())
                while self.word(","):
                    self.take()
                    scope_args.append(self.formula())
                self.expect(")")
                if len(scope_args) != SCOPES[scope]:
                    raise self.error(tok.pos, f"scope {scope}(...) takes {SCOPES[scope]} "
                                     f"formula{'s' if SCOPES[scope] > 1 else ''}, "
                                     f"found {len(scope_args)}")
        bound = None
        if self.word("within"):
            wtok = self.take()
            bound = self.steps()
            if head.text not in ("response", "existence") or scope not in ("globally", "after"):
                raise self.error(wtok.pos, "'within N steps' bounds response and existence, "
                                 "globally or after a scope")
        self.patterns.append(f"{head.text} {scope}")
        return expand_pattern(head.text, tuple(args), scope, tuple(scope_args), bound)

    def primary(self) -> ltl.Formula:
        tok = self.peek()
        if self.word("("):
            self.take()
            f = self.formula()
            self.expect(")")
            return f
        if self.word("true") or self.word("false"):
            self.take()
            return ltl.Bool(tok.text == "true")
        return self.atom()

    def sum_tokens(self) -> list[str]:
        parts: list[str] = []
        while True:
            while self.word("-"):
                parts.append(self.take().text)
            tok = self.peek()
            if tok.kind == "int":
                parts.append(self.take().text)
            elif tok.kind == "name" and self.word("spent") and self.word("(", 1) \
                    and "spent" not in self.types:
                self.take()
                self.take()
                num = self.take()
                if num.kind != "int":
                    raise self.error(num.pos, "spent(...) takes a row id")
                if int(num.text) not in self.budgets:
                    raise self.error(num.pos, f"row {num.text} has no retry budget to spend")
                self.expect(")")
                parts.append(spent_name(int(num.text)))
            elif tok.kind == "name" and tok.text not in _TEMPORAL | _BOOL_WORDS:
                parts.append(self.take().text)
            else:
                raise self.error(tok.pos, f"expected an atom, found {_describe(tok)}")
            if self.word("+") or (self.word("-")):
                parts.append(self.take().text)
                continue
            return parts

    def atom(self) -> ltl.Atom:
        start = self.peek().pos
        parts = self.sum_tokens()
        tok = self.peek()
        if tok.kind == "op" and tok.text in _CMP:
            parts.append(self.take().text)
            parts.extend(self.sum_tokens())
        expr = parse_expr(" ".join(parts), self.types, self.loc.shifted(start), self.field)
        return ltl.Atom(expr)


def parse_formula(text: str, types: Mapping[str, Type | IntType], loc: Location, field: str,
                  budgets: frozenset[int] = frozenset()) -> tuple[ltl.Formula, str | None]:
    """Parse ``text``; returns the expanded formula and the pattern it used (if exactly one).

    Raises:
        SpecError: located inside ``text`` (unknown names, bad syntax, wrong arity).
    """
    if len(text) > MAX_FORMULA_LENGTH:
        raise SpecError(loc, field, f"formula longer than {MAX_FORMULA_LENGTH} characters")
    if not text.strip():
        raise SpecError(loc, field, "empty formula")
    parser = _Parser(text, types, loc, field, budgets)
    f = parser.parse()
    return f, parser.patterns[0] if len(parser.patterns) == 1 else None
