"""Shared pieces of the temporal-property tests: the book missions and replaying a
counterexample on the abstract backend."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from hypothesis import strategies as st

from backends.abstract_backend import BackendFactory
from campaigns.fault_plans import Schedule
from planner.executor import Executor, RunResult
from proofs.evidence.property_certificates import Claim, Triple, read_claims
from proofs.evidence.traces import state_of
from proofs.verdict import Certificate, Trace
from spec.errors import Location
from spec.expr import EnumType, IntType
from spec.loader import load_mission, load_mission_text
from spec.model import Mission, Outcome
from spec.properties import Property, parse_formula, run_atom_types
from spec.semantics import Semantics

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "spec" / "missions" / "book_fetch.yaml"
TABLE1 = ROOT / "spec" / "missions" / "book_fetch_table1.yaml"

RESPONSE = "response(holding, not holding or outcome == giveup)"

#: Row 1 can succeed only when x holds; row 3's ok sets x to POST (docs: fair runs)
FAIR_ROW = """mission: fair_row
vars:
  x: {type: bool, init: false}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: A, ok_if: x, ok: 2, fail: 3}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: SEARCH, param: B, post: POST, on_fail: x, ok: 1, fail: 1}
  - {id: 4, primitive: GIVEUP}
properties:
  g: {formula: eventually (primitive == GOAL or primitive == GIVEUP), fair: true}
"""


def book() -> Mission:
    return load_mission(BOOK)


def table1_with(properties: dict[str, str]) -> Mission:
    """Table 1 exactly as printed, with a ``properties:`` section appended."""
    lines = [f"  {k}: {v}" for k, v in properties.items()]
    return load_mission_text(TABLE1.read_text() + "properties:\n" + "\n".join(lines) + "\n",
                             str(TABLE1))


def book_text_with(replacements: list[tuple[str, str]], properties: dict[str, str]) -> Mission:
    """book_fetch.yaml with text replacements and its properties replaced by ``properties``."""
    text = BOOK.read_text()
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    head = text[:text.index("\nproperties:\n") + 1]
    lines = [f"  {k}: {v}" for k, v in properties.items()]
    return load_mission_text(head + "properties:\n" + "\n".join(lines) + "\n", "mutant.yaml")


def unrolled(trace: Trace, loops: int) -> list[tuple[int, Outcome | None]]:
    """(row, outcome) of the trace's steps, its loop repeated ``loops`` times."""
    steps = [(s.row, s.outcome) for s in trace.steps]
    if trace.loop_start is None:
        return steps
    return steps[:trace.loop_start] + steps[trace.loop_start:] * loops


def replay_on_abstract(mission: Mission, trace: Trace, loops: int = 3
                       ) -> tuple[list[int], RunResult]:
    """Run the abstract backend on the trace's outcomes at its choice points; the rows it
    went through (for a lasso, ``loops`` rounds of the loop, then the step limit)."""
    sem = Semantics(mission)
    choices: list[Outcome] = []
    expected = unrolled(trace, loops)
    steps = list(trace.steps)
    if trace.loop_start is not None:
        steps = steps[:trace.loop_start] + steps[trace.loop_start:] * loops
    for step in steps:
        if step.outcome is None:
            continue
        if len(sem.possible(state_of(sem, step))) > 1:
            choices.append(step.outcome)
    limit = sum(1 for _, o in expected if o is not None)
    ex = Executor(mission, unverified=True, step_limit=limit)
    world = BackendFactory()(ex.compiled, Schedule(tuple(choices), cycle=False), 0)
    result = ex.run(world, seed=0, record=True)
    return [r.row for r in result.records] + [result.final.row], result


def with_property(mission: Mission, text: str, name: str = "p", fair: bool = False) -> Mission:
    """``mission`` with one property (parsed like the loader does)."""
    budgets = {r.id: r.retries for r in mission.rows if r.retries is not None}
    types = {v.name: v.type for v in mission.variables}
    env = {**run_atom_types(tuple(r.id for r in mission.rows),
                            tuple(r.primitive for r in mission.rows),
                            tuple(r.param for r in mission.rows if r.param is not None),
                            budgets, frozenset(types)), **types}
    loc = Location(mission.source, 1, 1)
    formula, pattern = parse_formula(text, env, loc, f"properties.{name}", frozenset(budgets))
    prop = Property(name, text, formula, loc, f"properties.{name}", fair, pattern)
    return replace(mission, properties=(prop,), giveup_condition=None, _index={})


@st.composite
def formulas(draw: st.DrawFn, mission: Mission, depth: int = 3, with_next: bool = True) -> str:
    """A random formula over ``mission``'s variables and run atoms (as text)."""
    atoms = ["true"]
    for v in mission.variables:
        t = v.type
        if isinstance(t, EnumType):
            atoms.append(f"{v.name} == {draw(st.sampled_from(t.values))}")
        elif isinstance(t, IntType):
            atoms.append(f"{v.name} <= {draw(st.integers(t.lo, t.hi))}")
        else:
            atoms.append(v.name)
    atoms.append(f"primitive == {draw(st.sampled_from(sorted({r.primitive for r in mission.rows})))}")
    atoms.append(f"outcome == {draw(st.sampled_from(['ok', 'fail', 'giveup']))}")

    def build(d: int) -> str:
        if d == 0 or draw(st.integers(0, 3)) == 0:
            return draw(st.sampled_from(atoms))
        unary = ["not", "always", "eventually"] + (["next"] if with_next else [])
        binary = ["and", "or", "until", "release", "unless", "implies"]
        if draw(st.booleans()):
            return f"{draw(st.sampled_from(unary))} ({build(d - 1)})"
        return f"({build(d - 1)}) {draw(st.sampled_from(binary))} ({build(d - 1)})"

    return build(depth)


def certificate_claims(cert: Certificate) -> tuple[dict[Triple, Claim], int]:
    """The claims a property certificate's scripts state, read back, and its rank bound."""
    claims: dict[Triple, Claim] = {}
    rmax = 0
    for text in cert.smtlib:
        got = read_claims(text)
        assert got is not None
        claims.update(got[0])
        rmax = got[1]
    return claims, rmax
