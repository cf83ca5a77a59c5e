"""A mission bound for the MuJoCo backend: binding + mission + world, everything checked.

:func:`bind` is the load-time check of issue 13 — every error a located :class:`SpecError`,
before anything runs or is written: the binding's names against the mission
(:func:`~backends.binding.check_binding`), every predicate against the variable's type and the
world (:func:`~backends.world_predicates.compile_predicate`), every implementation reference
resolved (built-in, ``module:Class`` or entry point: :func:`~backends.plugins.resolve`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from backends.binding import Binding, binding_path_for, check_binding, load_binding
from backends.builtin_primitives import BUILTINS
from backends.plugins import Resolved, resolve
from backends.world_predicates import Reader, compile_predicate
from sim.world import World
from spec.errors import Location, SpecError
from spec.expr import BoolType
from spec.model import Mission, RowKind, Variable

__all__ = ["BoundMission", "bind", "find_binding"]


@dataclass(frozen=True, slots=True)
class BoundMission:
    mission: Mission
    binding: Binding
    world: World
    resolved: tuple[Resolved, ...]
    readers: tuple[tuple[str, Reader], ...]
    done: tuple[Reader, ...]
    done_text: str

    def implementations(self) -> dict[str, dict[str | None, Resolved]]:
        """Primitive → param (None: any) → what implements it."""
        out: dict[str, dict[str | None, Resolved]] = {}
        for r in self.resolved:
            out.setdefault(r.ref.primitive, {})[r.ref.param] = r
        return out


def find_binding(mission: Mission, given: str | Path | None = None) -> Path:
    """The binding file of ``mission``: ``given``, else ``NAME.binding.yaml`` beside it."""
    if given is not None:
        return Path(given)
    path = binding_path_for(Path(mission.loc.file))
    if not path.exists():
        raise SpecError(Location(mission.loc.file), "binding",
                        f"no binding for mission '{mission.name}': expected {path} "
                        "(or give one with --binding; docs/spec-format.md, 'Bindings')")
    return path


def bind(mission: Mission, world: World, binding: Binding | str | Path | None = None
         ) -> BoundMission:
    """Check and bind ``mission`` to ``world``; raises :class:`SpecError` (located)."""
    b = binding if isinstance(binding, Binding) else load_binding(find_binding(mission, binding))
    check_binding(b, mission)
    used = [(r.primitive, r.param) for r in mission.rows if r.kind is RowKind.ACTION]
    refs = {}
    for prim, param in used:
        ref = b.implementation(prim, param)
        assert ref is not None  # check_binding
        refs[(ref.primitive, ref.param)] = ref
    for ref in b.implementations:  # also per-param entries no row uses yet: checked all the same
        refs.setdefault((ref.primitive, ref.param), ref)
    resolved = tuple(resolve(ref, tuple(BUILTINS)) for ref in refs.values())
    readers = []
    for var in mission.physical:
        pred = b.predicate(var.name)
        assert pred is not None  # check_binding
        readers.append((var.name, compile_predicate(pred, var, world)))
    placed = {x for s in world.shelves for row in s.rows for x in row}
    for param, book, shelf, loc in b.objects:
        bid = world.target if book == "target" else book
        if bid not in placed:
            raise SpecError(loc, f"objects.{param}.book",
                            f"world {world.name} has no object '{bid}' on a shelf")
        if shelf is not None and shelf not in {s.name for s in world.shelves}:
            raise SpecError(loc, f"objects.{param}.shelf",
                            f"world {world.name} has no shelf '{shelf}'")
    done_var = Variable("done", BoolType(), False, True, b.loc)
    done = tuple(compile_predicate(p, done_var, world) for p in b.done)
    text = " and ".join(_describe(p.name, p.args) for p in b.done)
    return BoundMission(mission, b, world, resolved, tuple(readers), done, text)


def _describe(name: str, args: object) -> str:
    from spec.yaml_source import YMap, YScalar

    if not isinstance(args, YMap):
        return name
    parts = [f"{k.value}={v.value}" for k, v in args.items if isinstance(v, YScalar)]
    return f"{name}({', '.join(parts)})"
