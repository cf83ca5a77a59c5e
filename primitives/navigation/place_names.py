"""Places on a map by name (``start``, ``goal``, a shelf's name) or as ``x,y[,yaw]`` text."""

from __future__ import annotations

import math

from primitives.world_map import Pose2D, WorldMap
from spec.errors import Location, SpecError

__all__ = ["place_names", "resolve_place"]


def place_names(world_map: WorldMap) -> dict[str, Pose2D]:
    """Every named pose: ``start``, ``goal`` and each shelf's stand pose."""
    names = {"start": world_map.start, "goal": world_map.goal}
    names.update({shelf.name: shelf.stand for shelf in world_map.shelves})
    return names


def resolve_place(world_map: WorldMap, text: str, field: str) -> Pose2D:
    """The pose ``text`` names; a bad one is a :class:`SpecError` located in the argument."""
    names = place_names(world_map)
    if text in names:
        return names[text]
    parts = text.split(",")
    try:  # ASCII only: float() would also read fullwidth or Arabic-Indic digits
        values = [float(p) for p in parts] if text.isascii() else []
    except ValueError:
        values = []
    if len(values) in (2, 3) and all(math.isfinite(v) for v in values):
        yaw = math.radians(values[2]) if len(values) == 3 else 0.0
        return Pose2D(values[0], values[1], yaw)
    known = ", ".join(sorted(names))
    raise SpecError(Location(field), "",
                    f"unknown place {text!r} (expected x,y[,yaw_deg] or one of: {known})")
