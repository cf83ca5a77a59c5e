"""Linear temporal logic over a mission's runs: the formula tree, its text, its normal form.

A formula is built from *atoms* (state expressions of :mod:`spec.expr`, over the mission's
variables and the run atoms of :mod:`spec.properties`), the boolean connectives and the temporal
operators, written with these names::

    next f          f holds in the next state                      (X f)
    eventually f    f holds now or in some later state              (F f)
    always f        f holds now and in every later state            (G f)
    f until g       g holds some time, f holds in every state before (f U g)
    f release g     g holds until and including the state where f holds, or forever (f R g)
    f unless g      weak until: f until g, or f forever             (f W g)
    within N steps f   f holds in one of the next N+1 states, this one included

Runs are infinite: a run that ends (GOAL, GIVEUP, or a stuck state) repeats its last state
forever, so ``eventually p`` is false on a run that stops before ``p`` is true.

Everything here is pure data; :func:`nnf` lowers a formula to negation normal form over
``until``/``release``/``next`` for the automaton construction in ``proofs/``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Union

from spec.expr import Expr, render

__all__ = [
    "MAX_WITHIN",
    "Always",
    "And",
    "Atom",
    "Bool",
    "Eventually",
    "Formula",
    "Next",
    "Not",
    "Or",
    "Release",
    "Unless",
    "Until",
    "Within",
    "atoms",
    "is_safety",
    "nnf",
    "render_ltl",
    "render_spin",
]

#: The largest N of ``within N steps`` (the automaton grows linearly with it).
MAX_WITHIN = 200


@dataclass(frozen=True, slots=True)
class Bool:
    value: bool


@dataclass(frozen=True, slots=True)
class Atom:
    """A state expression; ``text`` is how it reads in reports (the rendered expression)."""

    expr: Expr

    @property
    def text(self) -> str:
        return render(self.expr)


@dataclass(frozen=True, slots=True)
class Not:
    arg: Formula


@dataclass(frozen=True, slots=True)
class And:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Or:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Next:
    arg: Formula


@dataclass(frozen=True, slots=True)
class Eventually:
    arg: Formula


@dataclass(frozen=True, slots=True)
class Always:
    arg: Formula


@dataclass(frozen=True, slots=True)
class Within:
    steps: int
    arg: Formula


@dataclass(frozen=True, slots=True)
class Until:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Release:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Unless:
    left: Formula
    right: Formula


Formula = Union[Bool, Atom, Not, And, Or, Next, Eventually, Always, Within, Until, Release, Unless]

_BINARY = {Until: "until", Release: "release", Unless: "unless"}


def implies(a: Formula, b: Formula) -> Formula:
    """``a implies b`` as ``not a or b`` (the tree keeps only and/or/not)."""
    return Or(Not(a), b)


# ---------------------------------------------------------------- text

_PREC = {"or": 1, "and": 2, "temporal": 3, "unary": 4, "atom": 5}


def render_ltl(f: Formula) -> str:
    """The formula in aprim's own syntax (it re-parses to the same tree)."""
    return _render(f, 0, _plain_atom, _WORDS)


def render_spin(f: Formula, atom: Callable[[Atom], str]) -> str:
    """The formula in SPIN's ``ltl`` syntax; ``atom`` renders one atom as a Promela condition."""
    return _render(f, 0, atom, _SPIN)


def _plain_atom(a: Atom) -> str:
    return _SPENT.sub(r"spent(\1)", a.text)


_SPENT = re.compile(r"\bspent__(\d+)\b")


_WORDS = {"and": "and", "or": "or", "not": "not ", "next": "next ", "eventually": "eventually ",
          "always": "always ", "until": "until", "release": "release", "unless": "unless",
          "true": "true", "false": "false"}
_SPIN = {"and": "&&", "or": "||", "not": "! ", "next": "X ", "eventually": "<> ", "always": "[] ",
         "until": "U", "release": "V", "unless": "W", "true": "true", "false": "false"}


def _render(f: Formula, outer: int, atom: Callable[[Atom], str], w: dict[str, str]) -> str:
    if isinstance(f, Bool):
        text, prec = w["true"] if f.value else w["false"], _PREC["atom"]
    elif isinstance(f, Atom):
        text, prec = atom(f), _PREC["atom"]
        if w is not _WORDS or " " in text:
            text = f"({text})"
    elif isinstance(f, Not):
        text, prec = w["not"] + _render(f.arg, _PREC["unary"], atom, w), _PREC["unary"]
    elif isinstance(f, (And, Or)):
        op = "and" if isinstance(f, And) else "or"
        prec = _PREC[op]
        text = (f"{_render(f.left, prec, atom, w)} {w[op]} "
                f"{_render(f.right, prec + 1, atom, w)}")
    elif isinstance(f, (Next, Eventually, Always)):
        name = {Next: "next", Eventually: "eventually", Always: "always"}[type(f)]
        text, prec = w[name] + _render(f.arg, _PREC["unary"], atom, w), _PREC["unary"]
    elif isinstance(f, Within):
        prec = _PREC["unary"]
        if w is _WORDS:
            text = f"within {f.steps} steps " + _render(f.arg, prec, atom, w)
        else:
            text = _render(_expand_within(f.steps, f.arg), outer, atom, w)
            return text
    else:
        prec = _PREC["temporal"]
        # SPIN groups U/V/W differently from us: parenthesise both sides there
        inner = prec if w is _WORDS else _PREC["atom"] + 1
        text = (f"{_render(f.left, max(prec + 1, inner), atom, w)} {w[_BINARY[type(f)]]} "
                f"{_render(f.right, inner, atom, w)}")
    return f"({text})" if prec < outer else text


def _expand_within(steps: int, arg: Formula) -> Formula:
    out: Formula = arg
    for _ in range(steps):
        out = Or(arg, Next(out))
    return out


# ---------------------------------------------------------------- structure


def atoms(f: Formula) -> tuple[Atom, ...]:
    """The distinct atoms of ``f`` in first-seen order."""
    seen: dict[Atom, None] = {}

    def walk(g: Formula) -> None:
        if isinstance(g, Atom):
            seen.setdefault(g, None)
        elif isinstance(g, (Not, Next, Eventually, Always, Within)):
            walk(g.arg)
        elif isinstance(g, (And, Or, Until, Release, Unless)):
            walk(g.left)
            walk(g.right)

    walk(f)
    return tuple(seen)


def nnf(f: Formula, negate: bool = False) -> Formula:
    """Negation normal form over Bool, Atom, Not(Atom), And, Or, Next, Until, Release.

    ``eventually f`` = ``true until f``, ``always f`` = ``false release f``,
    ``f unless g`` = ``g release (f or g)``, ``within N steps f`` = ``f or next(...)``.
    """
    if isinstance(f, Bool):
        return Bool(f.value != negate)
    if isinstance(f, Atom):
        return Not(f) if negate else f
    if isinstance(f, Not):
        return nnf(f.arg, not negate)
    if isinstance(f, And):
        a, b = nnf(f.left, negate), nnf(f.right, negate)
        return Or(a, b) if negate else And(a, b)
    if isinstance(f, Or):
        a, b = nnf(f.left, negate), nnf(f.right, negate)
        return And(a, b) if negate else Or(a, b)
    if isinstance(f, Next):
        return Next(nnf(f.arg, negate))
    if isinstance(f, Eventually):
        return nnf(Until(Bool(True), f.arg), negate)
    if isinstance(f, Always):
        return nnf(Release(Bool(False), f.arg), negate)
    if isinstance(f, Within):
        return nnf(_expand_within(f.steps, f.arg), negate)
    if isinstance(f, Unless):
        return nnf(Release(f.right, Or(f.left, f.right)), negate)
    if isinstance(f, Until):
        a, b = nnf(f.left, negate), nnf(f.right, negate)
        return Release(a, b) if negate else Until(a, b)
    a, b = nnf(f.left, negate), nnf(f.right, negate)
    return Until(a, b) if negate else Release(a, b)


def is_safety(f: Formula) -> bool:
    """Syntactically safe: its normal form has no ``until`` (so a violation has a finite bad
    prefix, and the run-time monitor can see it)."""

    def walk(g: Formula) -> bool:
        if isinstance(g, Until):
            return False
        if isinstance(g, (Not, Next)):
            return walk(g.arg)
        if isinstance(g, (And, Or, Release)):
            return walk(g.left) and walk(g.right)
        return True

    return walk(nnf(f))
