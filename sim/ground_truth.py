"""Ground truth for the contract monitor: the simulated world abstracted into mission variables.

Only the executor's monitor may call :func:`ground_truth`; primitives never do (they get the
Robot interface). The abstraction, with the tolerances of :class:`Tolerances`:

- ``at``: ``"start"``, ``"shelf"``, ``"goal"`` when the true base pose is within
  ``at_position`` metres and ``at_yaw`` radians of the start pose, a shelf's stand pose or the
  desk's stand pose; otherwise ``"elsewhere"``. ``at_shelf`` names the shelf (else ``""``).
- ``near``: the tool point (grasp centre between the pads) is within ``near_distance`` of the
  target's pre-grasp point: the spine centre moved ``pregrasp_standoff`` out along the spine
  normal.
- ``fingers_on_target``: how many fingers touch the target book (any link of the finger).
- ``holding``: at least two fingers touch the target, its centre is outside every shelf's book
  region, its lowest corner is more than ``floor_clearance`` above the floor, and it is not
  resting on the desk top.
- ``on_desk``: no finger touches the target and it rests on the desk top (centre over the top,
  lowest corner within ``rest_height`` of the top surface).
- ``target_on_shelf``: the shelf whose book region holds the target's centre, else ``""``.
- ``arm_stowed``: every arm joint within ``stow_tolerance`` of the stowed configuration.

Resting is judged by geometry, not contacts: MuJoCo reports no contacts for sleeping bodies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.world_map import Pose2D
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_STOWED, FINGERS
from sim.world import (
    BOARD_THICKNESS,
    World,
    desk_stand,
    shelf_inner_width,
    shelf_stand,
)

__all__ = ["BookState", "Tolerances", "book_state", "dropped_books", "ground_truth",
           "hand_grips_a_book", "hand_touches_a_book"]

Value = bool | int | str


@dataclass(frozen=True, slots=True)
class Tolerances:
    at_position: float = 0.15
    at_yaw: float = 0.35
    near_distance: float = 0.04
    pregrasp_standoff: float = 0.06
    floor_clearance: float = 0.01
    rest_height: float = 0.015
    stow_tolerance: float = 0.1


def _close(p: Pose2D, q: Pose2D, tol: Tolerances) -> bool:
    dyaw = abs(math.atan2(math.sin(p.yaw - q.yaw), math.cos(p.yaw - q.yaw)))
    return math.hypot(p.x - q.x, p.y - q.y) <= tol.at_position and dyaw <= tol.at_yaw


def _local(x0: float, y0: float, yaw: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    return c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0)


def _in_shelf(world: World, p: npt.NDArray[np.float64]) -> str:
    for s in world.shelves:
        lx, ly = _local(s.x, s.y, s.yaw, float(p[0]), float(p[1]))
        top_row = len(s.rows)
        top = s.boards[top_row] - BOARD_THICKNESS if top_row < len(s.boards) else s.height
        if (abs(lx) <= s.depth / 2 and abs(ly) <= shelf_inner_width(s) / 2
                and s.boards[0] <= p[2] <= top):
            return s.name
    return ""


def _finger_geoms(robot: MujocoRobot) -> list[set[int]]:
    m = robot.model
    out = []
    for name, _, _ in FINGERS:
        ids = {m.geom(f"{name}_{part}").id for part in ("prox_link", "dist_link", "pad")}
        out.append({int(i) for i in ids})
    return out


def _fingers_touching(robot: MujocoRobot, book_geom: int) -> int:
    d = robot.data
    fingers = _finger_geoms(robot)
    touching = [False] * len(fingers)
    for c in d.contact[: d.ncon]:
        g1, g2 = int(c.geom1), int(c.geom2)
        if book_geom not in (g1, g2):
            continue
        other = g2 if g1 == book_geom else g1
        for i, ids in enumerate(fingers):
            if other in ids:
                touching[i] = True
    return sum(touching)


def ground_truth(robot: MujocoRobot, tol: Tolerances = Tolerances()) -> dict[str, Value]:
    """The mission variables of the simulated world right now (see the module docstring)."""
    world, m, d = robot.world, robot.model, robot.data
    pose = robot.true_pose()
    at, at_shelf = "elsewhere", ""
    if _close(pose, world.start, tol):
        at = "start"
    elif _close(pose, desk_stand(world.desk), tol):
        at = "goal"
    else:
        for s in world.shelves:
            if _close(pose, shelf_stand(s), tol):
                at, at_shelf = "shelf", s.name
                break

    arm_q = [float(d.qpos[m.joint(j.name).qposadr[0]]) for j in robot.description.arm]
    stowed = all(abs(q - s) <= tol.stow_tolerance for q, s in zip(arm_q, ARM_STOWED))

    out: dict[str, Value] = {"at": at, "at_shelf": at_shelf, "arm_stowed": stowed}
    target = world.target
    try:
        body = robot.book_body(target)
    except KeyError:  # the target is not in this world at all
        out.update(near=False, fingers_on_target=0, holding=False, on_desk=False,
                   target_on_shelf="")
        return out
    b = world.book(target)
    centre = np.array(d.xpos[body], dtype=float)
    rot = np.array(d.xmat[body], dtype=float).reshape(3, 3)
    half = np.array([b.depth / 2, b.thickness / 2, b.height / 2])
    lowest = float(centre[2] - np.abs(rot[2]) @ half)
    spine = centre + rot[:, 0] * b.depth / 2
    pregrasp = spine + rot[:, 0] * tol.pregrasp_standoff
    tool = np.array(d.site_xpos[m.site("tool").id], dtype=float)
    near = float(np.linalg.norm(tool - pregrasp)) <= tol.near_distance

    book_geom = int(m.geom(f"book_{target}").id)
    fingers = _fingers_touching(robot, book_geom)
    desk = world.desk
    lx, ly = _local(desk.x, desk.y, desk.yaw, float(centre[0]), float(centre[1]))
    over_desk = abs(lx) <= desk.depth / 2 and abs(ly) <= desk.width / 2
    resting_on_desk = over_desk and -0.005 <= lowest - desk.height <= tol.rest_height
    shelf = _in_shelf(world, centre)
    holding = (fingers >= 2 and shelf == "" and lowest > tol.floor_clearance
               and not resting_on_desk)
    out.update(near=near, fingers_on_target=fingers, holding=holding,
               on_desk=resting_on_desk and fingers == 0, target_on_shelf=shelf)
    return out


@dataclass(frozen=True, slots=True)
class BookState:
    """Where one book is, as the world predicates read it (issue 13): the same tests as
    :func:`ground_truth` applies to the target, for any book of the world."""

    near: bool
    fingers: int
    holding: bool
    on_desk: bool
    on_shelf: str
    board: int | None      # the shelf board (0 = lowest) it stands on, None when on no shelf


def book_state(robot: MujocoRobot, book_id: str, tol: Tolerances = Tolerances()) -> BookState:
    """:class:`BookState` of ``book_id``; KeyError when the world has no such book."""
    world, m, d = robot.world, robot.model, robot.data
    body = robot.book_body(book_id)
    b = world.book(book_id)
    centre = np.array(d.xpos[body], dtype=float)
    rot = np.array(d.xmat[body], dtype=float).reshape(3, 3)
    half = np.array([b.depth / 2, b.thickness / 2, b.height / 2])
    lowest = float(centre[2] - np.abs(rot[2]) @ half)
    spine = centre + rot[:, 0] * b.depth / 2
    pregrasp = spine + rot[:, 0] * tol.pregrasp_standoff
    tool = np.array(d.site_xpos[m.site("tool").id], dtype=float)
    near = float(np.linalg.norm(tool - pregrasp)) <= tol.near_distance
    fingers = _fingers_touching(robot, int(m.geom(f"book_{book_id}").id))
    desk = world.desk
    lx, ly = _local(desk.x, desk.y, desk.yaw, float(centre[0]), float(centre[1]))
    over_desk = abs(lx) <= desk.depth / 2 and abs(ly) <= desk.width / 2
    resting_on_desk = over_desk and -0.005 <= lowest - desk.height <= tol.rest_height
    shelf = _in_shelf(world, centre)
    board = None
    if shelf:
        boards = world.shelf(shelf).boards
        board = min(range(len(boards)), key=lambda k: abs(lowest - boards[k]))
    holding = (fingers >= 2 and shelf == "" and lowest > tol.floor_clearance
               and not resting_on_desk)
    return BookState(near, fingers, holding, resting_on_desk and fingers == 0, shelf, board)


def dropped_books(robot: MujocoRobot, tol: Tolerances = Tolerances()) -> tuple[str, ...]:
    """The books in the room that rest on no support: not in a shelf's book region, not on
    the desk top, and touched by no finger (on the floor, or anywhere else a fall left them).
    A book taken out of the world by a fault (parked outside the room) is not counted."""
    room = robot.world.room
    out = []
    for b in robot.world.catalogue:
        try:
            body = robot.book_body(b.id)
        except KeyError:
            continue
        x, y = float(robot.data.xpos[body][0]), float(robot.data.xpos[body][1])
        if not (room.xmin <= x <= room.xmax and room.ymin <= y <= room.ymax):
            continue
        s = book_state(robot, b.id, tol)
        if not (s.on_shelf or s.on_desk or s.fingers > 0):  # on_desk: with no finger on it
            out.append(b.id)
    return tuple(out)


def hand_touches_a_book(robot: MujocoRobot) -> bool:
    """Whether any finger touches any book placed in the world."""
    for b in robot.world.catalogue:
        try:
            robot.book_body(b.id)
        except KeyError:
            continue
        if _fingers_touching(robot, int(robot.model.geom(f"book_{b.id}").id)) > 0:
            return True
    return False


def hand_grips_a_book(robot: MujocoRobot) -> bool:
    """Whether some book is pinched: touched by two fingers or more at once."""
    for b in robot.world.catalogue:
        try:
            robot.book_body(b.id)
        except KeyError:
            continue
        if _fingers_touching(robot, int(robot.model.geom(f"book_{b.id}").id)) >= 2:
            return True
    return False
