"""The robot's dynamics meter (issue 16: lift ≤ 0.15 m/s; base acceleration ≤ 0.5 m/s², ≤ 0.3
with a book), measured from MuJoCo's true velocities by ``sim.dynamics.DynamicsMeter``, and
the drives that keep to them (``sim.drive_limits``). The meter's tests take the drives' limits
away (a drive without them is the planted bug the meter must see): a fast lift, a hard base
start, and "with a book" only while the wrist carries something. The drives' tests send the
same commands with the limits in place and measure the peaks under the bars."""

from __future__ import annotations

import pytest

import sim.mujoco_robot as mujoco_robot
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_STOWED

LIFT_BAR = 0.15
BASE_BAR = 0.5
BASE_BAR_BOOK = 0.3


def _no_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("BASE_RAMP", "BASE_RAMP_LOADED", "LIFT_RAMP"):
        monkeypatch.setattr(mujoco_robot, name, 1e6)


def test_the_meter_sees_the_lift_move_fast_and_slow(ideal_robot: MujocoRobot,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    _no_limits(monkeypatch)
    r = ideal_robot
    r.set_arm_targets((0.65, *ARM_STOWED[1:]))  # one step command: the servo rushes there
    r.step(2.0)
    fast = r.dynamics.window.lift_speed
    assert fast > 2 * LIFT_BAR, fast
    r.dynamics.restart()
    for k in range(1, 101):  # 0.1 m in 2 s: 0.05 m/s
        r.set_arm_targets((0.65 - 0.001 * k, *ARM_STOWED[1:]))
        r.step(0.02)
    slow = r.dynamics.window.lift_speed
    assert 0.03 < slow < 0.08, slow
    assert r.dynamics.run.lift_speed == fast  # the run keeps its worst


def test_the_meter_sees_a_hard_base_start_and_what_the_wrist_carries(
        ideal_robot: MujocoRobot, monkeypatch: pytest.MonkeyPatch) -> None:
    _no_limits(monkeypatch)
    r = ideal_robot
    r.set_base_twist(0.6, 0.0, 0.0)  # a step to full speed: far over the bar
    r.step(0.3)
    r.set_base_twist(0.0, 0.0, 0.0)
    r.step(0.3)
    assert r.dynamics.window.base_accel > 2 * BASE_BAR
    assert r.dynamics.window.base_accel_loaded == 0.0  # the hand carries nothing
    r.dynamics.restart()
    monkeypatch.setattr(mujoco_robot, "loaded", lambda force, hand: True)
    r.set_base_twist(0.3, 0.0, 0.0)
    r.step(0.3)
    assert r.dynamics.window.base_accel_loaded == r.dynamics.window.base_accel > BASE_BAR_BOOK


def test_the_drives_keep_the_same_commands_under_the_bars(ideal_robot: MujocoRobot,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The step commands the meter's tests send, with the drives' limits in place."""
    r = ideal_robot
    r.set_arm_targets((0.65, *ARM_STOWED[1:]))
    r.step(6.0)
    assert abs(r.arm_state().positions[0] - 0.65) < 0.01  # it gets there, in its own time
    assert 0.12 < r.dynamics.run.lift_speed < LIFT_BAR
    r.set_base_twist(0.6, 0.0, 0.0)
    r.step(2.0)
    r.set_base_twist(0.0, 0.0, 0.0)
    r.step(2.0)
    assert 0.4 < r.dynamics.run.base_accel < BASE_BAR
    r.dynamics.restart()
    monkeypatch.setattr(mujoco_robot, "loaded", lambda force, hand: True)
    r.set_base_twist(0.3, 0.0, 0.0)
    r.step(2.0)
    assert 0.2 < r.dynamics.window.base_accel_loaded < BASE_BAR_BOOK
