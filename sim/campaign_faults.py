"""Random worlds and random faults for simulated mission campaigns, from one seed.

:func:`draw_run` gives run ``seed`` its world (:func:`~sim.world_variants.mission_variant`:
which shelf holds the target, in which slot, every book of its row a little off its slot) and
its fault list — a tuple of independent items, so a failing run can be shrunk by dropping items
(:func:`faults_of` turns any sub-list back into a :class:`~sim.fault_file.SimFaults`):

- ``WheelSlip`` — always (mean ratio drawn in ``slip``);
- ``ObstacleAppears`` — each hidden obstacle of the world with probability ``obstacle``, at a
  random time, at its world-file pose moved by up to ``obstacle_jitter`` m;
- ``TargetFault`` — the target ``absent`` (probability ``absent``, gone from its shelf at a
  random time before ``absent_until``: a book vanishing from the hand is not a fault a real
  world has, and MOVE_TO does not watch the grasp) or
  ``moved`` to another shelf at the start (probability ``moved``);
- ``ForcedFailure`` — 0 to ``max_forced`` primitive failures at random times (a Give up with
  probability ``forced_giveup``);
- ``AppearanceGap`` — always (``appearance``, the default gap): the run's own template photo,
  lighting, camera calibration and map error are drawn from its seed (``sim.appearance``);
  shrinking can drop it (a run without it has no gap).

Times are drawn in ``[0, horizon]`` simulated seconds (a nominal book mission takes ~90 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.appearance import AppearanceGap
from sim.fault_file import SimFaults
from sim.faults import ObstacleAppears, TargetFault, WheelSlip, WorldFaults
from sim.injection import ForcedFailure
from sim.world import World
from sim.world_variants import MissionRanges, mission_variant

__all__ = ["CampaignFaultRanges", "FaultItem", "draw_run", "fault_item_json", "faults_of"]

FaultItem = WheelSlip | ObstacleAppears | TargetFault | ForcedFailure | AppearanceGap


@dataclass(frozen=True, slots=True)
class CampaignFaultRanges:
    slip: tuple[float, float] = (0.0, 0.06)
    obstacle: float = 0.25
    obstacle_jitter: float = 0.3
    absent: float = 0.1
    absent_until: float = 25.0
    moved: float = 0.1
    max_forced: int = 2
    forced_giveup: float = 0.1
    horizon: float = 90.0
    world: MissionRanges = MissionRanges()
    appearance: AppearanceGap | None = AppearanceGap()


def draw_run(world: World, seed: int, ranges: CampaignFaultRanges = CampaignFaultRanges()
             ) -> tuple[World, tuple[FaultItem, ...]]:
    """Run ``seed``'s world and fault list (see the module docstring)."""
    rng = np.random.default_rng([seed, 81])
    w = mission_variant(world, seed, ranges.world)
    items: list[FaultItem] = [WheelSlip(float(rng.uniform(*ranges.slip)))]
    for o in w.obstacles:
        draw = rng.uniform(size=4)
        if o.hidden and not o.present and draw[0] < ranges.obstacle:
            j = ranges.obstacle_jitter
            items.append(ObstacleAppears(o.name, round(float(draw[1] * ranges.horizon), 2),
                                         float(round(o.x + (2 * draw[2] - 1) * j, 3)),
                                         float(round(o.y + (2 * draw[3] - 1) * j, 3))))
    t = rng.uniform(size=2)
    if t[0] < ranges.absent:  # from its shelf: before any pick can start (~30 s at the earliest)
        items.append(TargetFault("absent", round(float(t[1] * ranges.absent_until), 2)))
    elif t[0] < ranges.absent + ranges.moved:
        items.append(TargetFault("moved", 0.0))
    for _ in range(int(rng.integers(ranges.max_forced + 1))):
        f = rng.uniform(size=2)
        items.append(ForcedFailure(round(float(f[0] * ranges.horizon), 2),
                                   "giveup" if f[1] < ranges.forced_giveup else "fail"))
    if ranges.appearance is not None:
        items.append(ranges.appearance)
    return w, tuple(items)


def faults_of(items: tuple[FaultItem, ...]) -> SimFaults:
    """The :class:`SimFaults` of a fault list (no slip item: a slip-free base; no
    appearance item: no appearance gap)."""
    base = WorldFaults()
    slip = next((x for x in items if isinstance(x, WheelSlip)), WheelSlip())
    obstacles = tuple(x for x in items if isinstance(x, ObstacleAppears))
    target = next((x for x in items if isinstance(x, TargetFault)), None)
    forced = tuple(sorted((x for x in items if isinstance(x, ForcedFailure)), key=lambda f: f.at))
    gap = next((x for x in items if isinstance(x, AppearanceGap)), AppearanceGap.none())
    plan = WorldFaults(slip, base.bias, base.noise, (), obstacles, target, (), gap)
    return SimFaults(plan, forced, "campaign")


def fault_item_json(item: FaultItem) -> dict[str, Any]:
    from dataclasses import asdict

    return {"fault": type(item).__name__, **asdict(item)}
