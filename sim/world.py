"""A simulated world as pure data: the room, furniture, books, landmarks, obstacles, the target.

A :class:`World` is what a world file says (see ``docs/world-format.md``); it holds more than the
robot is told (hidden obstacles, which shelf holds the target). Derived geometry that the model
builder, the known map and the ground truth must agree on (book poses, stand poses, shelf boards)
is computed here, once.

Shelf frame: origin on the floor at the centre of the footprint, local x out of the shelf front
(``yaw`` is the direction the front faces), local y along the width. Books stand upright with
their spine facing local +x, listed left to right as seen by someone facing the shelf (that is,
from local -y to +y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

from primitives.world_map import Pose2D

__all__ = [
    "BOARD_THICKNESS",
    "SIDE_THICKNESS",
    "BookOffset",
    "BookPlacement",
    "BookSpec",
    "DeskSpec",
    "DockSpec",
    "HingedDoorSpec",
    "DoorSpec",
    "LandmarkSpec",
    "ObstacleSpec",
    "RoomSpec",
    "ShelfSpec",
    "Wall",
    "World",
    "DESK_BOOK_INSET",
    "book_placements",
    "desk_book_placements",
    "desk_stand",
    "dock_pose",
    "home_slot",
    "landmark_pose",
    "shelf_inner_width",
    "shelf_stand",
    "to_world",
]

Wall = Literal["north", "south", "east", "west"]
Pattern = Literal["plain", "bands", "stripes", "dots", "split", "chevron"]

BOARD_THICKNESS = 0.02
SIDE_THICKNESS = 0.02


@dataclass(frozen=True, slots=True)
class RoomSpec:
    xmin: float
    ymin: float
    xmax: float
    ymax: float
    wall_height: float
    wall_thickness: float


@dataclass(frozen=True, slots=True)
class DoorSpec:
    """An opening in a wall: ``center`` is the coordinate along the wall (x for north/south)."""

    wall: Wall
    center: float
    width: float


@dataclass(frozen=True, slots=True)
class BookSpec:
    """A catalogue entry: what the book looks like and how big and heavy it is (SI units)."""

    id: str
    title: str
    colour: tuple[int, int, int]
    accent: tuple[int, int, int]
    pattern: Pattern
    thickness: float
    depth: float
    height: float
    mass: float


@dataclass(frozen=True, slots=True)
class ShelfSpec:
    """A bookcase; ``boards`` are the heights of the top surfaces books stand on."""

    name: str
    x: float
    y: float
    yaw: float
    width: float
    depth: float
    height: float
    boards: tuple[float, ...]
    rows: tuple[tuple[str, ...], ...]
    stand_distance: float


@dataclass(frozen=True, slots=True)
class DeskSpec:
    """The goal desk; ``yaw`` is the direction its front (where the robot stands) faces."""

    name: str
    x: float
    y: float
    yaw: float
    width: float
    depth: float
    height: float
    stand_distance: float


@dataclass(frozen=True, slots=True)
class LandmarkSpec:
    """An ArUco marker (DICT_4X4_50) on the inner face of a wall; ``along`` is x or y on it."""

    name: str
    wall: Wall
    along: float
    z: float
    marker_id: int
    size: float


@dataclass(frozen=True, slots=True)
class DockSpec:
    """A charging dock: a floor plate ``distance`` m in front of landmark ``landmark`` (on its
    normal); the robot is docked when its base centre is on the plate's centre, facing the
    landmark (issue 13)."""

    name: str
    landmark: str
    distance: float


@dataclass(frozen=True, slots=True)
class HingedDoorSpec:
    """A door panel on a vertical hinge joint with a closing spring, in a doorway centred at
    (``x``, ``y``); ``yaw`` is the direction of passage (from side A to side B, the way it
    opens). ``hinge`` is the side of the hinge as seen walking through it (``left``/``right``).
    The walls beside the doorway are ordinary obstacles. ``approach`` is how far in front of
    and behind the doorway the places ``NAME_front`` / ``NAME_back`` lie (issue 13)."""

    name: str
    x: float
    y: float
    yaw: float
    width: float
    hinge: Literal["left", "right"]
    stiffness: float      # N·m/rad, towards closed
    damping: float        # N·m·s/rad
    approach: float
    locked: bool = False  # a locked door opens by a few millimetres only

    def front(self) -> Pose2D:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(self.x - self.approach * c, self.y - self.approach * s, self.yaw)

    def back(self) -> Pose2D:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(self.x + self.approach * c, self.y + self.approach * s, self.yaw)


@dataclass(frozen=True, slots=True)
class ObstacleSpec:
    """A box on the floor. ``hidden`` ones are not in the robot's map; ``present: false`` ones
    are parked out of the world until a fault moves them in."""

    name: str
    x: float
    y: float
    yaw: float
    half_x: float
    half_y: float
    height: float
    hidden: bool
    present: bool


@dataclass(frozen=True, slots=True)
class BookOffset:
    """A book standing off its nominal slot: ``along`` metres deeper into the shelf (negative:
    sticking out), ``across`` metres along the shelf's +y (to the right as seen facing it, the
    direction rows are listed in), turned by ``yaw`` radians about the vertical. Worlds made by
    :mod:`sim.world_variants` carry these; world files do not."""

    book: str
    along: float = 0.0
    across: float = 0.0
    yaw: float = 0.0


@dataclass(frozen=True, slots=True)
class World:
    """Everything a world file says. ``shelves`` keep file order: the order the mission tries."""

    name: str
    source: Path
    room: RoomSpec
    doors: tuple[DoorSpec, ...]
    start: Pose2D
    desk: DeskSpec
    shelves: tuple[ShelfSpec, ...]
    catalogue: tuple[BookSpec, ...]
    target: str
    landmarks: tuple[LandmarkSpec, ...]
    obstacles: tuple[ObstacleSpec, ...]
    book_gap: float
    seed: int
    offsets: tuple[BookOffset, ...] = ()
    places: tuple[tuple[str, Pose2D], ...] = ()   # named poses (issue 13), for bindings
    docks: tuple[DockSpec, ...] = ()               # charging docks (issue 13)
    hinged_doors: tuple[HingedDoorSpec, ...] = ()  # doors on a hinge with a spring (issue 13)
    #: books that start standing on the desk instead of in their slot, whose slot stays an
    #: empty gap: where a returned book goes (issue 13's book_return)
    desk_books: tuple[str, ...] = ()

    def book(self, book_id: str) -> BookSpec:
        """The catalogue entry of ``book_id``; KeyError if there is none."""
        for b in self.catalogue:
            if b.id == book_id:
                return b
        raise KeyError(book_id)

    def shelf(self, name: str) -> ShelfSpec:
        for s in self.shelves:
            if s.name == name:
                return s
        raise KeyError(name)

    def target_shelf(self) -> str | None:
        """Name of the shelf holding the target in the world file, None if no shelf does."""
        for s in self.shelves:
            if any(self.target in row for row in s.rows):
                return s.name
        return None


@dataclass(frozen=True, slots=True)
class BookPlacement:
    """Where a book starts: its centre in the world and the yaw of its spine normal."""

    book: BookSpec
    shelf: str
    board: int
    slot: int
    x: float
    y: float
    z: float
    yaw: float


def to_world(x0: float, y0: float, yaw: float, lx: float, ly: float) -> tuple[float, float]:
    """A point given in a frame at (x0, y0, yaw) expressed in the world frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    return x0 + c * lx - s * ly, y0 + s * lx + c * ly


def shelf_inner_width(shelf: ShelfSpec) -> float:
    return shelf.width - 2.0 * SIDE_THICKNESS


#: A book on the desk stands with its spine this far in from the desk's front edge (m).
DESK_BOOK_INSET = 0.05


def desk_book_placements(world: World) -> tuple[BookPlacement, ...]:
    """The world's ``desk_books``: upright on the desk, spines toward its front
    :data:`DESK_BOOK_INSET` in, side by side ``book_gap`` apart, centred on the desk (shelf
    ``""``, board and slot -1)."""
    books = [world.book(b) for b in world.desk_books]
    total = sum(b.thickness for b in books) + world.book_gap * max(0, len(books) - 1)
    d = world.desk
    ly = -total / 2.0
    out: list[BookPlacement] = []
    for b in books:
        cx = d.depth / 2.0 - DESK_BOOK_INSET - b.depth / 2.0
        wx, wy = to_world(d.x, d.y, d.yaw, cx, ly + b.thickness / 2.0)
        out.append(BookPlacement(b, "", -1, -1, wx, wy, d.height + b.height / 2.0, d.yaw))
        ly += b.thickness + world.book_gap
    return tuple(out)


def book_placements(world: World) -> tuple[BookPlacement, ...]:
    """Every book's starting pose: on a shelf, spines flush with the shelf front, ``book_gap``
    apart, the row centred on the board, then moved by the world's :class:`BookOffset` if it
    has one; a desk book's slot is left empty and the book stands on the desk
    (:func:`desk_book_placements`)."""
    offsets = {o.book: o for o in world.offsets}
    on_desk = set(world.desk_books)
    out: list[BookPlacement] = []
    for shelf in world.shelves:
        for board, row in enumerate(shelf.rows):
            books = [world.book(b) for b in row]
            total = sum(b.thickness for b in books) + world.book_gap * max(0, len(books) - 1)
            ly = -total / 2.0
            for slot, b in enumerate(books):
                cy = ly + b.thickness / 2.0
                cx = shelf.depth / 2.0 - 0.01 - b.depth / 2.0
                off = offsets.get(b.id)
                dyaw = 0.0
                if off is not None:
                    cx, cy, dyaw = cx - off.along, cy + off.across, off.yaw
                wx, wy = to_world(shelf.x, shelf.y, shelf.yaw, cx, cy)
                z = shelf.boards[board] + b.height / 2.0
                if b.id not in on_desk:
                    out.append(BookPlacement(b, shelf.name, board, slot, wx, wy, z,
                                             shelf.yaw + dyaw))
                ly += b.thickness + world.book_gap
    return tuple(out) + desk_book_placements(world)


def home_slot(world: World, book_id: str) -> BookPlacement:
    """Where ``book_id`` stands on its shelf in the world file (for a desk book: the gap it
    goes back to). KeyError if no shelf row lists it."""
    plain = replace(world, desk_books=(), offsets=())
    for p in book_placements(plain):
        if p.book.id == book_id:
            return p
    raise KeyError(book_id)


def shelf_stand(shelf: ShelfSpec) -> Pose2D:
    """The base pose in front of ``shelf``, facing it, from which the arm can scan it."""
    x, y = to_world(shelf.x, shelf.y, shelf.yaw, shelf.depth / 2.0 + shelf.stand_distance, 0.0)
    return Pose2D(x, y, _wrap(shelf.yaw + math.pi))


def desk_stand(desk: DeskSpec) -> Pose2D:
    x, y = to_world(desk.x, desk.y, desk.yaw, desk.depth / 2.0 + desk.stand_distance, 0.0)
    return Pose2D(x, y, _wrap(desk.yaw + math.pi))


def landmark_pose(room: RoomSpec, lm: LandmarkSpec) -> tuple[float, float, float, float]:
    """(x, y, z, normal_yaw) of a landmark's centre on the inner face of its wall."""
    if lm.wall == "north":
        return lm.along, room.ymax, lm.z, -math.pi / 2.0
    if lm.wall == "south":
        return lm.along, room.ymin, lm.z, math.pi / 2.0
    if lm.wall == "east":
        return room.xmax, lm.along, lm.z, math.pi
    return room.xmin, lm.along, lm.z, 0.0


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def dock_pose(world: World, dock: DockSpec) -> Pose2D:
    """The base pose on ``dock``: on its landmark's normal, facing the landmark."""
    lm = next(m for m in world.landmarks if m.name == dock.landmark)
    x, y, _, normal = landmark_pose(world.room, lm)
    return Pose2D(x + dock.distance * math.cos(normal), y + dock.distance * math.sin(normal),
                  _wrap(normal + math.pi))
