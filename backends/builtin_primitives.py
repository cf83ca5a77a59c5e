"""The built-in primitive implementations a binding can name, built on one shared kit.

A :class:`Kit` holds what the built-ins share in one run: the Robot interface, the known map,
its RGVG and one :class:`~primitives.navigation.move_to.MoveTo` (so obstacles seen on one leg
are in the next plan), the target's catalogue entry, and the per-shelf SEARCH/APPROACH
instances (APPROACH starts from its shelf's last SEARCH estimate; PICK_OUT grasps ahead of the
hand at APPROACH's standoff; RELEASE lets go of what PICK_OUT holds). Every built-in gets
only the Robot interface and the map — never ground truth.

=================  ===========================================================================
name               what it runs
=================  ===========================================================================
``move_to``        MOVE_TO(param): RGVG path + tracking + landmark correction + obstacle watch;
                   ``TARGET_POS`` is the shelf the knowledge says (``shelf`` or
                   ``shelves_left``), ``GOAL`` the desk, ``START`` the start
``shelf_search``   scan that shelf with the hand camera for the target (template matching);
                   reports ``located``
``shelf_approach`` visual servo of the hand to the spine SEARCH located
``pick_out``       finger playback on the book ahead of the hand
``release``        the taught motion that sets down what ``pick_out`` holds (by touch: no
                   surface within the band below the taught height is a Fail)
``let_go``         the same motion opening the hand at the bottom of the lowering whether or
                   not a surface bears the book: the put-down a safe give-up routes to
``pick_up``        PICK_UP(param): square up to the book the world has on the desk, take it as
                   PICK_OUT does (reach, grasp, carry posture), once the hand camera has
                   matched its spine to the catalogue's
``place``          PLACE(param): square up to the book's slot on its shelf (the world file's
                   row: the map), push the held book in, let go once the board bears it
``dock``           DOCK(param): onto the world's dock ``param`` (lower-cased), on odometry fixed
                   by the dock's wall marker in the base camera; reports the alignment

``pass_door``      PASS_DOOR(param): push through the world's hinged door ``param`` from its
                   ``_front`` place to its ``_back`` place (the spring closes it behind)
=================  ===========================================================================

MOVE_TO also takes a world place, dock, or a hinged door's ``NAME_front`` / ``NAME_back`` as
its parameter (``MOVE_TO(DOCK_FRONT)``, ``MOVE_TO(DOOR_1_FRONT)``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

from primitives.base import ActionPrimitive, Call
from primitives.manipulation.approach import Approach, ApproachConfig
from primitives.manipulation.base_square import SpineInWorld
from primitives.manipulation.motion_player import BookEstimate
from primitives.manipulation.pick_out import PickOut, estimate_ahead
from primitives.manipulation.pick_up import PickUp
from primitives.manipulation.place import PlaceInGap
from primitives.manipulation.release import Release
from primitives.manipulation.spine_check import SpineCheck
from primitives.navigation.dock import Dock, DockTarget
from primitives.navigation.map_geometry import MapGeometry
from primitives.navigation.move_params import footprint_radius
from primitives.navigation.move_targets import MoveTargets
from primitives.navigation.move_to import MoveTo
from primitives.navigation.pass_door import DoorPassage, PassDoor
from primitives.navigation.rgvg import build_rgvg
from primitives.perception.search import Search, SearchConfig
from primitives.robot import Robot
from primitives.world_map import Pose2D, Shelf, WorldMap
from sim.appearance import AppearanceGap
from sim.known_map import CatalogueEntry, catalogue_entry
from sim.world import BookPlacement, World, desk_book_placements, dock_pose, home_slot
from spec.expr import Value

__all__ = ["BUILTINS", "Builtin", "Kit", "NamedTargets"]

Chooser = Callable[[Call], ActionPrimitive]


class Kit:
    """What the built-ins of one run share (see the module docstring)."""

    def __init__(self, robot: Robot, world_map: WorldMap, world: World,
                 keep_views: bool = True,
                 objects: tuple[tuple[str, str, str | None], ...] = (),
                 appearance: AppearanceGap | None = None, seed: int = 0) -> None:
        self.robot = robot
        self._appearance = (appearance, seed)  # the catalogue photos' gap (sim.appearance)
        self.world_map = world_map
        self._world = world    # for catalogue entries (what a book looks like), docks, doors
        #: param -> (book id, shelf name or None: the knowledge says)
        self.objects = {p: (world.target if b == "target" else b, s) for p, b, s in objects}
        base = MoveTargets.from_map(world_map)
        named = (tuple(world.places) + tuple((d.name, dock_pose(world, d)) for d in world.docks)
                 + tuple((s.name, s.stand) for s in world_map.shelves)
                 + tuple(p for d in world.hinged_doors
                         for p in ((f"{d.name}_front", d.front()), (f"{d.name}_back", d.back()))))
        self.targets = NamedTargets(base.start, base.goal, base.shelves, base.shelf_names, named)
        rgvg = build_rgvg(world_map, robot_radius=footprint_radius(robot.description))
        self.move = MoveTo(robot, rgvg, self.targets)
        self.search_cfg = SearchConfig(keep_views=keep_views)
        self.approach_cfg = ApproachConfig()
        self._searches: dict[tuple[str, str], Search] = {}
        self._approaches: dict[tuple[str, str], Approach] = {}
        self._entries: dict[str, CatalogueEntry] = {}
        self._picks: dict[str, PickOut] = {}
        self._releases: dict[tuple[int, bool], Release] = {}
        self._pick_ups: dict[str, PickUp] = {}
        self._places: dict[str, PlaceInGap] = {}

    @cached_property
    def dock(self) -> Dock:
        """DOCK over the world's docks (pose and landmark: what the map says)."""
        marks = {lm.name: lm for lm in self.world_map.landmarks}
        docks = {d.name: DockTarget(d.name, dock_pose(self._world, d), marks[d.landmark])
                 for d in self._world.docks}
        return Dock(self.robot, docks)

    @cached_property
    def pass_door(self) -> PassDoor:
        """PASS_DOOR over the world's hinged doors (where they are: what the map says)."""
        return PassDoor(self.robot, {d.name: DoorPassage(d.name, d.front(), d.back())
                                     for d in self._world.hinged_doors},
                        self.world_map.landmarks, MapGeometry.from_map(self.world_map))

    def book_for(self, call: Call) -> str:
        """The book ``call`` is about: the binding's ``objects`` by param, else the target."""
        got = self.objects.get(call.param or "")
        return got[0] if got is not None else self._world.target

    def entry_for(self, call: Call) -> CatalogueEntry:
        book = self.book_for(call)
        if book not in self._entries:
            self._entries[book] = catalogue_entry(self._world, book, *self._appearance)
        return self._entries[book]

    def shelf_for(self, call: Call) -> Shelf:
        got = self.objects.get(call.param or "")
        if got is not None and got[1] is not None:
            return next(s for s in self.world_map.shelves if s.name == got[1])
        return self.world_map.shelves[self.targets.shelf_index(call.knowledge)]

    def search_for(self, call: Call) -> Search:
        shelf, entry = self.shelf_for(call), self.entry_for(call)
        key = (shelf.name, entry.id)
        s = self._searches.get(key)
        if s is None:
            s = self._searches[key] = Search(self.robot, shelf, entry.image,
                                             (entry.thickness, entry.height), self.search_cfg)
        return s

    def approach_for(self, call: Call) -> Approach:
        shelf, entry = self.shelf_for(call), self.entry_for(call)
        key = (shelf.name, entry.id)
        a = self._approaches.get(key)
        if a is None:
            search = self.search_for(call)
            a = self._approaches[key] = Approach(
                self.robot, shelf, entry.image, (entry.thickness, entry.height),
                lambda: search.estimate, self.approach_cfg)
        return a

    def pick_for(self, call: Call) -> PickOut:
        entry = self.entry_for(call)
        p = self._picks.get(entry.id)
        if p is None:
            def ahead() -> BookEstimate:
                """PICK_OUT's book: straight ahead of the hand at APPROACH's standoff."""
                return estimate_ahead(self.robot.description, self.robot.arm_state().positions,
                                      entry.thickness, entry.height,
                                      standoff=self.approach_cfg.standoff_m)
            p = self._picks[entry.id] = PickOut(self.robot, ahead)
        return p

    def release_for(self, call: Call, *, require_landing: bool = True) -> Release:
        pick = self.pick_for(call)
        key = (id(pick), require_landing)
        r = self._releases.get(key)
        if r is None:
            r = self._releases[key] = Release(self.robot, lambda: pick.held,
                                              monitor=pick.grasp_monitor,
                                              require_landing=require_landing)
        return r

    def let_go_for(self, call: Call) -> Release:
        return self.release_for(call, require_landing=False)


    def pick_up_for(self, call: Call) -> PickUp:
        """PICK_UP of the call's book where the world file has it on the desk (none there:
        PICK_UP fails, saying so), checked on the hand camera against the book's catalogue
        spine before the grasp."""
        book = self.book_for(call)
        p = self._pick_ups.get(book)
        if p is None:
            on_desk = [q for q in desk_book_placements(self._world) if q.book.id == book]
            entry = self.entry_for(call)
            p = self._pick_ups[book] = PickUp(
                self.robot, _spine(on_desk[0], self._world) if on_desk else None,
                check=SpineCheck(entry.image, (entry.thickness, entry.height)))
        return p

    def place_for(self, call: Call) -> PlaceInGap:
        """PLACE of the call's book into its slot (the world file's row), holding it with the
        grasp monitor of whatever took it (PICK_UP or PICK_OUT)."""
        book = self.book_for(call)
        p = self._places.get(book)
        if p is None:
            taker: PickOut | None = self._pick_ups.get(book) or self._picks.get(book)
            try:
                gap: SpineInWorld | None = _spine(home_slot(self._world, book), self._world)
            except KeyError:
                gap = None
            p = self._places[book] = PlaceInGap(
                self.robot, gap, monitor=taker.grasp_monitor if taker is not None else None)
        return p


def _spine(p: BookPlacement, world: World) -> SpineInWorld:
    """The spine of a book placed at ``p`` (the centre of its outward face)."""
    b = p.book
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    return SpineInWorld((p.x + c * b.depth / 2, p.y + s * b.depth / 2, p.z), p.yaw,
                        b.thickness, b.height, world.book_gap)


@dataclass(frozen=True, slots=True)
class NamedTargets(MoveTargets):
    """MOVE_TO's targets, plus the world's named places and docks: ``MOVE_TO(DOCK_FRONT)``
    drives to the place ``dock_front`` (the parameter, lower-cased)."""

    named: tuple[tuple[str, Pose2D], ...] = ()

    def resolve(self, param: str | None, knowledge: Mapping[str, Value]) -> Pose2D:
        poses = dict(self.named)
        if param is not None and param.lower() in poses:
            return poses[param.lower()]
        return MoveTargets.resolve(self, param, knowledge)

    def describe(self, param: str | None, knowledge: Mapping[str, Value]) -> str:
        if param is not None and param.lower() in dict(self.named):
            return param.lower()
        return MoveTargets.describe(self, param, knowledge)


@dataclass(frozen=True, slots=True)
class Builtin:
    """A built-in: how to get its primitive for a call, and what a forced Fail reports."""

    make: Callable[[Kit], Chooser]
    fail_knowledge: Mapping[str, Value] = field(default_factory=dict)


#: Built-in implementations by the name a binding uses.
BUILTINS: Mapping[str, Builtin] = {
    "move_to": Builtin(lambda k: lambda c: k.move),
    "shelf_search": Builtin(lambda k: k.search_for, {"located": False}),
    "shelf_approach": Builtin(lambda k: k.approach_for),
    "pick_out": Builtin(lambda k: k.pick_for),
    "release": Builtin(lambda k: k.release_for),
    "let_go": Builtin(lambda k: k.let_go_for),
    "dock": Builtin(lambda k: lambda c: k.dock),
    "pass_door": Builtin(lambda k: lambda c: k.pass_door),
    "pick_up": Builtin(lambda k: k.pick_up_for),
    "place": Builtin(lambda k: k.place_for),
}
