"""The meter of the robot's dynamics (issue 16: lift ≤ 0.15 m/s; base acceleration ≤ 0.5 m/s²,
≤ 0.3 with a book): what the physics did, beside the drives that limit it (``sim.drive_limits``).

:class:`DynamicsMeter` measures what the physics did, from MuJoCo's true velocities: the lift's
speed and the base's linear acceleration (world frame, at its centre) over
every encoder period; a payload at the wrist (:func:`loaded`) marks the base samples taken
"with a book". Each primitive run's peaks are in its measure, the run's in ``run.json``, the
campaign's in its summary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PAYLOAD_N", "DynamicsMeter", "Peaks", "loaded"]

#: Newtons the wrist reads beyond the hand's own weight that count as a payload: the lightest
#: book (0.45 kg) adds 4.4 N; the empty hand's reading swings by well under 2 N as the arm moves.
PAYLOAD_N = 2.0


def loaded(wrist_force: float, hand_weight: float) -> bool:
    """Whether the vertical part of the wrist's load (N) says the hand carries something."""
    return wrist_force - hand_weight > PAYLOAD_N


@dataclass(frozen=True, slots=True)
class Peaks:
    """The fastest lift (m/s) and the largest base accelerations (m/s², linear at the base's
    centre, world frame) over a stretch of simulated time; ``base_accel_loaded`` only counts
    the samples taken with a payload at the wrist."""

    lift_speed: float = 0.0
    base_accel: float = 0.0
    base_accel_loaded: float = 0.0

    def worst(self, other: Peaks) -> Peaks:
        return Peaks(max(self.lift_speed, other.lift_speed),
                     max(self.base_accel, other.base_accel),
                     max(self.base_accel_loaded, other.base_accel_loaded))


class DynamicsMeter:
    """Ground truth of the drives: fed the true lift speed and the true base velocity every
    encoder period (10 ms: the acceleration is the velocity change over it); keeps the peaks
    since :meth:`restart` and over the whole run. Reads nothing from a noise stream."""

    def __init__(self) -> None:
        self.run = Peaks()
        self._window = Peaks()
        self._v: tuple[float, float] | None = None

    def restart(self) -> None:
        """Start a new window (a primitive's run); the run's peaks are kept."""
        self._window = Peaks()

    @property
    def window(self) -> Peaks:
        return self._window

    def lift(self, speed: float) -> None:
        s = abs(speed)
        if s > self._window.lift_speed:
            self._window = Peaks(s, self._window.base_accel, self._window.base_accel_loaded)
            self.run = self.run.worst(self._window)

    def base(self, vx: float, vy: float, dt: float, is_loaded: bool) -> None:
        if self._v is not None:
            a = math.hypot(vx - self._v[0], vy - self._v[1]) / dt
            w = self._window
            if a > w.base_accel or (is_loaded and a > w.base_accel_loaded):
                self._window = Peaks(w.lift_speed, max(w.base_accel, a),
                                     max(w.base_accel_loaded, a) if is_loaded
                                     else w.base_accel_loaded)
                self.run = self.run.worst(self._window)
        self._v = (vx, vy)

    def teleported(self) -> None:
        """The base was moved by hand: the next velocity is not an acceleration from this one."""
        self._v = None
