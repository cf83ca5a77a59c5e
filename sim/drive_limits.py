"""The drives' dynamics limits (issue 16): what the robot's motor controllers allow, whatever a
primitive commands.

A real mobile manipulator's base driver ramps its wheel speeds and its lift controller moves at a
rated speed; a primitive (built in or a plug-in) commands a twist or a lift target and the drive
gets there within its limits. The simulated drives do the same, every physics step:

- the base's delivered velocity (world frame, at its centre) moves toward the commanded one by at
  most :data:`BASE_RAMP` m/s² — :data:`BASE_RAMP_LOADED` while the wrist carries a payload
  (``sim.dynamics.loaded``, read from the robot's own wrist force sensor);
- the lift's position setpoint moves toward its target at most :data:`LIFT_RAMP` m/s.

The ramps sit a margin under the limits the meter checks (:data:`BASE_ACCEL`,
:data:`BASE_ACCEL_LOADED`, :data:`LIFT_SPEED`): the servos' tracking error and contacts add a
little to what the setpoint does. The yaw rate is not ramped (docs/simulation.md).
"""

from __future__ import annotations

import math

__all__ = ["BASE_ACCEL", "BASE_ACCEL_LOADED", "BASE_RAMP", "BASE_RAMP_LOADED", "LIFT_RAMP",
           "LIFT_SPEED", "toward", "toward_scalar"]

#: the limits (issue 16): base linear acceleration (m/s²), with a book, and lift speed (m/s)
BASE_ACCEL = 0.5
BASE_ACCEL_LOADED = 0.3
LIFT_SPEED = 0.15

#: what the drives' setpoints do, a margin under the limits
BASE_RAMP = 0.45
BASE_RAMP_LOADED = 0.27
LIFT_RAMP = 0.14


def toward(current: tuple[float, float], target: tuple[float, float],
           max_step: float) -> tuple[float, float]:
    """``current`` moved toward ``target`` by at most ``max_step`` (Euclidean)."""
    dx, dy = target[0] - current[0], target[1] - current[1]
    d = math.hypot(dx, dy)
    if d <= max_step:
        return target
    k = max_step / d
    return (current[0] + dx * k, current[1] + dy * k)


def toward_scalar(current: float, target: float, max_step: float) -> float:
    """``current`` moved toward ``target`` by at most ``max_step``."""
    return max(current - max_step, min(current + max_step, target))
