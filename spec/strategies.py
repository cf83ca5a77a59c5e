"""Hypothesis strategies for random, valid missions (for property-based tests and campaigns).

``mission_texts()`` draws mission YAML text that always loads; ``missions()`` loads it. The
missions are small on purpose (a few rows, booleans, small enums and ints, budgets of 0-2) so
that the explicit engine can serve as an oracle, yet they exercise every feature of the
format: physical and knowledge variables, ``pre``/``post`` with ``old``, ``on_fail``,
``ok_if``/``fail_if``, ``giveup: false``, decision rows, open successors, budgets and
``exhausted`` successors.

>>> from hypothesis import given
>>> @given(missions(max_rows=4))
... def test_loads(m): assert m.start.id == 0
"""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

from spec.loader import load_mission_text
from spec.model import Mission

__all__ = ["mission_texts", "missions"]

_ACTIONS = ("MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE")


@dataclass(frozen=True)
class _Var:
    name: str
    kind: str  # bool | enum | int
    physical: bool
    values: tuple[str, ...] = ()
    hi: int = 0


@st.composite
def _variables(draw: st.DrawFn, max_vars: int, min_vars: int = 1) -> list[_Var]:
    n = draw(st.integers(min_vars, max_vars))
    out = []
    for i in range(n):
        kind = draw(st.sampled_from(("bool", "enum", "int")))
        physical = draw(st.booleans())
        if kind == "enum":
            k = draw(st.integers(2, 3))
            out.append(_Var(f"v{i}", kind, physical, tuple(f"e{i}_{j}" for j in range(k))))
        elif kind == "int":
            out.append(_Var(f"v{i}", kind, physical, hi=draw(st.integers(1, 2))))
        else:
            out.append(_Var(f"v{i}", kind, physical))
    return out


def _atom(draw: st.DrawFn, var: _Var, *, post: bool) -> str:
    if var.kind == "bool":
        return draw(st.sampled_from((var.name, f"not {var.name}")))
    if var.kind == "enum":
        op = draw(st.sampled_from(("==", "!=")))
        return f"{var.name} {op} {draw(st.sampled_from(var.values))}"
    choices = [f"{var.name} {op} {c}" for op in ("==", ">", "<=") for c in range(var.hi + 1)]
    if post:
        choices += [f"{var.name} == old({var.name}) + 1", f"{var.name} == old({var.name}) - 1"]
    return draw(st.sampled_from(choices))


def _expr(draw: st.DrawFn, pool: list[_Var], *, post: bool = False) -> str:
    if not pool:  # a variable-free mission: contracts are constants
        return draw(st.sampled_from(("true", "false", "true", "not false")))
    parts = [_atom(draw, draw(st.sampled_from(pool)), post=post)
             for _ in range(draw(st.integers(1, 2)))]
    if len(parts) == 1:
        return parts[0]
    return f" {draw(st.sampled_from(('and', 'or')))} ".join(parts)


@st.composite
def mission_texts(draw: st.DrawFn, max_rows: int = 5, max_vars: int = 3,
                  min_vars: int = 1) -> str:
    """YAML text of a valid mission with 1..``max_rows`` action/decision rows and
    ``min_vars``..``max_vars`` variables (``max_vars=0``: a variable-free mission)."""
    variables = draw(_variables(max_vars, min_vars))
    knowledge = [v for v in variables if not v.physical]
    n = draw(st.integers(1, max_rows))
    goal_id, giveup_id = n + 1, n + 2
    ids = list(range(n + 3))
    lines = ["mission: random", "vars:" if variables else "vars: {}"]
    for v in variables:
        phys = ", physical: true" if v.physical else ""
        if v.kind == "bool":
            init = draw(st.sampled_from(("true", "false")))
            lines.append(f"  {v.name}: {{type: bool, init: {init}{phys}}}")
        elif v.kind == "enum":
            init = draw(st.sampled_from(v.values))
            vals = ", ".join(v.values)
            lines.append(f"  {v.name}: {{type: enum, values: [{vals}], init: {init}{phys}}}")
        else:
            init = str(draw(st.integers(0, v.hi)))
            lines.append(f"  {v.name}: {{type: int, min: 0, max: {v.hi}, init: {init}{phys}}}")
    if draw(st.booleans()):
        lines.append(f'goal: "{_expr(draw, variables)}"')
    if draw(st.integers(0, 3)) == 0:
        lines.append(f'invariants:\n  inv0: "{_expr(draw, variables)}"')
    lines.append("rows:")
    lines.append(f"  - {{id: 0, primitive: START, ok: {draw(st.integers(1, n))}}}")

    def successor() -> str | None:
        if draw(st.integers(0, 9)) == 0:
            return None
        return str(draw(st.sampled_from(ids)))

    for rid in range(1, n + 1):
        decision = draw(st.integers(0, 4)) == 0
        fields = [f"id: {rid}", f"primitive: {'CHANGE' if decision else draw(st.sampled_from(_ACTIONS))}"]
        if decision:
            fields.append(f'ok_if: "{_expr(draw, variables)}"')
        if draw(st.integers(0, 2)) == 0:
            fields.append(f'pre: "{_expr(draw, variables)}"')
        if draw(st.integers(0, 3)) > 0:
            fields.append(f'post: "{_expr(draw, variables, post=True)}"')
        if knowledge and draw(st.integers(0, 3)) == 0:
            fields.append(f'on_fail: "{_expr(draw, knowledge, post=True)}"')
        if not decision and draw(st.integers(0, 5)) == 0:
            fields.append(f'ok_if: "{_expr(draw, variables)}"')
        if draw(st.integers(0, 5)) == 0:
            fields.append(f'fail_if: "{_expr(draw, variables)}"')
        if not decision and draw(st.integers(0, 4)) == 0:
            fields.append("giveup: false")
        for key in ("ok", "fail"):
            target = successor()
            if target is not None:
                fields.append(f"{key}: {target}")
        if draw(st.integers(0, 2)) == 0:
            fields.append(f"retries: {draw(st.integers(0, 2))}")
            if draw(st.booleans()):
                fields.append(f"exhausted: {draw(st.sampled_from(ids))}")
        lines.append("  - {" + ", ".join(fields) + "}")
    lines.append(f"  - {{id: {goal_id}, primitive: GOAL}}")
    lines.append(f"  - {{id: {giveup_id}, primitive: GIVEUP}}")
    return "\n".join(lines) + "\n"


def missions(max_rows: int = 5, max_vars: int = 3, min_vars: int = 1
             ) -> st.SearchStrategy[Mission]:
    """Loaded :class:`Mission` objects drawn from :func:`mission_texts`."""
    return mission_texts(max_rows, max_vars, min_vars).map(
        lambda text: load_mission_text(text, "random.yaml"))
