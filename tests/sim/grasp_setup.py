"""Test fixtures for PICK_OUT and RELEASE: a world variant, and the robot left where APPROACH
would leave it (simulator-side teleport; the primitives under test never see any of this)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from primitives.arm_kinematics import HandPose, hand_frame, solve_ik
from primitives.manipulation.motion_player import BookEstimate
from primitives.world_map import Pose2D
from sim.arm_pose import place_base
from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import HAND_JOINTS
from sim.world import World

__all__ = ["ApproachError", "Scene", "at_pregrasp", "book_in_hand", "drive_to", "shelf_state",
           "true_spine"]

STANDOFF = 0.077  # tool point to spine at pre-grasp (APPROACH's camera at 15 cm)
BASE_TO_SPINE = 0.76  # the shelf's stand distance plus the spine's 1 cm inset


@dataclass(frozen=True, slots=True)
class ApproachError:
    """How far APPROACH's estimate is off the true spine: out along the normal, to the left,
    up (m), and in yaw (rad)."""

    out: float = 0.0
    left: float = 0.0
    up: float = 0.0
    yaw: float = 0.0

    @staticmethod
    def draw(rng: np.random.Generator, pos: float = 0.005, up: float = 0.003,
             yaw: float = math.radians(1.5)) -> ApproachError:
        e = rng.uniform(-1.0, 1.0, 4)
        return ApproachError(float(e[0] * pos), float(e[1] * pos), float(e[2] * up),
                             float(e[3] * yaw))


@dataclass
class Scene:
    robot: MujocoRobot
    book: BookEstimate
    body: int


def true_spine(robot: MujocoRobot, book_id: str) -> tuple[np.ndarray, np.ndarray]:
    d = robot.data
    body = robot.book_body(book_id)
    n = d.xmat[body].reshape(3, 3)[:, 0].copy()
    n[2] = 0.0
    n /= np.linalg.norm(n)
    return d.xpos[body] + n * robot.world.book(book_id).depth / 2, n


def at_pregrasp(world: World, seed: int, error: ApproachError = ApproachError(), *,
                faults: WorldFaults | None = None) -> Scene:
    """A robot in ``world`` standing square in front of the target's *estimated* spine with
    the hand at pre-grasp for it, and that estimate in the base frame."""
    robot = MujocoRobot(world, seed=seed, faults=WorldFaults.ideal() if faults is None else faults)
    m, d = robot.model, robot.data
    book = world.book(world.target)
    spine, n = true_spine(robot, world.target)
    left = np.array([-n[1], n[0], 0.0])
    est = spine + n * error.out + left * error.left + np.array([0.0, 0.0, error.up])
    a = math.atan2(n[1], n[0]) + error.yaw
    n_est = np.array([math.cos(a), math.sin(a), 0.0])
    base = est + n_est * BASE_TO_SPINE
    pose = Pose2D(float(base[0]), float(base[1]), math.atan2(-n_est[1], -n_est[0]))
    place_base(robot, pose)
    # In the base frame the estimated spine is straight ahead at BASE_TO_SPINE.
    spine_b = (BASE_TO_SPINE, 0.0, float(est[2]))
    estimate = BookEstimate(spine_b, math.pi, book.thickness, book.height)
    desc = robot.description
    goal = HandPose.of((BASE_TO_SPINE - STANDOFF, 0.0, est[2]), hand_frame(0.0))
    posture = [est[2] + 0.2 - 0.55 + 0.185 * 0, 0, -0.6, 1.3, -0.7, 0]
    sol = solve_ik(desc, goal, posture, posture=posture, posture_weights=[1, 0, 0, 0, 0, 0],
                   max_iterations=800)
    assert sol.converged, sol
    robot.place_arm(sol.q)
    d.qpos[[m.joint(j).qposadr[0] for j in HAND_JOINTS]] = desc.hand_open
    robot.set_hand_targets(desc.hand_open)
    mujoco.mj_forward(m, d)
    robot.step(0.3)
    return Scene(robot, estimate, robot.book_body(world.target))


def book_in_hand(robot: MujocoRobot, body: int) -> tuple[np.ndarray, np.ndarray]:
    """The book's centre and rotation in the hand (last arm link) frame."""
    d, m = robot.data, robot.model
    hand = m.body("link_wrist_roll").id
    rh = d.xmat[hand].reshape(3, 3)
    rb = d.xmat[body].reshape(3, 3)
    return rh.T @ (d.xpos[body] - d.xpos[hand]), rh.T @ rb


def shelf_state(robot: MujocoRobot) -> dict[str, tuple[float, float, float]]:
    """Every book's (x, y, yaw) now."""
    out = {}
    for p in robot.world.catalogue:
        try:
            b = robot.book_body(p.id)
        except KeyError:
            continue
        x, y = robot.data.xpos[b][:2]
        r = robot.data.xmat[b].reshape(3, 3)
        out[p.id] = (float(x), float(y), float(math.atan2(r[1, 0], r[0, 0])))
    return out


def drive_to(robot: MujocoRobot, goal: Pose2D, *, speed: float = 0.6, accel: float = 0.2,
             dt: float = 0.02, tick: object = None, timeout: float = 60.0) -> float:
    """Drive the base to ``goal`` along a straight line on the *true* pose (a test driver, not
    MOVE_TO): turn toward the goal's heading while translating, full ``speed`` with an
    ``accel`` ramp (under the drives' 0.27 m/s² with a book). ``tick`` (a callable) runs after every step. Returns the distance driven."""
    v = 0.0
    driven = 0.0
    t_end = robot.time + timeout
    last = robot.true_pose()
    while robot.time < t_end:
        p = robot.true_pose()
        dx, dy = goal.x - p.x, goal.y - p.y
        dist = math.hypot(dx, dy)
        dyaw = math.atan2(math.sin(goal.yaw - p.yaw), math.cos(goal.yaw - p.yaw))
        if dist < 0.01 and abs(dyaw) < 0.01:
            break
        v_stop = math.sqrt(2.0 * accel * dist)
        v = min(speed, v + accel * dt, v_stop)
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        ux, uy = (dx / dist, dy / dist) if dist > 1e-9 else (0.0, 0.0)
        bx, by = c * ux + s * uy, -s * ux + c * uy
        robot.set_base_twist(v * bx, v * by, max(-1.0, min(1.0, 2.0 * dyaw)))
        robot.step(dt)
        now = robot.true_pose()
        driven += math.hypot(now.x - last.x, now.y - last.y)
        last = now
        if callable(tick):
            tick()
    robot.set_base_twist(0.0, 0.0, 0.0)
    robot.step(0.3)
    return driven
