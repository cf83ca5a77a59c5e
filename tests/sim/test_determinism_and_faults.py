"""Same seed, same simulation step for step; every fault hook does what it says."""

from __future__ import annotations

import math

import numpy as np

from primitives.world_map import Pose2D
from sim.appearance import AppearanceGap
from sim.arm_pose import place_base
from sim.faults import (
    BookPush,
    CameraFault,
    ObstacleAppears,
    Occlusion,
    SensorNoise,
    TargetFault,
    WheelSlip,
    WorldFaults,
)
from sim.ground_truth import ground_truth
from sim.mujoco_robot import MujocoRobot
from sim.world import World

NOISY = WorldFaults(slip=WheelSlip(ratio=0.1, jitter=0.01),
                  noise=SensorNoise(encoder=0.02, range=0.01, range_dropout=0.05, joint=0.001))


def _run(world: World, seed: int, steps: int = 60) -> list[np.ndarray]:
    robot = MujocoRobot(world, seed=seed, faults=NOISY)
    trace = []
    for k in range(steps):
        robot.set_base_twist(0.3 * math.cos(0.1 * k), 0.2 * math.sin(0.07 * k), 0.3)
        robot.set_arm_targets([0.1, 0.2 * math.sin(0.1 * k), -1.2, 2.0, 0.3, 0.0])
        robot.step(0.02)
        o = robot.odometry()
        scan = robot.range_scan().ranges
        trace.append(np.concatenate([robot.data.qpos, robot.data.qvel, [o.x, o.y, o.yaw],
                                     np.nan_to_num(scan, posinf=-1.0),
                                     robot.arm_state().positions]))
    return trace


def test_same_seed_same_simulation_step_for_step(office: World) -> None:
    a, b = _run(office, 42), _run(office, 42)
    for k, (x, y) in enumerate(zip(a, b)):
        assert np.array_equal(x, y), f"runs diverge at step {k}"
    c = _run(office, 43)
    assert not np.array_equal(a[-1], c[-1])  # the seed matters, so the check above can fail


def test_hidden_obstacle_appears_on_time(office: World) -> None:
    plan = WorldFaults(slip=WheelSlip(), noise=SensorNoise(),
                     obstacles=(ObstacleAppears("cart", at=0.5),))
    robot = MujocoRobot(office, seed=0, faults=plan)
    place_base(robot, Pose2D(1.2, 2.6, 0.0))  # the cart's west face will be at x = 2.1
    angles = robot.range_scan().angles
    forward = angles.index(min(angles, key=abs))
    before = robot.range_scan().ranges[forward]
    robot.step(0.4)
    assert robot.range_scan().ranges[forward] == before
    robot.step(0.2)
    assert abs(robot.range_scan().ranges[forward] - 0.9) < 0.01
    assert before > 2.0


def test_target_absent_and_moved(office: World) -> None:
    gone = MujocoRobot(office, seed=0, faults=WorldFaults(target=TargetFault("absent", at=0.1)))
    assert ground_truth(gone)["target_on_shelf"] == office.shelves[1].name
    gone.step(0.5)
    assert ground_truth(gone)["target_on_shelf"] == ""
    moved = MujocoRobot(office, seed=0,
                        faults=WorldFaults(target=TargetFault("moved", swap_with="c03")))
    moved.step(1.0)
    assert ground_truth(moved)["target_on_shelf"] == "shelf_c"
    body = moved.book_body(office.target)
    assert np.linalg.norm(moved.data.qvel[moved.model.body_dofadr[body]:][:6]) < 1e-3  # settled


def test_push_on_a_book(office: World) -> None:
    plan = WorldFaults(pushes=(BookPush(at=0.2, duration=0.3, force=(-8.0, 0.0, 0.0)),))
    robot = MujocoRobot(office, seed=0, faults=plan)
    body = robot.book_body(office.target)
    x0 = robot.data.xpos[body].copy()
    robot.step(0.15)
    assert np.allclose(robot.data.xpos[body], x0, atol=1e-6)
    robot.step(1.0)
    assert np.linalg.norm(robot.data.xpos[body] - x0) > 0.02  # pushed off its place
    assert not robot.data.xfrc_applied[body].any()  # and the push ended


def test_camera_dropout_and_occlusion(office: World) -> None:
    plan = WorldFaults(cameras=(CameraFault("hand", dropout=1.0),
                              CameraFault("base", occlusions=(Occlusion(0.0, 0.5),))))
    robot = MujocoRobot(office, seed=0, faults=plan)
    assert robot.camera_image("hand") is None
    img = robot.camera_image("base")
    assert img is not None
    patch = np.asarray(img.pixels)[60:180, 80:240]
    assert (patch == 90).all()
    robot.step(0.6)
    later = robot.camera_image("base")
    assert later is not None and not (np.asarray(later.pixels)[60:180, 80:240] == 90).all()


def test_range_noise_and_dropout(office: World) -> None:
    plan = WorldFaults(noise=SensorNoise(range=0.05, range_dropout=0.5))
    robot = MujocoRobot(office, seed=1, faults=plan)
    ranges = np.array(robot.range_scan().ranges)
    assert 0.3 < np.isinf(ranges).mean() < 0.7
    ideal = np.array(MujocoRobot(office, seed=1, faults=WorldFaults.ideal()).range_scan().ranges)
    both = np.isfinite(ranges) & np.isfinite(ideal)
    assert 0.02 < np.std(ranges[both] - ideal[both]) < 0.08


def test_pixel_noise(office: World) -> None:
    noisy = MujocoRobot(office, seed=0, faults=WorldFaults(noise=SensorNoise(pixel=8.0),
                                                         appearance=AppearanceGap.none()))
    clean = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    a, b = noisy.camera_image("base"), clean.camera_image("base")
    assert a is not None and b is not None
    diff = np.asarray(a.pixels, float) - np.asarray(b.pixels, float)
    assert 5.0 < diff.std() < 10.0

