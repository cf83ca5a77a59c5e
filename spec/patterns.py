"""Dwyer, Avrunin and Corbett's specification patterns × scopes, expanded to LTL.

The LTL is that of the pattern catalogue (Dwyer, Avrunin, Corbett, "Patterns in property
specifications for finite-state verification", ICSE 1999; the catalogue's LTL mappings), with
``W`` (weak until) written ``unless``. Arguments: ``absence(P)``, ``universality(P)``,
``existence(P)``, ``response(P, S)`` — S responds to P — and ``precedence(S, P)`` — S precedes P.
Scopes: ``globally``, ``before(R)``, ``after(Q)``, ``between(Q, R)``, ``after_until(Q, R)``.

``within N steps`` bounds the ``eventually`` of response and existence (globally and after Q).

>>> from spec.ltl import Atom, render_ltl
>>> from spec.expr import Var
>>> p, s = Atom(Var("p")), Atom(Var("s"))
>>> render_ltl(expand_pattern("response", (p, s), "globally", (), None))
'always (not p or eventually s)'
"""

from __future__ import annotations

from collections.abc import Callable

from spec.ltl import (
    Always,
    And,
    Bool,
    Eventually,
    Formula,
    Not,
    Or,
    Unless,
    Until,
    Within,
    implies,
)

__all__ = ["PATTERNS", "SCOPES", "expand_pattern"]

#: pattern name -> number of formula arguments
PATTERNS = {"absence": 1, "universality": 1, "existence": 1, "response": 2, "precedence": 2}
#: scope name -> number of formula arguments
SCOPES = {"globally": 0, "before": 1, "after": 1, "between": 2, "after_until": 2}


def _ev(f: Formula, bound: int | None) -> Formula:
    return Eventually(f) if bound is None else Within(bound, f)


def expand_pattern(name: str, args: tuple[Formula, ...], scope: str,
                   scope_args: tuple[Formula, ...], bound: int | None) -> Formula:
    """The LTL of pattern ``name`` in ``scope`` (argument counts already checked)."""
    q = scope_args[0] if scope in ("after", "between", "after_until") else Bool(False)
    r = scope_args[-1] if scope in ("before", "between", "after_until") else Bool(False)
    # "Q and not R and eventually R", the opening of a between scope
    opens = And(And(q, Not(r)), Eventually(r))
    q_not_r = And(q, Not(r))
    table: dict[str, Callable[[], Formula]]
    if name in ("absence", "universality"):
        p = Not(args[0]) if name == "absence" else args[0]
        table = {
            "globally": lambda: Always(p),
            "before": lambda: implies(Eventually(r), Until(p, r)),
            "after": lambda: Always(implies(q, Always(p))),
            "between": lambda: Always(implies(opens, Until(p, r))),
            "after_until": lambda: Always(implies(q_not_r, Unless(p, r))),
        }
        return table[scope]()
    if name == "existence":
        p = args[0]
        table = {
            "globally": lambda: _ev(p, bound),
            "before": lambda: Unless(Not(r), And(p, Not(r))),
            "after": lambda: Or(Always(Not(q)), Eventually(And(q, _ev(p, bound)))),
            "between": lambda: Always(implies(q_not_r, Unless(Not(r), And(p, Not(r))))),
            "after_until": lambda: Always(implies(q_not_r, Until(Not(r), And(p, Not(r))))),
        }
        return table[scope]()
    if name == "precedence":
        s, p = args
        table = {
            "globally": lambda: Unless(Not(p), s),
            "before": lambda: implies(Eventually(r), Until(Not(p), Or(s, r))),
            "after": lambda: Or(Always(Not(q)), Eventually(And(q, Unless(Not(p), s)))),
            "between": lambda: Always(implies(opens, Until(Not(p), Or(s, r)))),
            "after_until": lambda: Always(implies(q_not_r, Unless(Not(p), Or(s, r)))),
        }
        return table[scope]()
    p, s = args
    resp = implies(p, Until(Not(r), And(s, Not(r))))
    table = {
        "globally": lambda: Always(implies(p, _ev(s, bound))),
        "before": lambda: implies(Eventually(r), Until(resp, r)),
        "after": lambda: Always(implies(q, Always(implies(p, _ev(s, bound))))),
        "between": lambda: Always(implies(opens, Until(resp, r))),
        "after_until": lambda: Always(implies(q_not_r, Unless(resp, r))),
    }
    return table[scope]()
