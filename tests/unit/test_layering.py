"""The design's arrows (docs/mission.md, "Layers"), checked on every import of every module.

Every ``import``/``from ... import`` of our own packages is read from the source with ``ast``
(also the ones inside functions and under ``TYPE_CHECKING``) and held to the arrows:

- ``spec`` imports nothing of ours;
- ``proofs`` only ``spec``;
- ``primitives`` only ``spec``;
- ``sim`` only ``primitives``' Robot interface and world map (``primitives.robot``,
  ``primitives.world_map``; ``primitives.base`` for fault injection, which wraps a primitive;
  ``primitives.arm_kinematics``, the description's kinematics, for posing the arm) and
  ``spec`` (located errors, YAML);
- ``planner`` never ``sim`` (nor ``campaigns``, ``backends`` or ``aprim``);
- ``campaigns`` (fault plans, chunk runs, workers, shrinking, summaries) run the planner:
  ``spec``, ``proofs`` and ``planner`` only, never a simulator or a backend;
- ``reports`` (``report.html``, ``campaign.html``) read ``spec`` and ``planner``'s traces only;
- ``backends`` below ``aprim``: everything but ``aprim``;
- nothing but ``aprim`` imports ``aprim``;
- ``repair`` reads ``spec`` and ``proofs`` (it edits a mission and re-checks it).

Third-party packages follow the same arrows (:data:`ONLY_IN`): MuJoCo only in ``sim``, the
solvers only where proofs are made, Hypothesis and pytest (test extras) only in the test
helpers, so the library runs without the ``test`` extra.

``EXCEPTIONS`` lists the modules that break an arrow today, each with why; the test also fails
when an exception is no longer needed, so the list cannot go stale.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
OURS = ("aprim", "spec", "proofs", "planner", "campaigns", "reports", "primitives", "sim",
        "backends", "repair")

#: package -> the module prefixes it may import (besides itself).
ALLOWED: dict[str, tuple[str, ...]] = {
    "spec": (),
    "proofs": ("spec",),
    "primitives": ("spec",),
    "sim": ("spec", "primitives.robot", "primitives.world_map", "primitives.base",
            "primitives.arm_kinematics"),
    "planner": ("spec", "proofs", "primitives"),
    "campaigns": ("spec", "proofs", "planner"),
    "reports": ("spec", "planner"),
    "backends": ("spec", "proofs", "planner", "campaigns", "reports", "primitives", "sim"),
    "aprim": OURS,
    "repair": ("spec", "proofs"),
}

#: (module, imported prefix) -> why the arrow is broken there for now.
EXCEPTIONS: dict[tuple[str, str], str] = {
    ("sim.run_media", "backends"): "issue 17's run pictures read the SimMission they draw; "
                                   "they belong in backends/ (moved at integration)",
    ("sim.run_media", "primitives.navigation"): "the map picture of the run (issue 17's file)",
    ("sim.vision_bench_views", "primitives.vision"): "the vision benchmark's view type",
}


def _modules() -> list[tuple[str, Path]]:
    out = []
    for pkg in OURS:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            out.append((".".join(parts), path))
    return out


def _imports(path: Path, module: str) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                base = module.split(".")[: -node.level]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if "." in name:
                found.add(name)
            else:  # ``from primitives import robot``: the submodules are what is imported
                found.update(f"{name}.{a.name}" for a in node.names)
    return {n for n in found if n.split(".")[0] in OURS}


def _allowed(pkg: str, name: str) -> bool:
    top = name.split(".")[0]
    if top == pkg:
        return True
    return any(name == p or name.startswith(p + ".") for p in ALLOWED[pkg])


MODULES = _modules()


def test_every_package_is_covered() -> None:
    assert {m.split(".")[0] for m, _ in MODULES} == set(OURS)
    assert len(MODULES) > 100


def _violations() -> dict[tuple[str, str], str]:
    """(module, the prefix an exception would name) -> the first import breaking an arrow."""
    bad: dict[tuple[str, str], str] = {}
    for module, path in MODULES:
        pkg = module.split(".")[0]
        for name in sorted(_imports(path, module)):
            if _allowed(pkg, name):
                continue
            prefix = ".".join(name.split(".")[:2])
            key = (module, prefix) if (module, prefix) in EXCEPTIONS else (module, name.split(".")[0])
            bad.setdefault(key, name)
    return bad


VIOLATIONS = _violations()


def test_every_arrow_points_down() -> None:
    bad = {k: v for k, v in VIOLATIONS.items() if k not in EXCEPTIONS}
    assert not bad, "\n".join(f"{m} imports {v}" for (m, _), v in sorted(bad.items()))


def test_every_exception_is_still_needed() -> None:
    stale = set(EXCEPTIONS) - set(VIOLATIONS)
    assert not stale, f"no longer needed, remove from EXCEPTIONS: {sorted(stale)}"


@pytest.mark.parametrize(("pkg", "planted", "arrow"), [
    ("spec", "from proofs import check", "spec imports nothing of ours"),
    ("proofs", "from planner.executor import Executor", "proofs only spec"),
    ("primitives", "import sim.world", "primitives only spec"),
    ("sim", "from primitives.navigation.move_to import MoveTo", "sim: robot interface, map"),
    ("sim", "from primitives.perception.arm_sweep import ArmMove", "sim: kinematics, not SEARCH"),
    ("sim", "from planner.registry import Registry", "sim never the planner"),
    ("planner", "from sim.world import World", "planner never sim"),
    ("planner", "from backends.abstract_run import run_abstract", "planner never backends"),
    ("planner", "from campaigns.shrink import ddmin", "planner below campaigns"),
    ("campaigns", "from sim.world import World", "campaigns never sim"),
    ("campaigns", "from backends.abstract_run import run_abstract", "campaigns never backends"),
    ("reports", "from sim.world import World", "reports never sim"),
    ("reports", "from proofs import check", "reports never solve"),
    ("backends", "from aprim import load", "backends below aprim"),
])
def test_a_planted_wrong_arrow_is_caught(tmp_path: Path, pkg: str, planted: str,
                                         arrow: str) -> None:
    path = tmp_path / "planted.py"
    path.write_text(f"def f() -> None:\n    {planted}\n")
    module = f"{pkg}.planted"
    names = _imports(path, module)
    assert names and not all(_allowed(pkg, n) for n in names), arrow


# ------------------------------------------------------------------ third-party packages

#: third-party top-level package -> the only modules (prefixes) that may import it.
ONLY_IN: dict[str, tuple[str, ...]] = {
    "mujoco": ("sim",),                                   # behind the Robot interface
    "z3": ("proofs", "repair"),                           # spec is pure data, no solver
    "cvc5": ("proofs",),
    "stormpy": ("proofs",),
    "hypothesis": ("aprim.testing",),                     # the one strategies module
    "pytest": ("aprim.testing.pytest_plugin",),                 # the plug-in (entry point pytest11)
}


def _third_party(path: Path) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            found.add(node.module.split(".")[0])
    return found & set(ONLY_IN)


def _misplaced(module: str, path: Path) -> list[str]:
    return [f"{module} imports {name}" for name in sorted(_third_party(path))
            if not any(module == p or module.startswith(p + ".") for p in ONLY_IN[name])]


def test_third_party_packages_stay_in_their_layer() -> None:
    bad = [line for module, path in MODULES for line in _misplaced(module, path)]
    assert not bad, "\n".join(bad)


def test_each_third_party_rule_has_a_user() -> None:
    # a rule nobody is subject to any more would hide a package that moved
    users = {name for module, path in MODULES for name in _third_party(path)}
    assert users == set(ONLY_IN), set(ONLY_IN) - users


@pytest.mark.parametrize(("module", "planted"), [
    ("primitives.planted", "import mujoco"),
    ("spec.planted", "import z3"),
    ("planner.planted", "from hypothesis import strategies as st"),
    ("spec.planted", "from hypothesis import given"),
    ("proofs.planted", "import pytest"),
])
def test_a_planted_third_party_import_is_caught(tmp_path: Path, module: str,
                                                planted: str) -> None:
    path = tmp_path / "planted.py"
    path.write_text(f"def f() -> None:\n    {planted}\n")
    assert _misplaced(module, path)
    control = tmp_path / "control.py"
    control.write_text("import numpy\n")
    assert not _misplaced(module, control)
