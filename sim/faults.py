"""Fault plans: what goes wrong in a simulated run, when, and with which random numbers.

A :class:`WorldFaults` is pure data; ``sim.MujocoRobot`` applies it. Every random draw comes from
a ``numpy.random.Generator`` spawned from the robot's explicit seed, one stream per channel
(:func:`streams`), so enabling camera noise does not change the wheel slip of the same seed.

- :class:`WheelSlip` — each wheel loses a fraction of its motion to the floor; the base moves
  less than commanded while the encoders count the full spin, so odometry over-estimates.
- :class:`OdometryBias` — a wrong wheel radius and a constant yaw-rate error in the estimate.
- :class:`SensorNoise` — Gaussian noise on encoders, ranges, joint readings and pixels;
  range rays dropping out (reported as ``inf``).
- :class:`CameraFault` — frames not delivered (dropout) and occluding patches in time windows.
- :class:`ObstacleAppears` — a hidden obstacle of the world moved into place at a given time.
- :class:`TargetFault` — the target book removed from the world, or swapped with another book.
- :class:`BookPush` — an external force on a book (the held one, by default) for a while.
- :class:`~sim.appearance.AppearanceGap` — the template is a photo, cameras are noisy and
  miscalibrated, the lights vary and the known map is off (on by default; ``sim.appearance``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from sim.appearance import AppearanceGap

__all__ = [
    "BookPush",
    "CameraFault",
    "WorldFaults",
    "ObstacleAppears",
    "Occlusion",
    "OdometryBias",
    "SensorNoise",
    "Streams",
    "TargetFault",
    "WheelSlip",
    "streams",
]


@dataclass(frozen=True, slots=True)
class WheelSlip:
    """``ratio``: mean fraction of wheel motion lost (0.1 = 10 %); each wheel's own ratio is drawn
    once in ``ratio × (1 ± spread)``; ``jitter`` is the std of a per-step change of it."""

    ratio: float = 0.0
    spread: float = 0.5
    jitter: float = 0.0


@dataclass(frozen=True, slots=True)
class OdometryBias:
    """``radius_scale``: the wheel radius odometry assumes, relative to the true one;
    ``yaw_rate``: a constant error (rad/s) added to the estimated yaw rate."""

    radius_scale: float = 1.0
    yaw_rate: float = 0.0


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """Standard deviations: ``encoder`` relative to each wheel speed, ``range`` in metres,
    ``joint`` in joint units, ``pixel`` in 0–255 grey levels, ``wrench`` in N (and N·m/10 on
    the torques) on the wrist force-torque sensor; ``range_dropout`` is the probability that
    a ray returns nothing."""

    encoder: float = 0.0
    range: float = 0.0
    range_dropout: float = 0.0
    joint: float = 0.0
    pixel: float = 0.0
    wrench: float = 0.0


@dataclass(frozen=True, slots=True)
class Occlusion:
    """A grey patch over the image in the time window ``[start, end)``; the rectangle is given in
    fractions of the image width/height."""

    start: float
    end: float
    x0: float = 0.25
    y0: float = 0.25
    x1: float = 0.75
    y1: float = 0.75


@dataclass(frozen=True, slots=True)
class CameraFault:
    camera: Literal["hand", "base"]
    dropout: float = 0.0
    occlusions: tuple[Occlusion, ...] = ()


@dataclass(frozen=True, slots=True)
class ObstacleAppears:
    """Move hidden obstacle ``name`` into place at time ``at`` (to its world-file pose, or to
    ``x, y, yaw`` when given)."""

    name: str
    at: float
    x: float | None = None
    y: float | None = None
    yaw: float | None = None


@dataclass(frozen=True, slots=True)
class TargetFault:
    """``absent``: the target book leaves the world at ``at``. ``moved``: it swaps places with
    ``swap_with`` (a book id), or with a book on another shelf chosen from the seed."""

    kind: Literal["absent", "moved"]
    at: float = 0.0
    swap_with: str | None = None


@dataclass(frozen=True, slots=True)
class BookPush:
    """An external force (N, world frame) on ``book`` (the target when None) during
    ``[at, at + duration)``."""

    at: float
    duration: float
    force: tuple[float, float, float]
    book: str | None = None


@dataclass(frozen=True, slots=True)
class WorldFaults:
    """Everything that goes wrong in one run. ``WorldFaults()`` is the nominal robot: a little
    slip and encoder noise (odometry drifts slowly, as on a real base) and the default
    appearance gap (``sim.appearance``), nothing else."""

    slip: WheelSlip = WheelSlip(ratio=0.01)
    bias: OdometryBias = OdometryBias()
    noise: SensorNoise = SensorNoise(encoder=0.005, range=0.003, joint=0.0005, wrench=0.15)
    cameras: tuple[CameraFault, ...] = ()
    obstacles: tuple[ObstacleAppears, ...] = ()
    target: TargetFault | None = None
    pushes: tuple[BookPush, ...] = ()
    appearance: AppearanceGap = AppearanceGap()

    @staticmethod
    def ideal() -> WorldFaults:
        """No slip, no noise, no faults, no appearance gap: sensors report the simulated world
        exactly."""
        return WorldFaults(slip=WheelSlip(), noise=SensorNoise(), appearance=AppearanceGap.none())


@dataclass(frozen=True, slots=True)
class Streams:
    """One independent random stream per fault channel."""

    slip: np.random.Generator
    encoder: np.random.Generator
    range: np.random.Generator
    joint: np.random.Generator
    camera: np.random.Generator
    events: np.random.Generator
    wrench: np.random.Generator
    appearance: np.random.Generator  # drawn once per run: calibration and lighting


def streams(seed: int) -> Streams:
    """The random streams of a run with ``seed``; the same seed gives the same streams (and
    a stream added later leaves the earlier ones as they were: ``spawn`` is indexed)."""
    children = np.random.SeedSequence(seed).spawn(8)
    return Streams(*(np.random.default_rng(c) for c in children))
