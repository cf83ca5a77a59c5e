"""The base follows a commanded twist; odometry comes from wheels, drifts with slip, truth not."""

from __future__ import annotations

import math

import numpy as np

from primitives.world_map import Pose2D
from sim.faults import OdometryBias, SensorNoise, WheelSlip, WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.world import World

# Stated tolerance (docs/simulation.md): once up to speed, after 3 s of a constant twist the
# true pose is within 2 cm and 0.01 rad of the exact integral of the command (the drive's time
# constant is ~13 ms).
TWIST_POS_TOL = 0.02
TWIST_YAW_TOL = 0.01
UP_TO_SPEED = 2.0  # s: the drive ramps at most 0.45 m/s² (sim.drive_limits) to 0.6 m/s


def _integrate(start: Pose2D, twist: tuple[float, float, float], t: float) -> Pose2D:
    """Exact-enough integral of a constant body twist (pure math, no simulator)."""
    x, y, yaw = start.x, start.y, start.yaw
    n = 30000
    h = t / n
    vx, vy, wz = twist
    for _ in range(n):
        mid = yaw + 0.5 * wz * h
        x += (math.cos(mid) * vx - math.sin(mid) * vy) * h
        y += (math.sin(mid) * vx + math.cos(mid) * vy) * h
        yaw += wz * h
    return Pose2D(x, y, yaw)


def _err(a: Pose2D, b: Pose2D) -> tuple[float, float]:
    return math.hypot(a.x - b.x, a.y - b.y), abs(math.atan2(math.sin(a.yaw - b.yaw),
                                                           math.cos(a.yaw - b.yaw)))


def test_base_follows_a_commanded_twist(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    twist = (0.3, 0.1, 0.2)
    r.set_base_twist(*twist)
    r.step(UP_TO_SPEED)
    start = r.true_pose()
    r.step(3.0)
    pos_err, yaw_err = _err(r.true_pose(), _integrate(start, twist, 3.0))
    assert pos_err < TWIST_POS_TOL and yaw_err < TWIST_YAW_TOL, (pos_err, yaw_err)
    # Steady state: the measured body velocity is the command within 1 %.
    q, v = r.data.qpos, r.data.qvel
    b = r.model.joint("base_x").dofadr[0]
    yaw = q[r.model.joint("base_yaw").qposadr[0]]
    bx = math.cos(yaw) * v[b] + math.sin(yaw) * v[b + 1]
    by = -math.sin(yaw) * v[b] + math.cos(yaw) * v[b + 1]
    assert np.allclose([bx, by, v[b + 2]], twist, rtol=0.01, atol=1e-3)


def test_twist_is_clipped_to_the_limits(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    # one at a time: 0.6 m/s while turning at 1.2 rad/s is 0.72 m/s² of centripetal
    # acceleration, more than the drive's 0.45 (sim.drive_limits)
    r.set_base_twist(5.0, 0.0, 0.0)
    r.step(UP_TO_SPEED)
    b = r.model.joint("base_x").dofadr[0]
    speed = math.hypot(r.data.qvel[b], r.data.qvel[b + 1])
    assert abs(speed - r.description.max_base_speed) < 0.01
    r.set_base_twist(0.0, 0.0, 9.0)
    r.step(UP_TO_SPEED)
    assert abs(r.data.qvel[b + 2] - r.description.max_base_yaw_rate) < 0.01


def test_the_drive_ramps_a_step_command(ideal_robot: MujocoRobot) -> None:
    """A step to 0.6 m/s is ramped at 0.45 m/s² (issue 16's limit 0.5): after 0.5 s the
    base is at about 0.225 m/s, not at the command, and the meter's peak is under the limit.
    Control: the command itself is a step (the ramp is the drive's, not the caller's)."""
    r = ideal_robot
    r.set_base_twist(0.6, 0.0, 0.0)
    r.step(0.5)
    b = r.model.joint("base_x").dofadr[0]
    speed = math.hypot(r.data.qvel[b], r.data.qvel[b + 1])
    assert 0.18 < speed < 0.26, speed
    assert r.dynamics.run.base_accel < 0.5
    r.step(1.5)
    speed = math.hypot(r.data.qvel[b], r.data.qvel[b + 1])
    assert abs(speed - 0.6) < 0.01


def test_ideal_odometry_tracks_truth(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    r.set_base_twist(0.25, -0.15, 0.3)
    r.step(3.0)
    pos_err, yaw_err = _err(r.odometry(), r.true_pose())
    assert pos_err < 0.002 and yaw_err < 0.002


def test_with_slip_odometry_drifts_and_ground_truth_does_not(office: World) -> None:
    slip = 0.15
    plan = WorldFaults(slip=WheelSlip(ratio=slip, spread=0.0), noise=SensorNoise())
    r = MujocoRobot(office, seed=3, faults=plan)
    r.set_base_twist(0.4, 0.0, 0.0)
    r.step(UP_TO_SPEED)
    start, odom0 = r.true_pose(), r.odometry()
    r.step(3.0)
    truth, odom = r.true_pose(), r.odometry()
    travelled = truth.x - start.x
    # The floor took 15 % of the wheel motion: the base really moved 85 % of the command ...
    assert abs(travelled - (1 - slip) * 0.4 * 3.0) < 0.02
    # ... while the encoders counted the full spin: odometry believes the commanded distance.
    assert abs((odom.x - odom0.x) - 0.4 * 3.0) < 0.03
    drift, _ = _err(odom, truth)
    assert drift > 0.15
    # Same drive without slip: no drift.
    r0 = MujocoRobot(office, seed=3, faults=WorldFaults.ideal())
    r0.set_base_twist(0.4, 0.0, 0.0)
    r0.step(3.0)
    assert _err(r0.odometry(), r0.true_pose())[0] < 0.002


def test_uneven_slip_bends_the_odometry_path(office: World) -> None:
    plan = WorldFaults(slip=WheelSlip(ratio=0.2, spread=0.8), noise=SensorNoise(encoder=0.01))
    r = MujocoRobot(office, seed=11, faults=plan)
    assert len(set(r.wheel_slip())) == 4
    r.set_base_twist(0.3, 0.0, 0.0)
    r.step(3.0)
    pos_err, yaw_err = _err(r.odometry(), r.true_pose())
    assert pos_err > 0.05 or yaw_err > 0.05


def test_odometry_bias(office: World) -> None:
    plan = WorldFaults(slip=WheelSlip(), noise=SensorNoise(),
                     bias=OdometryBias(radius_scale=1.05, yaw_rate=0.02))
    r = MujocoRobot(office, seed=0, faults=plan)
    start = r.true_pose()
    r.set_base_twist(0.3, 0.0, 0.0)
    r.step(2.0)
    odom, truth = r.odometry(), r.true_pose()
    assert abs(odom.yaw - truth.yaw - 0.04) < 0.005
    assert math.hypot(odom.x - start.x, odom.y - start.y) > 1.04 * (truth.x - start.x)


def test_reset_odometry(ideal_robot: MujocoRobot) -> None:
    ideal_robot.reset_odometry(Pose2D(2.0, 3.0, 0.5))
    assert ideal_robot.odometry() == Pose2D(2.0, 3.0, 0.5)
    assert ideal_robot.true_pose() != ideal_robot.odometry()
