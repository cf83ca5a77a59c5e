"""Feeling a held object land on a surface, from the wrist force-torque sensor.

A hand lowering a book onto a desk cannot see the moment the desk takes it; it feels it. While
the book hangs in the hand, the wrist carries the weight of the hand and the book; once the desk
bears the book that share comes off the wrist. :class:`LandingDetector` is tared on the first
readings of a guarded lowering (the arm moving slowly, the book hanging still), takes the held
load as the tare less the hand's own weight (:attr:`~primitives.robot.RobotDescription.hand_mass`),
and says *landed* once the vertical load has dropped by at least ``fraction`` of the held load
(and ``min_drop`` newtons) for ``confirm`` readings in a row. It reads only the
:class:`~primitives.robot.Robot` interface, so RELEASE and any placing primitive can use it.

Why not the lift's effort: the lift's position servo works against its own damping and the
arm's inertia as much as against the load, and its effort falls as soon as the lowering slows
down, with the book still in the air (issue 16: books let go 26 mm to 126 mm up).

Example::

    det = LandingDetector(robot)
    while not det.update():   # one reading per control tick while lowering
        ...
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from primitives.arm_kinematics import forward_kinematics
from primitives.robot import Robot

__all__ = ["GRAVITY", "LandingConfig", "LandingDetector", "vertical_load"]

GRAVITY = 9.81  # m/s²


@dataclass(frozen=True, slots=True)
class LandingConfig:
    """When a lowering has landed (see the module docstring).

    ``tare_readings``: readings averaged for the tare; ``fraction``: share of the held load
    the surface must take; ``min_drop``: and at least this much (N), well above the sensor's
    noise; ``confirm``: readings in a row; ``min_load``: a held load (N) below this means
    nothing is held, and nothing can be felt landing.
    """

    tare_readings: int = 5
    fraction: float = 0.5
    min_drop: float = 1.5
    confirm: int = 3
    min_load: float = 1.0

    def __post_init__(self) -> None:
        if self.tare_readings < 1 or self.confirm < 1:
            raise ValueError("tare_readings and confirm must be at least 1")
        if not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"fraction must be in (0, 1], got {self.fraction}")


def vertical_load(robot: Robot, q: Sequence[float] | None = None) -> float:
    """The downward force (N) the hand puts on the wrist, in the base frame (arm joint values
    ``q``, measured ones by default): the wrench's force turned out of the last link's frame."""
    joints = robot.arm_state().positions if q is None else q
    _, rot = forward_kinematics(robot.description, joints)
    f = rot @ np.asarray(robot.wrist_wrench().force, dtype=float)
    return float(-f[2])


class LandingDetector:
    """One guarded lowering's landing detector; call :meth:`update` once per control tick."""

    def __init__(self, robot: Robot, config: LandingConfig = LandingConfig()) -> None:
        self.robot = robot
        self.config = config
        self._tare: list[float] = []
        self._run = 0
        self.landed = False
        self.last_load = 0.0

    @property
    def tare(self) -> float | None:
        """The hand-plus-book load (N) before landing; None while still taring."""
        if len(self._tare) < self.config.tare_readings:
            return None
        return sum(self._tare) / len(self._tare)

    @property
    def held_load(self) -> float:
        """The held object's weight as the tare says (N); 0 before the tare is done."""
        tare = self.tare
        if tare is None:
            return 0.0
        return max(0.0, tare - self.robot.description.hand_mass * GRAVITY)

    @property
    def holding_something(self) -> bool:
        return self.held_load >= self.config.min_load

    @property
    def taken(self) -> float:
        """How much of the tared load (N) has come off the wrist at the last reading."""
        tare = self.tare
        return 0.0 if tare is None else tare - self.last_load

    def update(self) -> bool:
        """Read the sensor once; True from the reading that confirms the landing on."""
        if self.landed:
            return True
        load = vertical_load(self.robot)
        self.last_load = load
        cfg = self.config
        if len(self._tare) < cfg.tare_readings:
            self._tare.append(load)
            return False
        if not self.holding_something:
            return False
        need = max(cfg.min_drop, cfg.fraction * self.held_load)
        self._run = self._run + 1 if self.taken >= need else 0
        if self._run >= cfg.confirm:
            self.landed = True
        return self.landed
