"""No book-mission name is hard-coded in the run or campaign path (issue 13's must-show).

The book mission's variables (``at``, ``holding``, ``near``, ...), its action primitives
(``PICK_OUT``, ``RELEASE``, ...) and its row params (``TARGET``, ``HERE``, ...) are read from
``spec/missions/book_fetch.yaml`` itself, and every module of the run and campaign path —
``aprim/``, ``planner/`` and the backends' run, campaign and binding modules — is read with
``ast`` for one of them as a string constant, an attribute or a keyword argument. A mission
meets the robot only through its binding (``book_fetch.binding.yaml``), so none may appear.

Not scanned, each with why: the libraries a binding *names* (``backends/world_predicates.py``:
the predicate ``holding`` is a predicate name, not the variable; ``backends/builtin_primitives.py``:
the built-in implementations), and ``aprim/testing/strategies.py`` (Hypothesis generators of
random missions for tests, moved there by issue 18).
"""

from __future__ import annotations

import ast
from pathlib import Path

from spec.loader import load_mission
from spec.model import RowKind

ROOT = Path(__file__).resolve().parents[2]

#: Libraries a binding names, and test helpers: not the run path (see the docstring).
NOT_RUN_PATH = {
    "backends/world_predicates.py",
    "backends/builtin_primitives.py",
    "aprim/testing/strategies.py",
}

#: (file, name) -> why that occurrence is not the book mission's name.
ALLOWED = {
    ("backends/mujoco_run.py", "at"): "run.json's key for the simulated time a fault was forced",
}


def _book_names() -> set[str]:
    m = load_mission(ROOT / "spec" / "missions" / "book_fetch.yaml")
    names = {v.name for v in m.variables}
    names |= {r.primitive for r in m.rows if r.kind is RowKind.ACTION}
    names |= {r.param for r in m.rows if r.param} - {"GOAL", "START"}  # MOVE_TO's own ends
    return names


def _run_path() -> list[Path]:
    files = sorted((ROOT / "aprim").rglob("*.py")) + sorted((ROOT / "planner").rglob("*.py"))
    files += sorted((ROOT / "backends").rglob("*.py"))
    return [p for p in files if p.relative_to(ROOT).as_posix() not in NOT_RUN_PATH]


def _hits(source: str, names: set[str]) -> list[tuple[int, str]]:
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in names:
            out.append((node.lineno, node.value))
        elif isinstance(node, ast.Attribute) and node.attr in names:
            out.append((node.lineno, node.attr))
        elif isinstance(node, ast.keyword) and node.arg in names:
            out.append((node.lineno, node.arg))
    return out


def test_the_book_names_are_read_from_the_mission() -> None:
    names = _book_names()
    assert {"at", "holding", "near", "PICK_OUT", "RELEASE", "APPROACH", "TARGET"} <= names


def test_no_book_mission_name_in_the_run_or_campaign_path() -> None:
    names = _book_names()
    files = _run_path()
    assert any(p.name == "mujoco_run.py" for p in files)
    assert any(p.name == "abstract_campaign.py" for p in files)
    found = []
    for path in files:
        rel = path.relative_to(ROOT).as_posix()
        for line, name in _hits(path.read_text(), names):
            if (rel, name) not in ALLOWED:
                found.append(f"{rel}:{line}: {name!r}")
    assert not found, "book-mission names in the run path:\n" + "\n".join(found)


def test_every_allowed_occurrence_is_still_there() -> None:
    names = _book_names()
    seen = {(p.relative_to(ROOT).as_posix(), n)
            for p in _run_path() for _, n in _hits(p.read_text(), names)}
    assert set(ALLOWED) <= seen, f"stale: {sorted(set(ALLOWED) - seen)}"


def test_a_planted_book_name_is_caught() -> None:
    names = _book_names()
    planted = ("def done(world):\n"
               "    return world.abstract()['holding'] and world.robot.near\n"
               "def run(ex):\n"
               "    return ex.force(PICK_OUT=True)\n")
    assert {n for _, n in _hits(planted, names)} == {"holding", "near", "PICK_OUT"}
    assert _hits("def f(x):\n    return x['held'], x.nearby\n", names) == []
