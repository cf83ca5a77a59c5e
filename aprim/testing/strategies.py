"""Hypothesis strategies for property tests of missions: the one module that imports Hypothesis.

Hypothesis is a test extra (``pip install aprim[test]``); nothing else in aprim imports it,
so the library itself runs without it. Two mission generators, for two kinds of test:

* :func:`missions` / :func:`mission_texts` — missions shaped like the book mission (a chain of
  action rows with parameters, random contracts, successors and budgets, maybe a CHANGE row
  with a counter). With ``proved=True`` (the default) examples are filtered with the reference
  semantics (:func:`planner.model_graph.model_facts`), keeping those every obligation holds
  for: what campaigns, the planner and your own property tests want.
* :func:`format_missions` / :func:`format_mission_texts` — small missions that exercise every
  feature of the format (physical and knowledge variables, ``pre``/``post`` with ``old``,
  ``on_fail``, ``ok_if``/``fail_if``, ``giveup: false``, decision rows, open successors,
  budgets and ``exhausted`` successors), small enough for the explicit engine to serve as an
  oracle: what the checker's cross-checks want. They always load; most do not prove.

Both write mission *text* and load it with :func:`spec.loader.load_mission_text`, so every
example is a file a user could have written. :func:`fault_plans` draws fixed schedules,
per-primitive rates and random-schedule plans for a mission; :func:`outcome_rates` one
``{ok, fail, giveup}`` triple. The pytest plug-in's fixtures are in
:mod:`aprim.testing.pytest_plugin` (entry point ``pytest11``: ``aprim``), beside this module.

Use them in your own property tests::

    from hypothesis import given, strategies as st
    from aprim.testing.strategies import fault_plans, missions

    @given(data=st.data())
    def test_my_mission(data):
        plan = data.draw(fault_plans(my_mission))
        ...

    @given(format_missions(max_rows=4))
    def test_loads(m):
        assert m.start.id == 0
"""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

from campaigns.fault_plans import FaultPlan, RandomSchedules, Rates, Schedule
from planner.model_graph import model_facts
from spec.loader import load_mission_text
from spec.model import Mission, Outcome, OutcomeRates, RowKind

__all__ = ["fault_plans", "format_mission_texts", "format_missions", "mission_texts", "missions",
           "outcome_rates"]


# ------------------------------------------------ missions shaped like the book mission

_PRIMITIVES = ("MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE")
_PARAMS = ("TARGET", "TARGET_POS", "GOAL", "START")


@st.composite
def mission_texts(draw: st.DrawFn, max_actions: int = 5) -> str:
    """The YAML text of a random mission (well-formed, not necessarily provable)."""
    n_phys = draw(st.integers(1, 3))
    n_know = draw(st.integers(0, 2))
    phys = [f"p{i}" for i in range(n_phys)]
    know = [f"k{i}" for i in range(n_know)]
    use_counter = draw(st.booleans())
    lines = ["mission: random", "vars:"]
    for name in phys:
        lines.append(f"  {name}: {{type: bool, init: {str(draw(st.booleans())).lower()}, "
                     f"physical: true}}")
    for name in know:
        lines.append(f"  {name}: {{type: bool, init: false}}")
    if use_counter:
        lines.append("  left: {type: int, min: 0, max: 2, init: "
                     f"{draw(st.integers(0, 2))}}}")
    bools = phys + know

    def literal(names: list[str]) -> str:
        name = draw(st.sampled_from(names))
        return name if draw(st.booleans()) else f"not {name}"

    n = draw(st.integers(1, max_actions))
    goal_id, giveup_id = n + 1, n + 2
    change_id = n + 3 if use_counter else None
    rows = ["  - {id: 0, primitive: START, ok: 1}"]
    established: list[str] = []
    for i in range(1, n + 1):
        fields = [f"id: {i}", f"primitive: {draw(st.sampled_from(_PRIMITIVES))}",
                  f"param: {draw(st.sampled_from(_PARAMS))}"]
        if established and draw(st.integers(0, 2)) == 0:
            fields.append(f"pre: {draw(st.sampled_from(established))}")
        literals = sorted({literal(bools) for _ in range(draw(st.integers(1, 2)))})
        fields.append(f"post: {' and '.join(literals)}")  # may be unsatisfiable: OK impossible
        established = literals
        nxt = draw(st.sampled_from([i + 1, i + 1, goal_id])) if i < n else goal_id
        fields.append(f"ok: {nxt}")
        fail_choices = [i, giveup_id] + list(range(1, i))
        if change_id is not None:
            fail_choices.append(change_id)
        fail = draw(st.sampled_from(fail_choices))
        fields.append(f"fail: {fail}")
        if fail != giveup_id and fail != change_id and draw(st.integers(0, 5)) > 0:
            fields.append(f"retries: {draw(st.integers(0, 2))}")
        if know and draw(st.integers(0, 3)) == 0:
            fields.append(f"on_fail: {literal(know)}")
        if draw(st.integers(0, 3)) == 0:
            fields.append("giveup: false")
        rows.append("  - {" + ", ".join(fields) + "}")
    rows.append(f"  - {{id: {goal_id}, primitive: GOAL}}")
    rows.append(f"  - {{id: {giveup_id}, primitive: GIVEUP}}")
    if change_id is not None:
        back = draw(st.integers(1, n))
        rows.append(f"  - {{id: {change_id}, primitive: CHANGE, param: TARGET, "
                    f"ok_if: left > 0, post: left == old(left) - 1, ok: {back}, "
                    f"fail: {giveup_id}}}")
    if draw(st.booleans()):
        lines.append(f"goal: {literal(bools)}")
    lines.append("rows:")
    return "\n".join(lines + rows) + "\n"


def _proved(m: Mission) -> bool:
    return model_facts(m, max_states=20_000).proved


def missions(*, proved: bool = True, max_actions: int = 5) -> st.SearchStrategy[Mission]:
    """Random missions; with ``proved`` only those whose every obligation holds."""
    base = mission_texts(max_actions).map(lambda text: load_mission_text(text, "<random>"))
    return base.filter(_proved) if proved else base


def outcome_rates(giveup: bool = True) -> st.SearchStrategy[OutcomeRates]:
    @st.composite
    def draw_rates(draw: st.DrawFn) -> OutcomeRates:
        fail = draw(st.sampled_from([0.0, 0.1, 0.3, 0.5, 0.9, 1.0]))
        gu = draw(st.sampled_from([0.0, 0.0, 0.05])) if giveup else 0.0
        gu = min(gu, 1.0 - fail)
        return OutcomeRates(1.0 - fail - gu, fail, gu)

    return draw_rates()


def fault_plans(mission: Mission) -> st.SearchStrategy[FaultPlan]:
    """Fault plans for ``mission``: schedules, per-primitive rates, random schedules."""
    names = sorted({r.primitive for r in mission.rows if r.kind is RowKind.ACTION})
    outcome = st.sampled_from(list(Outcome))
    schedules = st.builds(Schedule, st.lists(outcome, max_size=30).map(tuple), st.booleans())
    per_primitive = st.lists(st.tuples(st.sampled_from(names or ["MOVE_TO"]), outcome_rates()),
                             max_size=3, unique_by=lambda t: t[0]).map(tuple)
    rates = st.builds(Rates, st.one_of(st.none(), outcome_rates()), per_primitive)
    random_schedules = st.builds(RandomSchedules, st.integers(1, 8),
                                 st.lists(outcome, min_size=1, max_size=3, unique=True)
                                 .map(tuple))
    plans: st.SearchStrategy[FaultPlan] = st.one_of(schedules, rates, random_schedules)
    return plans


# ------------------------------------------------ every feature of the format (cross-checks)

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
def format_mission_texts(draw: st.DrawFn, max_rows: int = 5, max_vars: int = 3,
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
        fields = [f"id: {rid}", f"primitive: {'CHANGE' if decision else draw(st.sampled_from(_PRIMITIVES))}"]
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


def format_missions(max_rows: int = 5, max_vars: int = 3, min_vars: int = 1
                    ) -> st.SearchStrategy[Mission]:
    """Loaded :class:`Mission` objects drawn from :func:`format_mission_texts`."""
    return format_mission_texts(max_rows, max_vars, min_vars).map(
        lambda text: load_mission_text(text, "random.yaml"))
