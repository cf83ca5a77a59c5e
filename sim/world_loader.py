"""Read a world file (YAML) into a checked :class:`sim.world.World`.

The file is read with the project's safe, located YAML reader; every mistake is a
:class:`spec.errors.SpecError` that prints as ``file:line:col: field: message``. Besides types
and ranges, the loader checks what would otherwise surface as a strange simulation: books that do
not fit their board, furniture overlapping or outside the room, a stand pose inside furniture,
a landmark off its wall. The format is documented in ``docs/world-format.md``.
"""

from __future__ import annotations

import math
from pathlib import Path

from primitives.world_map import Box2D, Pose2D
from sim.world import (
    BOARD_THICKNESS,
    BookSpec,
    DeskSpec,
    DockSpec,
    DoorSpec,
    HingedDoorSpec,
    LandmarkSpec,
    ObstacleSpec,
    Pattern,
    RoomSpec,
    ShelfSpec,
    Wall,
    World,
    desk_stand,
    shelf_inner_width,
    shelf_stand,
)
from spec.errors import SpecError
from spec.yaml_fields import Fields, scalar_float, scalar_int, scalar_str
from spec.yaml_source import YNode, YScalar, YSeq, parse_yaml, read_yaml_file

__all__ = [
    "DEFAULT_WORLD", "ROBOT_CLEARANCE", "footprints", "load_world", "parse_world",
    "resolve_world_path",
    "shipped_worlds",
]

DEFAULT_WORLD = Path(__file__).resolve().parent / "worlds" / "office.yaml"
MAX_ROOM_SIDE_M = 40.0  # cap: a 40 m x 40 m room is an 800 x 800 RGVG grid, a 3200 px picture
ROBOT_CLEARANCE = 0.35  # half the robot's footprint diagonal-ish: stand poses need this much room

WALLS: tuple[str, ...] = ("north", "south", "east", "west")
PATTERNS: tuple[str, ...] = ("plain", "bands", "stripes", "dots", "split", "chevron")


def shipped_worlds() -> tuple[Path, ...]:
    """Every world file shipped in ``sim/worlds``."""
    return tuple(sorted((Path(__file__).resolve().parent / "worlds").glob("*.yaml")))


def resolve_world_path(arg: str | Path) -> Path:
    """The shipped world a bare name (``office``) names, else ``arg`` as a path.

    A path that does not exist is returned unchanged, so that loading it reports the missing
    file by name.
    """
    from spec.bundled import is_bare_name

    path = Path(arg)
    by_name = {p.stem: p for p in shipped_worlds()}
    if str(arg) in by_name and is_bare_name(str(arg)):  # ``office`` is the shipped world,
        return by_name[str(arg)]                       # ``./office`` a file of that name
    if path.exists():
        return path
    return by_name.get(str(arg), path)


def load_world(path: str | Path = DEFAULT_WORLD) -> World:
    """Read and check a world file.

    Raises:
        SpecError: the file is unreadable, not YAML, or not a valid world (located).
    """
    return _build(read_yaml_file(path), Path(path))


def parse_world(text: str, file: str = "<world>") -> World:
    """Like :func:`load_world` for text already in memory (``file`` names it in errors)."""
    return _build(parse_yaml(text, file), Path(file))


def _colour(node: YNode, path: str) -> tuple[int, int, int]:
    if isinstance(node, YScalar) and isinstance(node.value, str):
        s = node.value
        if len(s) == 7 and s[0] == "#":
            try:
                return int(s[1:3], 16), int(s[3:5], 16), int(s[5:7], 16)
            except ValueError:
                pass
        raise SpecError(node.loc, path, f"expected a colour '#rrggbb' or [r, g, b], got {s!r}")
    if isinstance(node, YSeq) and len(node.items) == 3:
        r, g, b = (scalar_int(x, f"{path}[{i}]", 0, 255) for i, x in enumerate(node.items))
        return r, g, b
    raise SpecError(node.loc, path, "expected a colour '#rrggbb' or [r, g, b]")


def _room(f: Fields) -> RoomSpec:
    room = RoomSpec(f.num("xmin"), f.num("ymin"), f.num("xmax"), f.num("ymax"),
                    f.num("wall_height", 2.4, lo=0.5, hi=10.0),
                    f.num("wall_thickness", 0.12, lo=0.02, hi=1.0))
    if room.xmax - room.xmin < 2.0:
        raise SpecError(f.loc_of("xmax").loc, f.sub("xmax"), "room must be at least 2 m wide")
    if room.ymax - room.ymin < 2.0:
        raise SpecError(f.loc_of("ymax").loc, f.sub("ymax"), "room must be at least 2 m deep")
    for key, span in (("xmax", room.xmax - room.xmin), ("ymax", room.ymax - room.ymin)):
        if span > MAX_ROOM_SIDE_M:  # the RGVG grid and the pictures grow with the area
            raise SpecError(f.loc_of(key).loc, f.sub(key), f"room side {span:g} m is larger "
                            f"than the {MAX_ROOM_SIDE_M:g} m aprim handles")
    f.finish()
    return room


def _wall_span(room: RoomSpec, wall: str) -> tuple[float, float]:
    return (room.xmin, room.xmax) if wall in ("north", "south") else (room.ymin, room.ymax)


def _door(f: Fields, room: RoomSpec) -> DoorSpec:
    wall: Wall = f.text("wall", choices=WALLS)  # type: ignore[assignment]
    center = f.num("center")
    width = f.num("width", positive=True)
    lo, hi = _wall_span(room, wall)
    if center - width / 2.0 < lo or center + width / 2.0 > hi:
        raise SpecError(f.loc_of("center").loc, f.sub("center"),
                        f"door does not fit on the {wall} wall ({lo:g}..{hi:g})")
    f.finish()
    return DoorSpec(wall, center, width)


def _pose(f: Fields) -> Pose2D:
    p = Pose2D(f.num("x"), f.num("y"), f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi))
    f.finish()
    return p


def _book(f: Fields) -> BookSpec:
    size = f.floats("size", 3, lo=0.005, hi=0.6)
    colour = _colour(f.need("colour"), f.sub("colour"))
    accent_node = f.raw("accent")
    accent = (240, 236, 220) if accent_node is None else _colour(accent_node, f.sub("accent"))
    pattern: Pattern = f.text("pattern", "plain", PATTERNS)  # type: ignore[assignment]
    b = BookSpec(f.text("id"), f.text("title"), colour, accent, pattern,
                 size[0], size[1], size[2], f.num("mass", 0.4, lo=0.05, hi=5.0))
    if b.thickness < 0.012:
        raise SpecError(f.loc_of("size").loc, f.sub("size[0]"),
                        "books thinner than 12 mm cannot be grasped or seen")
    f.finish()
    return b


def _shelf(f: Fields) -> ShelfSpec:
    name = f.text("name")
    boards_seq = f.seq("boards")
    boards = tuple(
        (_num(x, f"{f.sub('boards')}[{i}]")) for i, x in enumerate(boards_seq.items))
    rows_seq = f.seq("rows")
    rows: list[tuple[str, ...]] = []
    for i, r in enumerate(rows_seq.items):
        path = f"{f.sub('rows')}[{i}]"
        if not isinstance(r, YSeq):
            raise SpecError(r.loc, path, "expected a list of book ids")
        rows.append(tuple(scalar_str(x, f"{path}[{j}]") for j, x in enumerate(r.items)))
    shelf = ShelfSpec(
        name, f.num("x"), f.num("y"), f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi),
        f.num("width", lo=0.3, hi=4.0), f.num("depth", lo=0.15, hi=1.0),
        f.num("height", lo=0.3, hi=3.0), boards, tuple(rows),
        f.num("stand_distance", 0.75, lo=ROBOT_CLEARANCE, hi=3.0))
    if not boards:
        raise SpecError(boards_seq.loc, f.sub("boards"), "a shelf needs at least one board")
    prev = -1.0
    for i, h in enumerate(boards):
        if h <= prev + 0.05 or h >= shelf.height - 0.05:
            raise SpecError(boards_seq.items[i].loc, f"{f.sub('boards')}[{i}]",
                            "boards must rise by more than 5 cm and stay inside the shelf")
        prev = h
    if len(rows) > len(boards):
        raise SpecError(rows_seq.items[len(boards)].loc, f"{f.sub('rows')}[{len(boards)}]",
                        f"more rows than boards ({len(boards)})")
    f.finish()
    return shelf


def _num(node: YNode, path: str) -> float:
    return scalar_float(node, path, lo=0.0)


def _desk(f: Fields) -> DeskSpec:
    d = DeskSpec(f.text("name", "desk"), f.num("x"), f.num("y"),
                 f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi),
                 f.num("width", lo=0.4, hi=4.0), f.num("depth", lo=0.3, hi=2.0),
                 f.num("height", lo=0.4, hi=1.2),
                 f.num("stand_distance", 0.55, lo=ROBOT_CLEARANCE, hi=3.0))
    f.finish()
    return d


def _landmark(f: Fields, room: RoomSpec) -> LandmarkSpec:
    lm = LandmarkSpec(f.text("name"), f.text("wall", choices=WALLS),  # type: ignore[arg-type]
                      f.num("along"), f.num("z", lo=0.1, hi=room.wall_height),
                      f.integer("marker_id", lo=0, hi=49), f.num("size", 0.2, lo=0.05, hi=1.0))
    lo, hi = _wall_span(room, lm.wall)
    if lm.along - lm.size / 2 < lo or lm.along + lm.size / 2 > hi:
        raise SpecError(f.loc_of("along").loc, f.sub("along"),
                        f"landmark is off the {lm.wall} wall ({lo:g}..{hi:g})")
    if lm.z + lm.size / 2 > room.wall_height:
        raise SpecError(f.loc_of("z").loc, f.sub("z"), "landmark sticks out above the wall")
    f.finish()
    return lm


def _obstacle(f: Fields) -> ObstacleSpec:
    size = f.floats("size", 3, positive=True)
    o = ObstacleSpec(f.text("name"), f.num("x"), f.num("y"),
                     f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi),
                     size[0] / 2, size[1] / 2, size[2], f.flag("hidden", False),
                     f.flag("present", True))
    if not o.present and not o.hidden:
        raise SpecError(f.loc_of("present").loc, f.sub("present"),
                        "an obstacle in the map must be present (present: false needs hidden: true)")
    f.finish()
    return o


def _items(top: Fields, key: str, required: bool) -> list[tuple[Fields, YNode]]:
    seq = top.seq(key) if required else top.opt_seq(key)
    if seq is None:
        return []
    return [(Fields(n, f"{key}[{i}]"), n) for i, n in enumerate(seq.items)]


def _build(node: YNode, source: Path) -> World:
    top = Fields(node, "")
    name = top.text("name")
    seed = top.integer("seed", 0, lo=0)
    room = _room(Fields(top.need("room"), "room"))
    doors = tuple(_door(f, room) for f, _ in _items(top, "doors", False))
    start = _pose(Fields(top.need("start"), "start"))
    desk_f = Fields(top.need("desk"), "desk")
    desk = _desk(desk_f)
    book_gap = top.num("book_gap", 0.025, lo=0.0, hi=0.2)

    catalogue: list[BookSpec] = []
    cat_nodes: dict[str, YNode] = {}
    for f, n in _items(top, "catalogue", True):
        b = _book(f)
        if b.id in cat_nodes:
            raise SpecError(f.loc_of("id").loc, f.sub("id"), f"duplicate book id {b.id!r}")
        cat_nodes[b.id] = n
        catalogue.append(b)
    by_id = {b.id: b for b in catalogue}

    shelves: list[ShelfSpec] = []
    placed: set[str] = set()
    for f, _n in _items(top, "shelves", True):
        shelf = _shelf(f)
        if any(s.name == shelf.name for s in shelves):
            raise SpecError(f.loc_of("name").loc, f.sub("name"), f"duplicate shelf {shelf.name!r}")
        _check_rows(f, shelf, by_id, placed, book_gap)
        shelves.append(shelf)
    if not shelves:
        raise SpecError(top.loc_of("shelves").loc, "shelves", "a world needs at least one shelf")

    target_node = top.need("target")
    target = scalar_str(target_node, "target")
    if target not in by_id:
        raise SpecError(target_node.loc, "target", f"book {target!r} is not in the catalogue")

    landmarks: list[LandmarkSpec] = []
    for f, _ in _items(top, "landmarks", False):
        lm = _landmark(f, room)
        for other in landmarks:
            if other.marker_id == lm.marker_id:
                raise SpecError(f.loc_of("marker_id").loc, f.sub("marker_id"),
                                f"marker id {lm.marker_id} already used by {other.name!r}")
        landmarks.append(lm)
    obstacles = tuple(_obstacle(f) for f, _ in _items(top, "obstacles", False))
    seen_names: set[str] = set()
    for (f, _node), o in zip(_items(top, "obstacles", False), obstacles):
        if o.name in seen_names:
            raise SpecError(f.loc_of("name").loc, f.sub("name"),
                            f"a second obstacle named {o.name!r}")
        seen_names.add(o.name)
    places = _places(top, room, desk.name, tuple(s.name for s in shelves))
    docks = _docks(top, {lm.name for lm in landmarks}, {n for n, _ in places})
    hinged = _hinged_doors(top, room, {n for n, _ in places} | {d.name for d in docks})
    desk_books = _desk_books(top, placed)
    top.finish()

    world = World(name, source, room, doors, start, desk, tuple(shelves), tuple(catalogue),
                  target, tuple(landmarks), obstacles, book_gap, seed, places=places,
                  docks=docks, hinged_doors=hinged, desk_books=desk_books)
    _check_layout(world, top)
    return world


def _desk_books(top: Fields, placed: set[str]) -> tuple[str, ...]:
    """``desk_books: [ID, ...]``: books listed in a shelf row (their home slot, left empty)
    that start standing on the desk."""
    node = top.raw("desk_books")
    if node is None:
        return ()
    if not isinstance(node, YSeq):
        raise SpecError(node.loc, "desk_books", "expected a list of book ids")
    out: list[str] = []
    for k, item in enumerate(node.items):
        book = scalar_str(item, f"desk_books[{k}]")
        if book not in placed:
            raise SpecError(item.loc, f"desk_books[{k}]",
                            f"book {book!r} is in no shelf row (a desk book's slot is where "
                            f"it goes back to)")
        if book in out:
            raise SpecError(item.loc, f"desk_books[{k}]", f"book {book!r} is listed twice")
        out.append(book)
    return tuple(out)


def _places(top: Fields, room: RoomSpec, desk: str, shelves: tuple[str, ...]
            ) -> tuple[tuple[str, Pose2D], ...]:
    """``places:``: named robot poses a binding's ``robot_place`` may use (issue 13)."""
    taken = {"start", "desk", "shelves", desk, *shelves}
    out: list[tuple[str, Pose2D]] = []
    for f, _ in _items(top, "places", False):
        name = f.text("name")
        if name in taken:
            raise SpecError(f.loc_of("name").loc, f.sub("name"),
                            f"place name {name!r} is already a place of this world")
        taken.add(name)
        x = f.num("x", lo=room.xmin, hi=room.xmax)
        y = f.num("y", lo=room.ymin, hi=room.ymax)
        yaw = f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi)
        f.finish()
        out.append((name, Pose2D(x, y, yaw)))
    return tuple(out)


def _docks(top: Fields, landmarks: set[str], places: set[str]) -> tuple[DockSpec, ...]:
    """``docks:``: a floor plate in front of a landmark, facing it (issue 13)."""
    out: list[DockSpec] = []
    for f, _ in _items(top, "docks", False):
        name = f.text("name")
        if name in places or any(d.name == name for d in out):
            raise SpecError(f.loc_of("name").loc, f.sub("name"), f"duplicate place {name!r}")
        lm = f.text("landmark")
        if lm not in landmarks:
            raise SpecError(f.loc_of("landmark").loc, f.sub("landmark"),
                            f"no landmark {lm!r} in this world")
        out.append(DockSpec(name, lm, f.num("distance", lo=0.5, hi=5.0)))
        f.finish()
    return tuple(out)


def _hinged_doors(top: Fields, room: RoomSpec, taken: set[str]) -> tuple[HingedDoorSpec, ...]:
    """``hinged_doors:``: a panel on a hinge joint with a closing spring (issue 13)."""
    out: list[HingedDoorSpec] = []
    for f, _ in _items(top, "hinged_doors", False):
        name = f.text("name")
        for n in (name, f"{name}_front", f"{name}_back"):
            if n in taken:
                raise SpecError(f.loc_of("name").loc, f.sub("name"), f"duplicate place {n!r}")
        taken.update((name, f"{name}_front", f"{name}_back"))
        d = HingedDoorSpec(
            name, f.num("x", lo=room.xmin, hi=room.xmax), f.num("y", lo=room.ymin, hi=room.ymax),
            f.num("yaw", 0.0, lo=-2 * math.pi, hi=2 * math.pi), f.num("width", lo=0.7, hi=2.0),
            f.text("hinge", "left", choices=("left", "right")),  # type: ignore[arg-type]
            f.num("stiffness", 2.0, lo=0.0, hi=50.0), f.num("damping", 1.0, lo=0.0, hi=50.0),
            f.num("approach", 0.9, lo=0.5, hi=3.0), f.flag("locked", False))
        f.finish()
        out.append(d)
    return tuple(out)


def _check_rows(f: Fields, shelf: ShelfSpec, by_id: dict[str, BookSpec], placed: set[str],
                gap: float) -> None:
    rows_seq = f.seq("rows")
    for i, row in enumerate(shelf.rows):
        row_node = rows_seq.items[i]
        assert isinstance(row_node, YSeq)
        top = shelf.boards[i + 1] - BOARD_THICKNESS if i + 1 < len(shelf.boards) else shelf.height
        clearance = top - shelf.boards[i]
        width = 0.0
        for j, bid in enumerate(row):
            path = f"{f.sub('rows')}[{i}][{j}]"
            loc = row_node.items[j].loc
            if bid not in by_id:
                raise SpecError(loc, path, f"book {bid!r} is not in the catalogue")
            if bid in placed:
                raise SpecError(loc, path, f"book {bid!r} is already on a shelf")
            placed.add(bid)
            b = by_id[bid]
            if b.height > clearance - 0.08:
                raise SpecError(loc, path, f"book {bid!r} ({b.height:g} m) leaves less than "
                                f"8 cm for the hand under the board above ({clearance:g} m)")
            if b.depth > shelf.depth - 0.03:
                raise SpecError(loc, path, f"book {bid!r} is deeper than the shelf")
            width += b.thickness + (gap if j else 0.0)
        if width > shelf_inner_width(shelf) - 0.04:
            raise SpecError(row_node.loc, f"{f.sub('rows')}[{i}]",
                            f"books need {width:.3f} m but the board is "
                            f"{shelf_inner_width(shelf):.3f} m wide (2 cm margin each side)")


def footprints(world: World) -> list[tuple[str, Box2D]]:
    """Footprints of everything standing on the floor (shelves, desk, obstacles)."""
    out = [(f"shelves.{s.name}", Box2D(s.name, s.x, s.y, s.depth / 2, s.width / 2, s.yaw))
           for s in world.shelves]
    d = world.desk
    out.append(("desk", Box2D(d.name, d.x, d.y, d.depth / 2, d.width / 2, d.yaw)))
    out += [(f"obstacles.{o.name}", Box2D(o.name, o.x, o.y, o.half_x, o.half_y, o.yaw))
            for o in world.obstacles]
    return out


def _overlap(a: Box2D, b: Box2D) -> bool:
    """Separating-axis test for two oriented rectangles (touching counts as apart)."""
    ca, cb = a.corners(), b.corners()
    for box in (a, b):
        for ang in (box.yaw, box.yaw + math.pi / 2):
            ax, ay = math.cos(ang), math.sin(ang)
            pa = [x * ax + y * ay for x, y in ca]
            pb = [x * ax + y * ay for x, y in cb]
            if max(pa) <= min(pb) + 1e-9 or max(pb) <= min(pa) + 1e-9:
                return False
    return True


def _point_clearance(box: Box2D, x: float, y: float) -> float:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    lx = c * (x - box.cx) + s * (y - box.cy)
    ly = -s * (x - box.cx) + c * (y - box.cy)
    dx, dy = max(abs(lx) - box.half_x, 0.0), max(abs(ly) - box.half_y, 0.0)
    return math.hypot(dx, dy)


def _check_layout(world: World, top: Fields) -> None:
    r = world.room
    boxes = footprints(world)
    for path, box in boxes:
        for x, y in box.corners():
            if not (r.xmin <= x <= r.xmax and r.ymin <= y <= r.ymax):
                raise _at(top, path, "footprint reaches outside the room")
    for i, (pa, a) in enumerate(boxes):
        for pb, b in boxes[i + 1:]:
            if _overlap(a, b):
                raise _at(top, pb, f"footprint overlaps {pa}")
    stands = [(f"shelves.{s.name}", shelf_stand(s)) for s in world.shelves]
    stands.append(("desk", desk_stand(world.desk)))
    stands.append(("start", world.start))
    for path, p in stands:
        m = ROBOT_CLEARANCE
        if not (r.xmin + m <= p.x <= r.xmax - m and r.ymin + m <= p.y <= r.ymax - m):
            raise _at(top, path, f"robot pose ({p.x:.2f}, {p.y:.2f}) is too close to a wall")
        for other_path, box in boxes:
            if other_path != path and _point_clearance(box, p.x, p.y) < m:
                raise _at(top, path, f"robot pose ({p.x:.2f}, {p.y:.2f}) is inside or too "
                          f"close to {other_path}")


def _at(top: Fields, path: str, message: str) -> SpecError:
    """A layout error located at the list item (or mapping) named by ``path``."""
    head, _, name = path.partition(".")
    node = top.node.get(head)
    if isinstance(node, YSeq):
        for i, item in enumerate(node.items):
            f = Fields(item, f"{head}[{i}]")
            n = f.node.get("name")
            if isinstance(n, YScalar) and n.value == name:
                return SpecError(item.loc, f"{head}[{i}]", message)
    if node is not None:
        return SpecError(node.loc, head, message)
    return SpecError(top.node.loc, head, message)
