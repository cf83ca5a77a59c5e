"""The one arm-kinematics module: forward kinematics, its Jacobian, and both IK solvers of it.

Checked on the simulated robot's description (``sim.robot_model.DESCRIPTION``, pure data) and
against a forward kinematics written out independently here, with planted bugs as controls.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from primitives.arm_kinematics import (
    ArmGeometry,
    HandPose,
    forward_kinematics,
    hand_frame,
    jacobian,
    solve_ik,
    solve_point,
    tool_pose,
)
from primitives.robot import RobotDescription
from sim.robot_model import DESCRIPTION


def _rot(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                     [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                     [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])


def _reference_fk(desc: RobotDescription, q: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """Link by link, written independently of the module (axis-angle matrices)."""
    pos, rot = np.zeros(3), np.eye(3)
    for joint, v in zip(desc.arm, q):
        pos = pos + rot @ np.array(joint.origin, dtype=float)
        if joint.kind == "slide":
            pos = pos + v * (rot @ np.array(joint.axis, dtype=float))
        else:
            rot = rot @ _rot(joint.axis, v)
    return pos, rot


def _random_q(rng: np.random.Generator, margin: float = 0.2) -> list[float]:
    return [float(rng.uniform(j.lower + margin * (j.upper - j.lower),
                              j.upper - margin * (j.upper - j.lower))) for j in DESCRIPTION.arm]


def test_forward_kinematics_matches_an_independent_chain() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = _random_q(rng, 0.0)
        pos, rot = forward_kinematics(DESCRIPTION, q)
        ref_p, ref_r = _reference_fk(DESCRIPTION, q)
        assert np.allclose(pos, ref_p, atol=1e-12) and np.allclose(rot, ref_r, atol=1e-12)
        tool = tool_pose(DESCRIPTION, q)  # the tool point is the same chain plus the offset
        assert np.array_equal(tool.p, pos + rot @ np.array(DESCRIPTION.tool_offset))
        assert np.array_equal(tool.r, rot)


def test_a_planted_wrong_joint_origin_is_seen_by_the_reference() -> None:
    q = [0.3, 0.4, -0.5, 1.0, -0.4, 0.2]
    arm = list(DESCRIPTION.arm)
    arm[3] = dataclasses.replace(arm[3], origin=(0.36, 0.0, 0.0))  # a 1 cm longer upper arm
    bad = dataclasses.replace(DESCRIPTION, arm=tuple(arm))
    ref_p, _ = _reference_fk(DESCRIPTION, q)
    assert not np.allclose(forward_kinematics(bad, q)[0], ref_p, atol=1e-3)


def test_forward_kinematics_refuses_the_wrong_number_of_joints() -> None:
    with pytest.raises(ValueError, match="expected 6 joint values, got 5"):
        forward_kinematics(DESCRIPTION, [0.0] * 5)


def test_the_jacobian_matches_finite_differences() -> None:
    q = [0.3, 0.4, -0.5, 1.0, -0.4, 0.2]
    jac = jacobian(DESCRIPTION, q)
    h = 1e-6
    for i in range(len(q)):
        qp, qm = list(q), list(q)
        qp[i] += h
        qm[i] -= h
        dp = (tool_pose(DESCRIPTION, qp).p - tool_pose(DESCRIPTION, qm).p) / (2 * h)
        assert np.allclose(jac[:3, i], dp, atol=1e-6)


def test_the_closed_form_puts_the_camera_where_asked() -> None:
    geom = ArmGeometry.from_description(DESCRIPTION)
    cam = DESCRIPTION.hand_camera_offset[0]
    hits = 0
    for x, y, z in ((0.75, 0.1, 0.9), (0.7, -0.2, 0.6), (0.65, 0.3, 1.2), (0.8, 0.0, 0.45)):
        q = solve_point(geom, (x, y, z), cam, pitch=0.2)
        if q is None:
            continue
        hits += 1
        pos, rot = forward_kinematics(DESCRIPTION, q)
        assert np.allclose(pos + rot @ np.array([cam, 0.0, 0.0]), (x, y, z), atol=1e-9)
        assert math.isclose(math.asin(-rot[2, 0]), 0.2, abs_tol=1e-9)  # pitched 0.2 rad down
    assert hits >= 3
    assert solve_point(geom, (3.0, 0.0, 0.9), cam) is None  # out of reach: None, not a raise


def test_the_closed_form_refuses_another_chain() -> None:
    arm = list(DESCRIPTION.arm)
    arm[5] = dataclasses.replace(arm[5], axis=(0, 0, 1))  # a wrist yaw instead of a roll
    with pytest.raises(ValueError, match="wrist roll"):
        ArmGeometry.from_description(dataclasses.replace(DESCRIPTION, arm=tuple(arm)))


def test_damped_least_squares_refines_a_closed_form_seed() -> None:
    # The two solvers are of one chain: the closed form's answer is a pose DLS keeps.
    geom = ArmGeometry.from_description(DESCRIPTION)
    tool = DESCRIPTION.tool_offset[0]
    seed = solve_point(geom, (0.75, 0.05, 0.8), tool)
    assert seed is not None
    goal = tool_pose(DESCRIPTION, seed)
    ahead = goal.moved((0.04, 0.0, 0.0))
    sol = solve_ik(DESCRIPTION, ahead, seed)
    assert sol.converged and sol.position_error < 1e-3
    got = tool_pose(DESCRIPTION, sol.q)
    assert np.allclose(got.p, ahead.p, atol=1e-3)
    far = HandPose.of((2.5, 0.0, 0.8), hand_frame(0.0))
    assert not solve_ik(DESCRIPTION, far, seed).converged  # out of reach: not converged


def test_damped_least_squares_places_another_point_of_the_hand() -> None:
    # ``point`` puts the hand camera (not the tool) at the goal: how sim.arm_pose poses it.
    geom = ArmGeometry.from_description(DESCRIPTION)
    cam = np.array(DESCRIPTION.hand_camera_offset)
    q = solve_point(geom, (0.7, 0.1, 0.9), float(cam[0]))
    assert q is not None
    pos, rot = forward_kinematics(DESCRIPTION, q)
    goal = HandPose.of(pos + rot @ cam, rot)
    seed = (0.5, 0.0, -0.7, 1.4, -0.7, 0.0)
    sol = solve_ik(DESCRIPTION, goal, seed, point=DESCRIPTION.hand_camera_offset,
                   orientation_weight=1.0)
    assert sol.converged
    p2, r2 = forward_kinematics(DESCRIPTION, sol.q)
    assert np.allclose(p2 + r2 @ cam, goal.p, atol=1e-3)
    tool = solve_ik(DESCRIPTION, goal, seed, orientation_weight=1.0)  # control: the tool there
    p3, r3 = forward_kinematics(DESCRIPTION, tool.q)
    assert np.linalg.norm(p3 + r3 @ cam - goal.p) > 0.05  # the camera 7 cm behind it
