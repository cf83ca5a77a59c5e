"""Shared pieces of the temporal-property tests: the book missions and replaying a
counterexample on the abstract backend."""

from __future__ import annotations

from pathlib import Path

from planner.abstract_backend import BackendFactory
from planner.executor import Executor
from planner.fault_plans import Schedule
from proofs.verdict import Trace
from spec.loader import load_mission, load_mission_text
from spec.model import Mission, Outcome
from spec.semantics import Semantics
from proofs.traces import state_of

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "spec" / "missions" / "book_fetch.yaml"
TABLE1 = ROOT / "spec" / "missions" / "book_fetch_table1.yaml"

RESPONSE = "response(holding, not holding or outcome == giveup)"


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


def replay_on_abstract(mission: Mission, trace: Trace, loops: int = 3) -> list[int]:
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
    return [r.row for r in result.records] + [result.final.row]
