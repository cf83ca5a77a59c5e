"""TURN(HALF): turn the robot's base in place by half a turn — a primitive plug-in for aprim.

A plain module outside the aprim package. The binding names the class as
``turn_plugin:TurnInPlace`` and the predicate as ``turn_plugin:facing``; aprim imports
them from the binding's folder when a run starts.
"""

from __future__ import annotations

import math

from primitives.base import ActionPrimitive, Call, Status
from primitives.robot import Robot
from primitives.world_map import WorldMap

#: How far each parameter turns, counter-clockwise (radians).
TURNS = {"HALF": math.pi, "QUARTER": math.pi / 2}


def wrap(angle: float) -> float:
    """An angle in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


class TurnInPlace(ActionPrimitive):
    """Turn on the spot under linear feedback on the odometry heading error.

    Success: within ``tolerance`` of the goal heading for ``settle_ticks`` ticks.
    Fail: not there after ``timeout_s`` (the wheels slip, something holds the base); the
    restore turns back to the start heading. Give up: the restore cannot get back either.
    """

    dt = 0.02            # control period (s)
    gain = 2.0           # rad/s of turn rate per rad of heading error
    max_rate = 1.2       # rad/s
    tolerance = math.radians(0.5)
    settle_ticks = 10
    timeout_s = 15.0

    def __init__(self, robot: Robot, world_map: WorldMap) -> None:
        self.robot = robot          # the Robot interface: sensors in, commands out
        self.world_map = world_map  # what the robot is told about the world (unused here)
        self.message = ""

    def start(self, call: Call) -> None:
        if call.param not in TURNS:
            raise ValueError(f"TURN: unknown parameter {call.param!r} (expected one of "
                             f"{', '.join(TURNS)})")
        self.t0 = self.robot.time
        self.start_yaw = self.robot.odometry().yaw
        self.goal_yaw = wrap(self.start_yaw + TURNS[call.param])
        self.settled = 0
        self.message = ""

    def _toward(self, yaw: float) -> bool:
        """One control tick toward heading ``yaw``; True once it has settled there."""
        error = wrap(yaw - self.robot.odometry().yaw)
        if abs(error) <= self.tolerance:
            self.settled += 1
            rate = 0.0
        else:
            self.settled = 0
            rate = max(-self.max_rate, min(self.max_rate, self.gain * error))
        self.robot.set_base_twist(0.0, 0.0, rate)
        self.robot.step(self.dt)
        return self.settled >= self.settle_ticks

    def step(self) -> Status:
        if self._toward(self.goal_yaw):
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            self.message = "turned"
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        if self.robot.time - self.t0 > self.timeout_s:
            self.message = f"not turned after {self.timeout_s:.0f} s"
            return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        self.settled = 0
        deadline = self.robot.time + self.timeout_s
        while self.robot.time < deadline:
            if self._toward(self.start_yaw):
                self.robot.set_base_twist(0.0, 0.0, 0.0)
                return None
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        self.message = "could not turn back to the start heading"
        return Status.GIVEUP

    def feedback(self) -> str:
        return self.message

    def elapsed(self) -> float:
        return self.robot.time - self.t0


def facing(view: object) -> str:
    """The mission's ``facing``, read from ground truth by the monitor (never by the robot):
    ``out`` within 20 degrees of the start heading, ``back`` within 20 degrees of its
    opposite, ``sideways`` otherwise (no value of the mission: a contract violation)."""
    pose = view.base_pose()  # type: ignore[attr-defined]
    start = view.world.start  # type: ignore[attr-defined]
    off = abs(wrap(pose.yaw - start.yaw))
    if off <= math.radians(20):
        return "out"
    if off >= math.radians(160):
        return "back"
    return "sideways"
