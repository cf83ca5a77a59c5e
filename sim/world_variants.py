"""Randomised variants of a world for grasp campaigns: book sizes, spacing and placement.

:func:`grasp_variant` takes a world and a seed and returns a new :class:`~sim.world.World` in
which one row of the target's shelf is re-drawn: which book of the row is the target, every
book's size and mass, the free space between neighbours (``book_gap``), and each book's
placement off its nominal slot (the target by up to ±1 cm in and across and ±3° in yaw, its
neighbours by less). Draws that would leave two books closer than ``min_clearance`` are drawn
again, so a variant never starts with books interpenetrating. Everything comes from the seed.

The variant is pure data; building it is the ordinary ``MujocoRobot(variant, ...)``. Nothing
here touches a running simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.world import BookOffset, BookSpec, World, shelf_inner_width

__all__ = ["MissionRanges", "VariantRanges", "grasp_variant", "mission_variant", "move_target"]


@dataclass(frozen=True, slots=True)
class VariantRanges:
    """Uniform ranges of a grasp variant (metres, radians, kg/m³)."""

    gap: tuple[float, float] = (0.032, 0.05)
    thickness: tuple[float, float] = (0.022, 0.045)
    depth: tuple[float, float] = (0.16, 0.23)
    height: tuple[float, float] = (0.20, 0.29)
    density: tuple[float, float] = (400.0, 600.0)
    target_shift: float = 0.01
    target_yaw: float = math.radians(3.0)
    neighbour_shift: float = 0.004
    neighbour_yaw: float = math.radians(2.0)
    min_clearance: float = 0.012


def _lateral_extent(b: BookSpec, off: BookOffset, centre_y: float) -> tuple[float, float]:
    """The book's footprint extent along the row (shelf-frame y) once turned by its yaw."""
    c, s = abs(math.cos(off.yaw)), abs(math.sin(off.yaw))
    half = c * b.thickness / 2 + s * b.depth / 2
    y = centre_y + off.across
    return y - half, y + half


def grasp_variant(world: World, seed: int, ranges: VariantRanges = VariantRanges(), *,
                  max_draws: int = 100) -> World:
    """A variant of ``world`` for grasping the target (see the module docstring).

    Raises:
        ValueError: the world's target is on no shelf, or no valid draw was found.
    """
    shelf_name = world.target_shelf()
    if shelf_name is None:
        raise ValueError(f"world {world.name!r}: the target {world.target!r} is on no shelf")
    shelf = world.shelf(shelf_name)
    row = next(r for r in shelf.rows if world.target in r)
    rng = np.random.default_rng(seed)
    by_id = {b.id: b for b in world.catalogue}
    for _ in range(max_draws):
        gap = float(rng.uniform(*ranges.gap))
        target = row[int(rng.integers(len(row)))]
        books: dict[str, BookSpec] = {}
        for bid in row:
            t, d, h = (float(rng.uniform(*ranges.thickness)), float(rng.uniform(*ranges.depth)),
                       float(rng.uniform(*ranges.height)))
            mass = float(rng.uniform(*ranges.density)) * t * d * h
            books[bid] = replace(by_id[bid], thickness=t, depth=d, height=h, mass=mass)
        offsets: list[BookOffset] = []
        for bid in row:
            shift, turn = ((ranges.target_shift, ranges.target_yaw) if bid == target
                           else (ranges.neighbour_shift, ranges.neighbour_yaw))
            offsets.append(BookOffset(bid, float(rng.uniform(-shift, shift)),
                                      float(rng.uniform(-shift, shift)),
                                      float(rng.uniform(-turn, turn))))
        total = sum(books[b].thickness for b in row) + gap * (len(row) - 1)
        if total + 2 * ranges.target_shift > shelf_inner_width(shelf) - 0.04:
            continue
        # Nominal centres along the row (as sim.world.book_placements lays them out).
        y = -total / 2
        extents = []
        for bid, off in zip(row, offsets):
            b = books[bid]
            extents.append(_lateral_extent(b, off, y + b.thickness / 2))
            y += b.thickness + gap
        if all(extents[i + 1][0] - extents[i][1] >= ranges.min_clearance
               for i in range(len(extents) - 1)):
            catalogue = tuple(books.get(b.id, b) for b in world.catalogue)
            return replace(world, catalogue=catalogue, target=target, book_gap=gap,
                           offsets=tuple(offsets), name=f"{world.name}-grasp{seed}")
    raise ValueError(f"no valid grasp variant of {world.name!r} in {max_draws} draws")


def move_target(world: World, shelf_name: str, slot: int | None = None) -> World:
    """``world`` with the target swapped into ``shelf_name`` (pure data; the map is unchanged).

    The target trades places with the book of that shelf closest to it in thickness (or the one
    at ``slot`` of the target's board index, when given), so every row keeps its width.

    Raises:
        ValueError: no such shelf, or the target is on no shelf.
    """
    here = world.target_shelf()
    if here is None:
        raise ValueError(f"world {world.name!r}: the target {world.target!r} is on no shelf")
    if shelf_name == here:
        return world
    dest = world.shelf(shelf_name)  # KeyError names a missing shelf
    target = world.book(world.target)
    candidates = [b for row in dest.rows for b in row]
    if slot is not None:
        board = next(i for i, r in enumerate(world.shelf(here).rows) if world.target in r)
        row = dest.rows[min(board, len(dest.rows) - 1)]
        other = row[slot % len(row)]
    else:
        other = min(candidates, key=lambda b: (abs(world.book(b).thickness - target.thickness), b))
    swap = {world.target: other, other: world.target}
    shelves = tuple(replace(s, rows=tuple(tuple(swap.get(b, b) for b in r) for r in s.rows))
                    for s in world.shelves)
    return replace(world, shelves=shelves, name=f"{world.name}-{shelf_name}")


@dataclass(frozen=True, slots=True)
class MissionRanges:
    """How :func:`mission_variant` varies a world: the target's placement off its slot, its
    neighbours', and whether the target may change shelves."""

    target_along: float = 0.002      # deeper into / out of the shelf (APPROACH measures the
    target_across: float = 0.008     #   spine's depth from the shelf face, see docs/mission.md)
    target_yaw: float = math.radians(1.0)
    neighbour_shift: float = 0.003
    move_shelf: bool = True


def mission_variant(world: World, seed: int, ranges: MissionRanges = MissionRanges()) -> World:
    """A random world for mission campaigns: which shelf holds the target (and which slot),
    and every book of the target's row a little off its slot. Everything from ``seed``."""
    rng = np.random.default_rng([seed, 8])
    out = world
    # A target on the desk (issue 13's book_return) goes back to its own slot: the mission
    # names that shelf, so its home is not moved.
    if ranges.move_shelf and world.target not in world.desk_books:
        shelf = world.shelves[int(rng.integers(len(world.shelves)))].name
        out = move_target(world, shelf, int(rng.integers(6)))
    name = out.target_shelf()
    assert name is not None
    row = next(r for r in out.shelf(name).rows if out.target in r)
    offsets = []
    for bid in row:
        n = ranges.neighbour_shift
        along, across, turn = ((ranges.target_along, ranges.target_across, ranges.target_yaw)
                               if bid == out.target else (n, n, 0.0))
        offsets.append(BookOffset(bid, float(rng.uniform(-along, along)),
                                  float(rng.uniform(-across, across)),
                                  float(rng.uniform(-turn, turn))))
    return replace(out, offsets=tuple(offsets), name=f"{world.name}-mission{seed}")
