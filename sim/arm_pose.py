"""Simulator-side arm posing for snapshots and tests: put the hand camera where you want it.

The arm's own inverse kinematics (:mod:`primitives.arm_kinematics`, from the robot's
description; a test holds the description to MuJoCo's model to 1e-9 m) toward a world-frame
camera pose, then the joints are written into the robot and held by their actuators. This is a *test and viewing* tool that teleports the robot; primitives move the arm
through ``set_arm_targets`` and do their own kinematics from ``RobotDescription``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import numpy.typing as npt

from primitives.arm_kinematics import HandPose, solve_ik
from primitives.world_map import Pose2D
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import HAND_CAMERA

__all__ = ["face_book", "look_at_book", "place_base", "solve_hand_pose"]

Vec = npt.NDArray[np.float64]


def place_base(robot: MujocoRobot, pose: Pose2D) -> None:
    """Teleport the base (true pose *and* odometry) to ``pose``, at rest."""
    m, d = robot.model, robot.data
    qa = m.joint("base_x").qposadr[0]
    va = m.joint("base_x").dofadr[0]
    d.qpos[qa:qa + 3] = (pose.x, pose.y, pose.yaw)
    d.qvel[va:va + 3] = 0.0
    robot.reset_odometry(pose)
    mujoco.mj_forward(m, d)


def face_book(robot: MujocoRobot, book_id: str, base_distance: float) -> Pose2D:
    """Teleport the base square in front of ``book_id``'s spine, its centre ``base_distance``
    metres from the spine (the arm has no wrist yaw, so looking straight at a book means
    standing straight in front of it); returns the pose."""
    d = robot.data
    body = robot.book_body(book_id)
    rot = d.xmat[body].reshape(3, 3)
    n = rot[:, 0]
    spine = d.xpos[body] + n * robot.world.book(book_id).depth / 2
    pose = Pose2D(float(spine[0] + n[0] * base_distance), float(spine[1] + n[1] * base_distance),
                  math.atan2(-n[1], -n[0]))
    place_base(robot, pose)
    return pose


def solve_hand_pose(robot: MujocoRobot, cam_pos: Vec, cam_rot: Vec,
                    iterations: int = 300) -> Vec:
    """Arm joint values putting the hand camera at ``cam_pos`` with hand axes ``cam_rot``
    (columns: hand x = viewing direction, y, z = image up), both in the world frame, as far as
    the arm reaches: the description's damped least squares
    (:func:`primitives.arm_kinematics.solve_ik`, no weighting of rotation against position)
    in the frame of the base's true pose."""
    desc = robot.description
    pose = robot.true_pose()
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    base_from_world = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    goal = HandPose.of(base_from_world @ (np.asarray(cam_pos) - np.array([pose.x, pose.y, 0.0])),
                       base_from_world @ np.asarray(cam_rot))
    # Start from an elbow-up pose with the shoulder at the camera's height: DLS from the
    # stowed pose can stall in the folded configuration.
    shoulder_z = sum(j.origin[2] for j in desc.arm[:3])
    seed = (float(cam_pos[2]) - shoulder_z, 0.0, -0.7, 1.4, -0.7, 0.0)
    sol = solve_ik(desc, goal, seed, point=desc.hand_camera_offset, orientation_weight=1.0,
                   damping=1e-4, max_iterations=iterations, position_tolerance=1e-4,
                   rotation_tolerance=1e-3, step=0.5)
    out: Vec = np.array(sol.q, dtype=float)
    return out


def look_at_book(robot: MujocoRobot, book_id: str, distance: float,
                 settle: float = 0.3) -> float:
    """Pose the arm so the hand camera faces ``book_id``'s spine centre from ``distance``
    metres along the spine normal; returns the remaining camera position error (m)."""
    m, d = robot.model, robot.data
    body = robot.book_body(book_id)
    b = robot.world.book(book_id)
    rot = d.xmat[body].reshape(3, 3)
    normal = rot[:, 0]
    spine = d.xpos[body] + normal * b.depth / 2
    cam_pos = spine + normal * distance
    x = -normal
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    q = solve_hand_pose(robot, cam_pos, np.stack([x, y, z], axis=1))
    robot.place_arm(q.tolist())
    robot.step(settle)
    hand = m.body("link_wrist_roll").id
    got = d.xpos[hand] + d.xmat[hand].reshape(3, 3) @ np.asarray(HAND_CAMERA)
    return float(math.dist(got.tolist(), cam_pos.tolist()))
