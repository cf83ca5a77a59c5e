"""World predicates: how the monitor reads a physical variable from the simulated world.

Each predicate works on any world file; the binding names it with its arguments, and
:func:`compile_predicate` checks it against the variable and the world at load time (a located
:class:`SpecError`, nothing run) and returns the reader the monitor calls with ground truth.

==============  ==========================================  ==================================
predicate       arguments                                   value
==============  ==========================================  ==================================
robot_place     ``places: {value: PLACE or [PLACE, ...]}``,  enum: the first value whose place
                ``otherwise: NAME`` (default elsewhere),     the base is at (within 15 cm and
                ``frontage: BOOL`` (default true)            0.35 rad); else ``otherwise``
holding         ``object: OBJECT``                           bool: held in the hand, off every
                                                             shelf, the floor and the desk
near            ``object: OBJECT``                           bool: the hand at its pre-grasp
on_surface      ``object: OBJECT``, ``surface: SURFACE``,    bool: resting there, untouched
                ``board: N`` (a shelf's board, optional)
hand_empty      (none)                                       bool: no finger touches a book
door_open       ``door: NAME``, ``angle_deg`` (default 10)   bool: the hinge opened further
arm_stowed      (none)                                       bool
module:function ``type: bool`` or ``values: [...]``          what the function returns
==============  ==========================================  ==================================

PLACE: ``start``, ``desk``, a shelf's name, ``shelves`` (any shelf), or a name from the world's
``places:`` or ``docks:``. OBJECT: ``target`` (the world's target) or a book id of the world. SURFACE:
``desk`` or a shelf's name. With ``frontage`` a shelf place covers the shelf's whole frontage
(APPROACH slides the base along the shelf). ``otherwise`` may lie outside the variable's
values: a run that ends up there is at no place the mission knows, which the monitor reports.

A user predicate ``module:function`` is called with a :class:`WorldView` (read-only ground
truth) and must return a value of the declared type.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from backends.binding import PredicateRef
from backends.plugins import import_beside
from primitives.world_map import Pose2D
from sim.ground_truth import BookState, Tolerances, book_state, hand_touches_a_book
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_STOWED
from sim.world import World, desk_stand, dock_pose, shelf_inner_width, shelf_stand
from spec.errors import SpecError
from spec.expr import BoolType, EnumType, IntType, Value
from spec.model import Variable
from spec.yaml_fields import scalar_bool, scalar_str
from spec.yaml_source import YMap, YNode, YScalar, YSeq

__all__ = ["PREDICATES", "Reader", "WorldView", "compile_predicate", "world_places"]

Reader = Callable[[MujocoRobot], Value]

#: The library's predicate names.
PREDICATES = ("robot_place", "holding", "near", "on_surface", "hand_empty", "arm_stowed",
              "door_open")


@dataclass(frozen=True, slots=True)
class _Place:
    pose: Pose2D
    frontage: float   # half the width along which the place extends sideways (0: a point)


def world_places(world: World) -> dict[str, tuple[_Place, ...]]:
    """Every place name a binding may use in this world."""
    out: dict[str, tuple[_Place, ...]] = {"start": (_Place(world.start, 0.0),),
                                          "desk": (_Place(desk_stand(world.desk), 0.0),)}
    out.setdefault(world.desk.name, out["desk"])
    shelves = tuple(_Place(shelf_stand(s), shelf_inner_width(s) / 2) for s in world.shelves)
    for s, p in zip(world.shelves, shelves):
        out[s.name] = (p,)
    out["shelves"] = shelves
    for name, pose in world.places:
        out[name] = (_Place(pose, 0.0),)
    for d in world.docks:
        out[d.name] = (_Place(dock_pose(world, d), 0.0),)
    for h in world.hinged_doors:
        out[f"{h.name}_front"] = (_Place(h.front(), 0.0),)
        out[f"{h.name}_back"] = (_Place(h.back(), 0.0),)
    return out


@dataclass(frozen=True, slots=True)
class WorldView:
    """What a user predicate may read: the world file and the true state of the simulation."""

    robot: MujocoRobot

    @property
    def world(self) -> World:
        return self.robot.world

    def base_pose(self) -> Pose2D:
        return self.robot.true_pose()

    def book(self, book_id: str) -> BookState:
        return book_state(self.robot, book_id)


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _at(place: _Place, p: Pose2D, tol: Tolerances, frontage: bool) -> bool:
    st = place.pose
    c, s = math.cos(st.yaw), math.sin(st.yaw)
    dx, dy = p.x - st.x, p.y - st.y
    ahead, left = c * dx + s * dy, -s * dx + c * dy
    side = place.frontage if frontage else 0.0
    if abs(_wrap(p.yaw - st.yaw)) > tol.at_yaw:
        return False
    if side > 0.0:
        return abs(ahead) <= tol.at_position and abs(left) <= max(side, tol.at_position)
    return math.hypot(dx, dy) <= tol.at_position


class _Args:
    def __init__(self, ref: PredicateRef, allowed: tuple[str, ...]) -> None:
        self.ref = ref
        if ref.args is not None:
            for k, _ in ref.args.items:
                if k.value not in allowed:
                    raise SpecError(k.loc, f"{ref.path}.{k.value}", "unknown argument of "
                                    f"{ref.name} (it takes: {', '.join(allowed) or 'none'})")

    def node(self, key: str) -> YNode | None:
        return self.ref.arg(key)

    def text(self, key: str, default: str | None = None) -> tuple[str, YNode | None]:
        n = self.node(key)
        if n is None:
            if default is None:
                raise SpecError(self.ref.loc, f"{self.ref.path}.{key}", "missing argument")
            return default, None
        return scalar_str(n, f"{self.ref.path}.{key}", non_empty=False, what="a name"), n

    def flag(self, key: str, default: bool) -> bool:
        n = self.node(key)
        if n is None:
            return default
        return scalar_bool(n, f"{self.ref.path}.{key}")


def _want(var: Variable, ref: PredicateRef, kind: str) -> None:
    t = var.type
    ok = isinstance(t, BoolType) if kind == "bool" else isinstance(t, EnumType)
    if not ok:
        have = "bool" if isinstance(t, BoolType) else "int" if isinstance(t, IntType) else "enum"
        raise SpecError(ref.loc, ref.path, f"{ref.name} gives a {kind} value but '{var.name}' "
                        f"is {have}")


def _object(args: _Args, world: World) -> str:
    name, node = args.text("object")
    book = world.target if name == "target" else name
    placed = {b for s in world.shelves for row in s.rows for b in row}
    if book not in placed or not any(b.id == book for b in world.catalogue):
        loc = node.loc if node is not None else args.ref.loc
        raise SpecError(loc, f"{args.ref.path}.object",
                        f"world {world.name} has no object '{book}'")
    return book


def compile_predicate(ref: PredicateRef, var: Variable, world: World,
                      tol: Tolerances = Tolerances()) -> Reader:
    """The reader of ``var`` that ``ref`` describes; raises :class:`SpecError` (located) for an
    unknown predicate or argument, a place or object ``world`` lacks, or values that do not fit
    ``var``'s type."""
    if ":" in ref.name:
        return _user(ref, var)
    if ref.name == "robot_place":
        return _robot_place(ref, var, world, tol)
    if ref.name in ("holding", "near"):
        _want(var, ref, "bool")
        book = _object(_Args(ref, ("object",)), world)
        if ref.name == "holding":
            return lambda r: book_state(r, book, tol).holding
        return lambda r: book_state(r, book, tol).near
    if ref.name == "on_surface":
        _want(var, ref, "bool")
        return _on_surface(ref, world, tol)
    if ref.name == "hand_empty":
        _want(var, ref, "bool")
        _Args(ref, ())
        return lambda r: not hand_touches_a_book(r)
    if ref.name == "door_open":
        _want(var, ref, "bool")
        return _door_open(ref, world)
    if ref.name == "arm_stowed":
        _want(var, ref, "bool")
        _Args(ref, ())
        return lambda r: _stowed(r, tol)
    raise SpecError(ref.loc, ref.path, f"unknown world predicate '{ref.name}' (known: "
                    f"{', '.join(PREDICATES)}, or module:function for your own)")


def _door_open(ref: PredicateRef, world: World) -> Reader:
    args = _Args(ref, ("door", "angle_deg"))
    name, node = args.text("door")
    doors = [d.name for d in world.hinged_doors]
    if name not in doors:
        raise SpecError(node.loc if node is not None else ref.loc, f"{ref.path}.door",
                        f"world {world.name} has no hinged door '{name}' (it has: "
                        f"{', '.join(doors) or 'none'})")
    a = args.node("angle_deg")
    limit = math.radians(float(a.value)) if isinstance(a, YScalar) and isinstance(
        a.value, (int, float)) and not isinstance(a.value, bool) else math.radians(10.0)

    def read(robot: MujocoRobot) -> Value:
        m, d = robot.model, robot.data
        return abs(float(d.qpos[m.joint(f"door_{name}_hinge").qposadr[0]])) > limit

    return read


def _stowed(robot: MujocoRobot, tol: Tolerances) -> bool:
    m, d = robot.model, robot.data
    q = [float(d.qpos[m.joint(j.name).qposadr[0]]) for j in robot.description.arm]
    return all(abs(a - s) <= tol.stow_tolerance for a, s in zip(q, ARM_STOWED))


def _robot_place(ref: PredicateRef, var: Variable, world: World, tol: Tolerances) -> Reader:
    _want(var, ref, "enum")
    args = _Args(ref, ("places", "otherwise", "frontage"))
    otherwise, _ = args.text("otherwise", "elsewhere")
    frontage = args.flag("frontage", True)
    node = args.node("places")
    if not isinstance(node, YMap):
        raise SpecError(node.loc if node is not None else ref.loc, f"{ref.path}.places",
                        "expected a mapping: value -> place name(s)")
    known = world_places(world)
    values = var.domain()
    table: list[tuple[str, tuple[_Place, ...]]] = []
    for k, v in node.items:
        value = str(k.value)
        path = f"{ref.path}.places.{value}"
        if value not in values:
            raise SpecError(k.loc, path, f"'{value}' is not a value of '{var.name}' "
                            f"(it has: {', '.join(map(str, values))})")
        names = v.items if isinstance(v, YSeq) else (v,)
        spots: list[_Place] = []
        for n in names:
            name = scalar_str(n, path, non_empty=False, what="a place name")
            if name not in known:
                raise SpecError(n.loc, path, f"world {world.name} has no place '{name}' "
                                f"(it has: {', '.join(sorted(known))})")
            spots.extend(known[name])
        table.append((value, tuple(spots)))

    def read(robot: MujocoRobot) -> Value:
        p = robot.true_pose()
        for value, spots in table:
            if any(_at(s, p, tol, frontage) for s in spots):
                return value
        return otherwise

    return read


def _on_surface(ref: PredicateRef, world: World, tol: Tolerances) -> Reader:
    args = _Args(ref, ("object", "surface", "board"))
    book = _object(args, world)
    surface, node = args.text("surface")
    shelves = {s.name: s for s in world.shelves}
    if surface not in ("desk", world.desk.name) and surface not in shelves:
        raise SpecError(node.loc if node is not None else ref.loc, f"{ref.path}.surface",
                        f"world {world.name} has no surface '{surface}' (it has: desk, "
                        f"{', '.join(shelves)})")
    board_node = args.node("board")
    board: int | None = None
    if board_node is not None:
        if (surface not in shelves or not isinstance(board_node, YScalar)
                or not isinstance(board_node.value, int) or isinstance(board_node.value, bool)
                or not 0 <= board_node.value < len(shelves[surface].rows)):
            rows = len(shelves[surface].rows) if surface in shelves else 0
            raise SpecError(board_node.loc, f"{ref.path}.board",
                            f"expected a board of shelf '{surface}' (0..{rows - 1})"
                            if rows else "only a shelf has boards")
        board = int(board_node.value)
    if surface in shelves:
        def on_shelf(robot: MujocoRobot) -> Value:
            st = book_state(robot, book, tol)
            return (st.on_shelf == surface and st.fingers == 0
                    and (board is None or st.board == board))
        return on_shelf
    return lambda r: book_state(r, book, tol).on_desk


def _user(ref: PredicateRef, var: Variable) -> Reader:
    module, _, attr = ref.name.partition(":")
    args = _Args(ref, ("type", "values"))
    try:
        fn = getattr(import_beside(module, ref.loc.file), attr)
    except Exception as exc:  # any import-time error of the user's module, named
        raise SpecError(ref.loc, ref.path, f"cannot load predicate '{ref.name}': "
                        f"{type(exc).__name__}: {exc}") from None
    if not callable(fn):
        raise SpecError(ref.loc, ref.path, f"'{ref.name}' is not a function")
    kind, _ = args.text("type", "bool" if args.node("values") is None else "enum")
    if kind not in ("bool", "enum"):
        raise SpecError(ref.loc, f"{ref.path}.type", "expected bool or enum")
    _want(var, ref, kind)
    if kind == "enum":
        vals = args.node("values")
        if not isinstance(vals, YSeq):
            raise SpecError(ref.loc, f"{ref.path}.values", "an enum predicate lists its values")
        for n in vals.items:
            if not isinstance(n, YScalar) or n.value not in var.domain():
                raise SpecError(n.loc, f"{ref.path}.values",
                                f"not a value of '{var.name}'")

    def read(robot: MujocoRobot) -> Value:
        v = fn(WorldView(robot))
        if not isinstance(v, (bool, str)):
            raise TypeError(f"predicate {ref.name} returned {v!r}, not a {kind}")
        return v

    return read
