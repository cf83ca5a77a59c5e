"""Primitive plug-ins: an implementation reference in a binding → a class to build.

A reference is one of, tried in this order:

1. a built-in implementation name (``move_to``, ``shelf_search``, ... — see
   :data:`backends.builtin_primitives.BUILTINS`);
2. ``module:Class`` — imported when the binding is loaded for a run (never at start-up),
   with the binding file's folder on ``sys.path`` for that import;
3. the name of an entry point of the group ``aprim.primitives`` (``pyproject.toml``:
   ``[project.entry-points."aprim.primitives"] wave = "my_robot.wave:Wave"``), loaded the same
   way, so an installed package adds primitives without touching aprim.

A plug-in class must subclass :class:`primitives.base.ActionPrimitive` and take
``(robot, world_map)``: the Robot interface and the map the robot is told — never ground
truth. Its ``run(call)`` gets the row, parameter and knowledge (the :class:`Call`).
Every problem (no such module, an import that raises, no such class, not an ActionPrimitive
subclass, an unknown name) is a located :class:`SpecError`.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType

from backends.binding import ImplRef
from primitives.base import ActionPrimitive
from spec.errors import SpecError

__all__ = ["ENTRY_POINT_GROUP", "Resolved", "import_beside", "resolve"]

ENTRY_POINT_GROUP = "aprim.primitives"


@dataclass(frozen=True, slots=True)
class Resolved:
    """What a reference names: a built-in (by name) or a plug-in class."""

    ref: ImplRef
    builtin: str | None
    plugin: type[ActionPrimitive] | None


_BESIDE: dict[str, Path] = {}
"""Top-level module name → the folder :func:`import_beside` imported it from."""


def import_beside(module: str, binding_file: str) -> ModuleType:
    """Import ``module`` with the binding file's folder first on ``sys.path`` for the import
    (so a plain module beside the binding is found, as pytest finds a ``conftest.py``).

    A module of that name imported beside *another* binding earlier in the same process does
    not shadow the one beside this binding: it is dropped from ``sys.modules`` first, so each
    binding gets the file that sits next to it. Modules aprim did not import this way (the
    standard library, installed packages) are never dropped."""
    folder = Path(binding_file).resolve().parent
    top = module.split(".")[0]
    before = _BESIDE.get(top)
    if before is not None and before != folder:
        for name in [n for n in sys.modules if n == top or n.startswith(top + ".")]:
            del sys.modules[name]
        importlib.invalidate_caches()
    added = str(folder) not in sys.path
    if added:
        sys.path.insert(0, str(folder))
    try:
        mod = importlib.import_module(module)
    finally:
        if added and str(folder) in sys.path:
            sys.path.remove(str(folder))
    loaded = getattr(sys.modules.get(top), "__file__", None)
    if loaded is not None and Path(loaded).resolve().is_relative_to(folder):
        _BESIDE[top] = folder
    return mod


def _import(ref: ImplRef, target: str, how: str) -> type[ActionPrimitive]:
    module, _, attr = target.partition(":")
    if not module or not attr:
        raise SpecError(ref.loc, ref.path, f"'{target}' is not a module:Class reference")
    try:
        mod = import_beside(module, ref.loc.file)
    except Exception as exc:  # any error importing the user's module, reported with its name
        raise SpecError(ref.loc, ref.path, f"cannot import module '{module}'{how}: "
                        f"{type(exc).__name__}: {exc}") from None
    cls = getattr(mod, attr, None)
    if cls is None:
        raise SpecError(ref.loc, ref.path, f"module '{module}' has no '{attr}'{how}")
    if not (inspect.isclass(cls) and issubclass(cls, ActionPrimitive)):
        raise SpecError(ref.loc, ref.path, f"'{target}'{how} is not an ActionPrimitive subclass")
    if inspect.isabstract(cls):
        raise SpecError(ref.loc, ref.path, f"'{target}'{how} is abstract (it must implement "
                        "start, step and restore)")
    return cls


def resolve(ref: ImplRef, builtins: tuple[str, ...]) -> Resolved:
    """Resolve ``ref`` (see the module docstring); raises :class:`SpecError` (located)."""
    if ref.ref in builtins:
        return Resolved(ref, ref.ref, None)
    if ":" in ref.ref:
        return Resolved(ref, None, _import(ref, ref.ref, ""))
    found = [e for e in entry_points(group=ENTRY_POINT_GROUP) if e.name == ref.ref]
    if found:
        return Resolved(ref, None, _import(ref, found[0].value,
                                           f" (entry point '{ref.ref}' of {ENTRY_POINT_GROUP})"))
    raise SpecError(ref.loc, ref.path, f"unknown implementation '{ref.ref}': not a built-in "
                    f"({', '.join(builtins)}), not module:Class, and no entry point of "
                    f"{ENTRY_POINT_GROUP} has that name")
