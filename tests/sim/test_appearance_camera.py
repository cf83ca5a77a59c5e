"""The appearance gap on the robot's observation path (issue 16): ``camera_image`` hands out
the sensor's frame, not the render, from a camera that is not where, or what, the robot's
calibration says. Controls: with the gap off the frame is the render, byte for byte."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from sim import MujocoRobot, WorldFaults
from sim.appearance import AppearanceGap
from sim.robot_model import ARM_JOINTS, DESCRIPTION
from sim.world import World

ROOT = Path(__file__).resolve().parents[2]


SMALL = (160, 120)  # the hand camera at a quarter of its size: the same path, cheaper


def _render(robot: MujocoRobot) -> np.ndarray:
    """The hand camera's plain render (the robot's own renderer for the hand camera's size)."""
    return robot.renderer(*SMALL).render(robot.data, "hand_cam")


def test_gap_off_frame_is_the_render(office: World) -> None:
    robot = MujocoRobot(office, seed=3, faults=WorldFaults.ideal(), hand_camera_size=SMALL)
    try:
        frame = robot.camera_image("hand")
        assert frame is not None
        assert np.array_equal(frame.pixels, _render(robot))
        assert frame.fovy_deg == 58.0
    finally:
        robot.close()


def test_gap_frame_is_deterministic_per_seed_and_not_the_render(office: World) -> None:
    frames = []
    for seed in (3, 3, 4):
        robot = MujocoRobot(office, seed=seed, hand_camera_size=SMALL)  # default plan: gap on
        try:
            frame = robot.camera_image("hand")
            assert frame is not None and frame.fovy_deg == 58.0  # the nominal calibration
            frames.append((frame.pixels.copy(), _render(robot)))
        finally:
            robot.close()
    (a, render_a), (b, _), (c, _) = frames
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.abs(a.astype(int) - render_a).mean() > 1.0  # noise, exposure, principal point


def test_camera_is_miscalibrated_within_the_bounds(office: World) -> None:
    robot = MujocoRobot(office, seed=7)
    try:
        m = robot.model
        true_fovy = float(m.cam_fovy[m.camera("hand_cam").id])
        scale = math.tan(math.radians(29.0)) / math.tan(math.radians(true_fovy / 2))
        assert 0.98 <= scale <= 1.02 and scale != 1.0
        assert scale == pytest.approx(robot.calibration.focal_scale["hand"])
        nominal = MujocoRobot(office, seed=7, faults=WorldFaults.ideal())
        hc = m.camera("hand_cam").id
        shift = np.asarray(m.cam_pos[hc]) - nominal.model.cam_pos[hc]
        assert 0.0 < np.abs(shift).max() <= 0.003 * math.sqrt(3) + 1e-9
        dot = abs(float(np.dot(m.cam_quat[hc], nominal.model.cam_quat[hc])))
        angle = math.degrees(2 * math.acos(min(1.0, dot)))
        assert 0.0 < angle <= math.sqrt(3) + 1e-6
        assert robot.description == DESCRIPTION == nominal.description  # the URDF is nominal
        assert all(abs(s) <= 3.0 for s in robot.calibration.principal_shift["hand"])
        nominal.close()
    finally:
        robot.close()


@pytest.mark.slow  # the unit tests check the blur itself; this the camera's velocity
def test_a_moving_camera_blurs(office: World) -> None:
    gap = AppearanceGap.none()
    blur_only = dataclasses.replace(gap, camera=dataclasses.replace(gap.camera, shutter_s=0.01))
    robot = MujocoRobot(office, seed=1, faults=dataclasses.replace(
        WorldFaults.ideal(), appearance=blur_only), hand_camera_size=SMALL)
    try:
        still = robot.camera_image("hand")
        for joint in ARM_JOINTS[1:3]:  # shoulder yaw and pitch
            robot.data.qvel[robot.model.joint(joint).dofadr[0]] = 2.0
        mujoco.mj_forward(robot.model, robot.data)
        moving = robot.camera_image("hand")
        assert still is not None and moving is not None
        assert np.array_equal(still.pixels, _render(robot))  # still: nothing to blur
        diff = np.abs(moving.pixels.astype(int) - still.pixels)
        assert diff.mean() > 0.2
    finally:
        robot.close()


@pytest.mark.slow  # a CLI start-up (~5-10 s on the shared machine)
def test_bad_appearance_field_on_the_command_line(tmp_path: Path) -> None:
    plan = tmp_path / "plan.yaml"
    plan.write_text("kind: sim-faults\nappearance:\n  lighting: {intensity: 2}\n")
    done = subprocess.run([sys.executable, "-m", "aprim", "run", "--faults", str(plan),
                           "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl",
                                             "PATH": "/usr/bin:/bin"}, timeout=120)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert lines == [f"{plan}:3:25: appearance.lighting.intensity: must be <= 0.9, got 2"]
    assert not (tmp_path / "out").exists()
