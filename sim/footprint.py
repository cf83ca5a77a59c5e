"""Footprints on the floor: oriented rectangles, and whether two of them overlap.

Used where the simulator puts something on the floor by hand (an obstacle a fault brings in):
a person sets a box down beside a robot, never on it. The test is the separating-axis theorem
for two rectangles (exact; each is given by its centre, half sizes and yaw).

Example::

    a = Footprint(0.0, 0.0, 0.0, 0.3, 0.25)
    b = Footprint(0.7, 0.0, 0.5, 0.2, 0.2)
    a.inflated(0.1).overlaps(b)   # False: 0.1 m clear all round
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Footprint"]


@dataclass(frozen=True, slots=True)
class Footprint:
    x: float
    y: float
    yaw: float
    half_x: float
    half_y: float

    def inflated(self, margin: float) -> Footprint:
        return Footprint(self.x, self.y, self.yaw, self.half_x + margin, self.half_y + margin)

    def _axes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (c, s), (-s, c)

    def _radius_along(self, ax: float, ay: float) -> float:
        (ux, uy), (vx, vy) = self._axes()
        return (self.half_x * abs(ux * ax + uy * ay)
                + self.half_y * abs(vx * ax + vy * ay))

    def overlaps(self, other: Footprint) -> bool:
        """True when the two rectangles share any area (touching edges count as clear)."""
        dx, dy = other.x - self.x, other.y - self.y
        for ax, ay in (*self._axes(), *other._axes()):
            if abs(dx * ax + dy * ay) >= self._radius_along(ax, ay) + other._radius_along(ax,
                                                                                          ay):
                return False  # a separating axis
        return True
