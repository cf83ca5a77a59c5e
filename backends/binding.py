"""A binding: how a mission meets a robot, read from a YAML file beside the mission.

``book_fetch.yaml`` is bound by ``book_fetch.binding.yaml`` in the same folder (found by name),
or by the file given with ``--binding``. The format (docs/spec-format.md, "Bindings")::

    binding: book_fetch            # the mission it binds (must match the mission's name)
    world: office                  # the default world (optional)
    primitives:                    # action primitive -> implementation
      MOVE_TO: move_to             # a built-in (backends/builtin_primitives.py),
      DOCK: my_pkg.dock:Dock       # a module:Class reference, or
      WAVE: wave                   # an entry point of the group ``aprim.primitives``
      SEARCH: {TARGET: shelf_search}   # per parameter, where it matters
    variables:                     # physical variable -> world predicate
      at: {robot_place: {places: {start: start, shelf: shelves, goal: desk}}}
      holding: {holding: {object: target}}
    knowledge:                     # what the Call hands each primitive (default: all)
      MOVE_TO: [shelves_left]
    done:                          # the world's evidence that GOAL means the task was done
      - {on_surface: {object: target, surface: desk}}
    campaign: {horizon: 90}        # sim campaigns draw fault times in [0, horizon] s

:func:`load_binding` reads the file (located errors); :func:`check_binding` checks it against
the mission: every action primitive has an implementation, every physical variable a
predicate, every name is one the mission has. Predicates and references are checked by
:mod:`backends.world_predicates` and :mod:`backends.plugins` (against the world, by import).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from spec.errors import Location, SpecError
from spec.model import Mission, RowKind
from spec.yaml_fields import as_map, scalar_float, scalar_str
from spec.yaml_source import YMap, YNode, YScalar, YSeq, read_yaml_file

__all__ = ["Binding", "ImplRef", "PredicateRef", "binding_path_for", "check_binding",
           "load_binding"]

_FIELDS = ("binding", "world", "primitives", "variables", "knowledge", "done", "campaign",
           "objects")


@dataclass(frozen=True, slots=True)
class ImplRef:
    """One implementation reference: ``primitive`` (and ``param``, None for any) → ``ref``."""

    primitive: str
    param: str | None
    ref: str
    loc: Location
    path: str


@dataclass(frozen=True, slots=True)
class PredicateRef:
    """A world predicate by name with its arguments (kept as YAML nodes, for located errors)."""

    name: str
    args: YMap | None
    loc: Location
    path: str

    def arg(self, key: str) -> YNode | None:
        return None if self.args is None else self.args.get(key)


@dataclass(frozen=True, slots=True)
class Binding:
    mission: str
    source: Path
    loc: Location
    world: str | None
    implementations: tuple[ImplRef, ...]
    variables: tuple[tuple[str, PredicateRef], ...]
    knowledge: tuple[tuple[str, tuple[str, ...]], ...]
    done: tuple[PredicateRef, ...]
    horizon: float | None = None   # campaign.horizon: simulated seconds of a nominal run
    #: objects: param -> (book id or "target", shelf name or None) — what the book built-ins
    #: look for and where, by parameter (``SEARCH(SECOND)``); default: TARGET -> the target
    objects: tuple[tuple[str, str, str | None, Location], ...] = ()

    def implementation(self, primitive: str, param: str | None) -> ImplRef | None:
        """The reference for ``primitive(param)``: the per-param one, else the default."""
        exact = [r for r in self.implementations if r.primitive == primitive and r.param == param]
        if exact:
            return exact[0]
        default = [r for r in self.implementations if r.primitive == primitive and r.param is None]
        return default[0] if default else None

    def predicate(self, variable: str) -> PredicateRef | None:
        return dict(self.variables).get(variable)

    def world_arg(self) -> str | None:
        """``world:`` as a path when it names a file beside the binding, else as written (a
        shipped world's name, or a path from the working directory)."""
        if self.world is None:
            return None
        beside = self.source.parent / self.world
        return str(beside) if beside.is_file() else self.world

    def knowledge_for(self, primitive: str) -> tuple[str, ...] | None:
        return dict(self.knowledge).get(primitive)


def binding_path_for(mission_path: Path) -> Path:
    """``dir/name.yaml`` → ``dir/name.binding.yaml`` (the binding found by name)."""
    name = mission_path.name
    stem = name[: -len(".yaml")] if name.endswith(".yaml") else mission_path.stem
    return mission_path.with_name(f"{stem}.binding.yaml")


def _err(node: YNode | Location, path: str, message: str) -> SpecError:
    return SpecError(node if isinstance(node, Location) else node.loc, path, message)


def _text(node: YNode, path: str) -> str:
    return scalar_str(node, path, what="a name")


def _predicate(node: YNode, path: str) -> PredicateRef:
    m = as_map(node, path)
    if len(m.items) != 1:
        raise _err(m, path, "expected one predicate: {name: {arguments}}")
    key, args = m.items[0]
    name = _text(key, path)
    if isinstance(args, YScalar) and args.value is None:
        return PredicateRef(name, None, key.loc, f"{path}.{name}")
    return PredicateRef(name, as_map(args, f"{path}.{name}"), key.loc, f"{path}.{name}")


def load_binding(path: str | Path) -> Binding:
    """Read a binding file; raises :class:`SpecError` (located) on any problem with it."""
    root = as_map(read_yaml_file(path), "")
    for k, _ in root.items:
        if k.value not in _FIELDS:
            raise _err(k, str(k.value), f"unknown field (expected one of: {', '.join(_FIELDS)})")
    mission_node = root.get("binding")
    if mission_node is None:
        raise _err(root, "binding", "missing required field (the mission's name)")
    mission = _text(mission_node, "binding")
    world_node = root.get("world")
    world = None if world_node is None else _text(world_node, "world")
    impls: list[ImplRef] = []
    prims = root.get("primitives")
    if prims is not None:
        for k, v in as_map(prims, "primitives").items:
            prim = _text(k, "primitives")
            p = f"primitives.{prim}"
            if isinstance(v, YMap):
                for pk, pv in v.items:
                    param = _text(pk, p)
                    impls.append(ImplRef(prim, None if param == "any" else param,
                                         _text(pv, f"{p}.{param}"), pv.loc, f"{p}.{param}"))
            else:
                impls.append(ImplRef(prim, None, _text(v, p), v.loc, p))
    variables: list[tuple[str, PredicateRef]] = []
    vs = root.get("variables")
    if vs is not None:
        for k, v in as_map(vs, "variables").items:
            name = _text(k, "variables")
            variables.append((name, _predicate(v, f"variables.{name}")))
    knowledge: list[tuple[str, tuple[str, ...]]] = []
    kn = root.get("knowledge")
    if kn is not None:
        for k, v in as_map(kn, "knowledge").items:
            prim = _text(k, "knowledge")
            if not isinstance(v, YSeq):
                raise _err(v, f"knowledge.{prim}", "expected a list of knowledge variables")
            knowledge.append((prim, tuple(_text(x, f"knowledge.{prim}[{i}]")
                                          for i, x in enumerate(v.items))))
    done: list[PredicateRef] = []
    dn = root.get("done")
    if dn is not None:
        items = dn.items if isinstance(dn, YSeq) else (dn,)
        done = [_predicate(x, f"done[{i}]") for i, x in enumerate(items)]
    horizon = None
    camp = root.get("campaign")
    if camp is not None:
        cm = as_map(camp, "campaign")
        for k, v in cm.items:
            if k.value != "horizon":
                raise _err(k, f"campaign.{k.value}", "unknown field (expected: horizon)")
            horizon = scalar_float(v, "campaign.horizon")
            if not 0 < horizon <= 3600:
                raise _err(v, "campaign.horizon", "expected seconds in (0, 3600]")
    objects: list[tuple[str, str, str | None, Location]] = []
    ob = root.get("objects")
    if ob is not None:
        for k, v in as_map(ob, "objects").items:
            param = _text(k, "objects")
            vm = as_map(v, f"objects.{param}")
            for kk, _ in vm.items:
                if kk.value not in ("book", "shelf"):
                    raise _err(kk, f"objects.{param}.{kk.value}", "unknown field (expected: "
                               "book, shelf)")
            book_node = vm.get("book")
            if book_node is None:
                raise _err(vm, f"objects.{param}.book", "missing required field")
            shelf_node = vm.get("shelf")
            objects.append((param, _text(book_node, f"objects.{param}.book"),
                            None if shelf_node is None else
                            _text(shelf_node, f"objects.{param}.shelf"), k.loc))
    return Binding(mission, Path(path), root.loc, world, tuple(impls), tuple(variables),
                   tuple(knowledge), tuple(done), horizon, tuple(objects))


def check_binding(binding: Binding, mission: Mission) -> None:
    """Check ``binding`` against ``mission`` (names only; predicates and imports elsewhere).

    Raises :class:`SpecError` at the first problem: a binding of another mission, an action
    primitive (row) with no implementation, an implementation of a primitive the mission does
    not use, a physical variable without a predicate, a predicate for a variable the mission
    lacks or that is knowledge, a knowledge list naming something that is not knowledge.
    """
    if binding.mission != mission.name:
        raise _err(binding.loc, "binding",
                   f"this binding is for mission '{binding.mission}', not '{mission.name}'")
    used = {r.primitive for r in mission.rows if r.kind is RowKind.ACTION}
    for i, row in enumerate(mission.rows):
        if row.kind is not RowKind.ACTION:
            continue
        if binding.implementation(row.primitive, row.param) is None:
            label = f"{row.primitive}({row.param})" if row.param else row.primitive
            raise SpecError(row.loc_of("primitive"), f"rows[{i}].primitive",
                            f"no implementation of primitive {label} in the binding "
                            f"{binding.source.name} (add it under 'primitives:')")
    for ref in binding.implementations:
        if ref.primitive not in used:
            raise _err(ref.loc, ref.path, f"the mission has no action primitive "
                       f"'{ref.primitive}' (it has: {', '.join(sorted(used)) or 'none'})")
    names = {v.name: v for v in mission.variables}
    for name, pred in binding.variables:
        var = names.get(name)
        if var is None:
            raise _err(pred.loc, f"variables.{name}", f"the mission has no variable '{name}'")
        if not var.physical:
            raise _err(pred.loc, f"variables.{name}", f"'{name}' is a knowledge variable: "
                       "the decision program keeps it, no predicate reads it from the world")
    bound = dict(binding.variables)
    for var in mission.physical:
        if var.name not in bound:
            raise SpecError(var.loc, f"vars.{var.name}",
                            f"physical variable '{var.name}' has no world predicate in the "
                            f"binding {binding.source.name} (add it under 'variables:')")
    for prim, wanted in binding.knowledge:
        if prim not in used:
            raise _err(binding.loc, f"knowledge.{prim}",
                       f"the mission has no action primitive '{prim}'")
        for w in wanted:
            var = names.get(w)
            if var is None or var.physical:
                raise _err(binding.loc, f"knowledge.{prim}",
                           f"'{w}' is not a knowledge variable of the mission")
