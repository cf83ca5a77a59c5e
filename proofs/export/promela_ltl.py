"""The temporal obligations of a mission as SPIN ``ltl`` claims over the Promela export.

Atoms become Promela conditions over the export's globals: a mission variable ``x`` is
``m0_v_x``, ``row`` is ``m0_row``, ``spent(N)`` is the row's budget counter, ``outcome`` the
``m0_out`` byte the export sets in every transition (0 none, 1 ok, 2 fail, 3 giveup), and
``primitive == P`` / ``param == X`` the disjunction of the rows that have them.

SPIN's model takes steps no mission state tells apart (the ``goto``/``if`` of a location, the
end of the process), so ``next`` and ``within N steps`` do not mean the same there; claims are
exported only for formulas without them (:func:`exportable`). Everything else is stutter
invariant and reads the same on both models.
"""

from __future__ import annotations

from collections.abc import Callable

from proofs.engines.property_check import obligations
from proofs.export.guarded_commands import counter_name
from proofs.export.text import PROMELA, render
from spec import ltl
from spec.expr import BOOL, INT, BoolOp, Compare, Const, Expr, Not, Var
from spec.model import Mission
from spec.properties import NO_PARAM, OUTCOME_VALUES

__all__ = ["claim_name", "exportable", "ltl_claims"]


def exportable(f: ltl.Formula) -> bool:
    """Whether ``f`` has no ``next`` and no ``within`` (see the module docstring)."""
    if isinstance(f, (ltl.Next, ltl.Within)):
        return False
    if isinstance(f, (ltl.Not, ltl.Eventually, ltl.Always)):
        return exportable(f.arg)
    if isinstance(f, (ltl.And, ltl.Or, ltl.Until, ltl.Release, ltl.Unless)):
        return exportable(f.left) and exportable(f.right)
    return True


def claim_name(prefix: str, obligation: str) -> str:
    """``m0_p_hold_until_release`` for ``property:hold_until_release``; ``m0_giveup``."""
    tail = obligation.split(":", 1)[1] if ":" in obligation else obligation
    kind = "p_" if obligation.startswith("property:") else ""
    return f"{prefix}{kind}{tail}"


def _lower(e: Expr, mission: Mission, taken: frozenset[str]) -> Expr:
    """Rewrite the run atoms ``primitive``/``param``/``outcome`` into row and out tests."""
    if isinstance(e, Compare) and e.op in ("==", "!="):
        for a, b in ((e.left, e.right), (e.right, e.left)):
            if isinstance(a, Var) and not a.old and a.name not in taken and \
                    a.name in ("primitive", "param") and isinstance(b, Const):
                ids = [r.id for r in mission.rows if
                       (r.primitive if a.name == "primitive" else (r.param or NO_PARAM))
                       == b.value]
                test: Expr = BoolOp("or", tuple(Compare("==", Var("row"), Const(i, INT))
                                                for i in ids)) if ids else Const(False, BOOL)
                if len(ids) == 1:
                    test = Compare("==", Var("row"), Const(ids[0], INT))
                return test if e.op == "==" else Not(test)
            if isinstance(a, Var) and a.name == "outcome" and "outcome" not in taken and \
                    isinstance(b, Const):
                code = Const(OUTCOME_VALUES.index(str(b.value)), INT)
                return Compare(e.op, Var("outcome"), code)
    if isinstance(e, Not):
        return Not(_lower(e.arg, mission, taken))
    if isinstance(e, BoolOp):
        return BoolOp(e.op, tuple(_lower(a, mission, taken) for a in e.args))
    return e




def ltl_claims(mission: Mission, prefix: str, name: Callable[[str], str], row_var: str,
               out_var: str, other: str = "") -> list[tuple[str, str]]:
    """``(obligation, "ltl <claim> { ... }")`` for every exportable temporal obligation.

    ``other`` is a Promela condition true on the runs that follow another mission of a batch
    (the claim then holds there at once).
    """
    taken = frozenset(v.name for v in mission.variables)

    def names(var: str) -> str:
        if var in taken:
            return name(var)
        if var == "row":
            return row_var
        if var == "outcome":
            return out_var
        if var.startswith("spent__"):
            return name(counter_name(int(var.split("__", 1)[1])))
        return name(var)

    def atom(a: ltl.Atom) -> str:
        return render(_lower(a.expr, mission, taken), PROMELA, names)

    out = []
    for ob in obligations(mission):
        if ob.fair or not exportable(ob.formula):
            continue
        body = ltl.render_spin(ob.formula, atom)
        if other:
            body = f"(<> ({other})) || ({body})"
        out.append((ob.name, f"ltl {claim_name(prefix, ob.name)} {{ {body} }}"))
    return out

