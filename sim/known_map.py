"""What the robot is told about a world: the known map and the catalogue entry of its target.

The known map (:class:`primitives.world_map.WorldMap`) has the room, every known footprint
(shelves, the desk, obstacles not marked ``hidden``), the shelves in file order with their stand
poses and book regions, the landmarks, the start and the goal (the desk's stand pose). It does
*not* say which shelf holds the target, and hidden obstacles are not in it.

The target is given as a catalogue entry: its id, title, spine size and the spine image SEARCH
matches against. None of this is simulator ground truth.

With an :class:`~sim.appearance.AppearanceGap` (a run's ``FaultPlan.appearance``) and the run's
seed, the map's furniture is off its true pose (``gap.map``) and the spine image is a photo of
the texture, not the texture (``gap.template``); without one, both are exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.world_map import Box2D, Landmark, Shelf, WorldMap
from sim.appearance import AppearanceGap, perturb_furniture, photo_rng, spine_photo
from sim.spine_textures import PX_PER_M, catalogue_image
from sim.world import (
    BOARD_THICKNESS,
    World,
    desk_stand,
    landmark_pose,
    shelf_inner_width,
    shelf_stand,
    to_world,
)

__all__ = ["CatalogueEntry", "catalogue_entry", "known_map", "target_entry"]


@dataclass(frozen=True, slots=True)
class CatalogueEntry:
    """A book as the library catalogue describes it; ``image`` is its spine (RGB, top up) at
    ``px_per_m`` pixels per metre, so a matcher can scale it to the expected size in a frame."""

    id: str
    title: str
    thickness: float
    height: float
    image: npt.NDArray[np.uint8]
    px_per_m: float


def _shelf(world: World, index: int) -> Shelf:
    s = world.shelves[index]
    top_row = len(s.rows)
    top = s.boards[top_row] - BOARD_THICKNESS if top_row < len(s.boards) else s.height
    bottom = s.boards[0]
    depth_in = s.depth - 0.02  # in front of the back panel
    cx, cy = to_world(s.x, s.y, s.yaw, s.depth / 2 - depth_in / 2, 0.0)
    return Shelf(
        name=s.name,
        footprint=Box2D(s.name, s.x, s.y, s.depth / 2, s.width / 2, s.yaw),
        stand=shelf_stand(s),
        region_center=(cx, cy, (top + bottom) / 2),
        region_half=(depth_in / 2, shelf_inner_width(s) / 2, (top - bottom) / 2),
        facing_yaw=s.yaw,
        boards=tuple(s.boards[:top_row]),
    )


def known_map(world: World, gap: AppearanceGap | None = None, seed: int = 0) -> WorldMap:
    """The map the robot is given for ``world`` (furniture off by ``gap.map``, drawn from
    ``seed``, when a gap is given).

    ``obstacles`` lists every known footprint (shelves and the desk included, so a planner can
    use it alone); ``Shelf.region_half`` is along the shelf's own axes (depth, width, height),
    like a :class:`Box2D`'s half extents; ``Shelf.facing_yaw`` is the direction the shelf
    front faces (the robot at ``stand`` faces the opposite way).
    """
    if gap is not None:
        world = perturb_furniture(world, gap.map, np.random.default_rng([seed, 0x3A9]))
    r = world.room
    shelves = tuple(_shelf(world, i) for i in range(len(world.shelves)))
    d = world.desk
    obstacles = [s.footprint for s in shelves]
    obstacles.append(Box2D(d.name, d.x, d.y, d.depth / 2, d.width / 2, d.yaw))
    obstacles += [Box2D(o.name, o.x, o.y, o.half_x, o.half_y, o.yaw)
                  for o in world.obstacles if not o.hidden]
    landmarks = []
    for lm in world.landmarks:
        x, y, z, normal = landmark_pose(r, lm)
        landmarks.append(Landmark(lm.name, x, y, z, normal, lm.marker_id, lm.size))
    return WorldMap(r.xmin, r.ymin, r.xmax, r.ymax, tuple(obstacles), shelves, tuple(landmarks),
                    world.start, desk_stand(d))


def target_entry(world: World, gap: AppearanceGap | None = None, seed: int = 0
                 ) -> CatalogueEntry:
    """The catalogue entry of the book the mission must fetch."""
    return catalogue_entry(world, world.target, gap, seed)


def catalogue_entry(world: World, book_id: str, gap: AppearanceGap | None = None,
                    seed: int = 0) -> CatalogueEntry:
    """The catalogue entry of any book of the world (KeyError if it has none); its image is
    the texture itself, or with ``gap`` a photo of it (``gap.template``, drawn from ``seed``
    and the book id)."""
    b = world.book(book_id)
    image = catalogue_image(b)
    if gap is not None:
        image = spine_photo(image, gap.template, photo_rng(seed, b.id))
    return CatalogueEntry(b.id, b.title, b.thickness, b.height, image, PX_PER_M)
