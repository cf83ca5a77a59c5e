"""Shared helpers for the planner tests: the book mission, a small real checker, an oracle."""

from __future__ import annotations

import functools
from collections import deque
from pathlib import Path

from planner.model_graph import model_facts
from proofs.verdict import CheckReport, Verdict, VerdictStatus
from spec.loader import load_mission, load_mission_text
from spec.model import Mission, RowKind
from spec.semantics import Semantics, State

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "spec" / "missions" / "book_fetch.yaml"
TABLE1 = ROOT / "spec" / "missions" / "book_fetch_table1.yaml"


def book() -> Mission:
    return load_mission(BOOK)


def book_without_budget(row: int = 1) -> Mission:
    """book_fetch with the retry budget of ``row`` removed (a planted mission bug)."""
    lines = []
    for line in BOOK.read_text().splitlines():
        if line.strip().startswith(f"- {{id: {row},"):
            line = line.replace(", retries: 3", "").replace(", exhausted: 9", "")
        lines.append(line)
    return load_mission_text("\n".join(lines) + "\n", str(BOOK))


@functools.lru_cache(maxsize=32)  # a pure function of the frozen mission; tests reuse a few
def oracle_checker(mission: Mission) -> CheckReport:
    """A small real checker (enumeration), standing in for proofs.check in tests."""
    f = model_facts(mission)
    loc = mission.loc
    verdicts = []
    for name, ok, msg in (
        ("reachable", f.goal_reachable, "no run reaches GOAL"),
        ("no-stuck", not f.stuck, "a reachable state is stuck"),
        ("termination", f.acyclic, "a cycle can repeat forever"),
        ("goal", not f.goal_violations, "goal condition false at GOAL"),
        ("invariant", not f.invariant_violations, "an invariant fails"),
    ):
        verdicts.append(Verdict(name, VerdictStatus.PROVED if ok else VerdictStatus.REFUTED,
                                "proved" if ok else msg, loc, "oracle"))
    return CheckReport(mission, tuple(verdicts), "oracle")


def goal_reachable(sem: Semantics, source: State) -> bool:
    """Plain BFS over the reference semantics (skipping states whose pre is false)."""
    m = sem.mission
    seen, todo = {source}, deque([source])
    while todo:
        s = todo.popleft()
        row = m.row(s.row)
        if row.kind is RowKind.GOAL:
            return True
        if row.pre is not None and not sem.holds(row.pre.expr, s.values):
            continue
        for step in sem.steps(s):
            if step.target not in seen:
                seen.add(step.target)
                todo.append(step.target)
    return False
