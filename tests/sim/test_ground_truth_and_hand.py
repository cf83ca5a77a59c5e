"""Ground truth abstraction; the hand holds a book by friction alone; the description's
kinematics agree with the model."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from primitives.arm_kinematics import forward_kinematics
from primitives.robot import Robot
from sim.arm_pose import face_book, place_base, solve_hand_pose
from sim.ground_truth import Tolerances, dropped_books, ground_truth
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_JOINTS
from sim.world import desk_stand, shelf_stand


def test_at_follows_the_true_pose(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    assert ground_truth(r)["at"] == "start"
    for shelf in r.world.shelves:
        place_base(r, shelf_stand(shelf))
        gt = ground_truth(r)
        assert (gt["at"], gt["at_shelf"]) == ("shelf", shelf.name)
    place_base(r, desk_stand(r.world.desk))
    assert ground_truth(r)["at"] == "goal"
    stand = shelf_stand(r.world.shelves[0])
    place_base(r, type(stand)(stand.x + 0.2, stand.y, stand.yaw))  # beyond 0.15 m
    assert ground_truth(r)["at"] == "elsewhere"


def test_near_is_the_pregrasp_point(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    target = r.world.target
    face_book(r, target, 0.76)
    assert ground_truth(r)["near"] is False
    d = r.data
    body = r.book_body(target)
    rot = d.xmat[body].reshape(3, 3)
    n = rot[:, 0]
    tol = Tolerances()
    pregrasp = d.xpos[body] + n * (r.world.book(target).depth / 2 + tol.pregrasp_standoff)
    # Hand pointing into the spine with the tool point at the pre-grasp point: the camera sits
    # tool_offset - hand_camera_offset behind it.
    back = r.description.tool_offset[0] - r.description.hand_camera_offset[0]
    x = -n
    z = np.array([0.0, 0.0, 1.0])
    q = solve_hand_pose(r, pregrasp - x * back, np.stack([x, np.cross(z, x), z], axis=1))
    r.place_arm(q.tolist())
    r.step(0.3)
    assert ground_truth(r)["near"] is True


def _grasp_book_in_free_space(r: MujocoRobot) -> tuple[int, float]:
    """Arm straight out, the target book placed between the open fingers, then the hand
    closes. The book is held in place only until the fingers have closed."""
    m, d = r.model, r.data
    q = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]
    r.place_arm(q)
    r.step(0.3)
    site = m.site("tool").id
    tool, hx = d.site_xpos[site].copy(), d.site_xmat[site].reshape(3, 3)[:, 0].copy()
    book = r.world.book(r.world.target)
    body = r.book_body(book.id)
    adr = m.jnt_qposadr[m.body_jntadr[body]]
    vadr = m.jnt_dofadr[m.body_jntadr[body]]
    yaw = math.atan2(-hx[1], -hx[0])  # spine toward the robot
    pose = np.r_[tool + hx * (book.depth / 2 - 0.03), math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
    r.set_hand_targets(r.description.hand_closed)
    for _ in range(150):
        d.qpos[adr:adr + 7] = pose
        d.qvel[vadr:vadr + 6] = 0.0
        r.step(0.002)
    return body, float(d.xpos[body][2])


def test_hand_holds_a_book_by_friction_and_holding_tracks_it(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    assert r.model.neq == 0  # no weld or other equality constraint anywhere
    body, z0 = _grasp_book_in_free_space(r)
    r.step(1.0)
    gt = ground_truth(r)
    assert gt["holding"] is True and int(gt["fingers_on_target"]) >= 2
    assert sum(r.hand_state().finger_contacts) >= 2
    r.set_base_twist(0.3, 0.0, 0.3)  # carry it around
    r.step(2.0)
    r.set_base_twist(0.0, 0.0, 0.0)
    r.step(0.5)
    assert ground_truth(r)["holding"] is True
    assert abs(r.data.xpos[body][2] - z0) < 0.05
    r.set_hand_targets(r.description.hand_open)
    r.step(1.0)
    gt = ground_truth(r)
    assert gt["holding"] is False and gt["fingers_on_target"] == 0
    assert r.data.xpos[body][2] < 0.2  # it fell to the floor


def test_on_desk(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    m, d = r.model, r.data
    desk = r.world.desk
    book = r.world.book(r.world.target)
    body = r.book_body(book.id)
    adr = m.jnt_qposadr[m.body_jntadr[body]]
    # Lay the book flat on the desk top (rotate 90° about its x axis: thickness vertical).
    c = math.cos(math.pi / 4)
    d.qpos[adr:adr + 7] = [desk.x, desk.y, desk.height + book.thickness / 2 + 0.002, c, c, 0, 0]
    d.qvel[m.jnt_dofadr[m.body_jntadr[body]] + 2] = -1e-3
    r.step(0.5)
    gt = ground_truth(r)
    assert gt["on_desk"] is True and gt["target_on_shelf"] == "" and gt["holding"] is False


def test_dropped_books_are_those_on_no_support(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    m, d = r.model, r.data
    assert dropped_books(r) == ()  # every book on its shelf (or the desk) at the start
    book = r.world.book(r.world.target)
    body = r.book_body(book.id)
    adr = m.jnt_qposadr[m.body_jntadr[body]]
    c = math.cos(math.pi / 4)
    # Flat on the floor in the middle of the room: dropped.
    room = r.world.room
    mid = ((room.xmin + room.xmax) / 2, (room.ymin + room.ymax) / 2)
    d.qpos[adr:adr + 7] = [mid[0], mid[1], book.thickness / 2 + 0.002, c, c, 0, 0]
    d.qvel[m.jnt_dofadr[m.body_jntadr[body]] + 2] = -1e-3
    r.step(0.5)
    assert dropped_books(r) == (book.id,)
    # Flat on the desk top: put down, not dropped.
    desk = r.world.desk
    d.qpos[adr:adr + 7] = [desk.x, desk.y, desk.height + book.thickness / 2 + 0.002, c, c, 0, 0]
    d.qvel[m.jnt_dofadr[m.body_jntadr[body]] + 2] = -1e-3
    r.step(0.5)
    assert dropped_books(r) == ()
    # Parked outside the room (a vanished target): not counted.
    d.qpos[adr:adr + 7] = [room.xmax + 5.0, room.ymin, book.height / 2, 1, 0, 0, 0]
    r.step(0.2)
    assert dropped_books(r) == ()


def test_description_kinematics_match_the_model(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    m, d = r.model, r.data
    rng = np.random.default_rng(0)
    desc = r.description
    for _ in range(5):
        q = [rng.uniform(j.lower, j.upper) for j in desc.arm]
        d.qpos[[m.joint(j).qposadr[0] for j in ARM_JOINTS]] = q
        mujoco.mj_kinematics(m, d)
        pos, rot = forward_kinematics(desc, q)
        pose = r.true_pose()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        base = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        tool = np.array([pose.x, pose.y, 0.0]) + base @ (pos + rot @ np.array(desc.tool_offset))
        assert np.allclose(tool, d.site_xpos[m.site("tool").id], atol=1e-9)


def test_mujoco_robot_implements_the_protocol(ideal_robot: MujocoRobot) -> None:
    assert isinstance(ideal_robot, Robot)
