"""The heading from the room's walls in a range scan: a second, camera-free yaw reference.

A single landmark fixes range and bearing, two of the pose's three degrees of freedom; what it
leaves open is a turn about the landmark (position along a circle plus the matching heading).
A mecanum base whose wheels slip unequally turns a little while it translates (about 1–2° per
metre at 5 % slip with ±50 % spread between wheels), the wheels do not see it, and that error
feeds exactly the open direction: measured 5–6 cm of position error on a 3 m leg with one
landmark in view. The walls close it: the map's room is a rectangle, so every wall the scanner
sees is a line of known direction. Scan points placed with the estimated pose lie on a wall
line rotated by the heading error; a total-least-squares line fit per wall gives that error
directly.

Points are assigned to a wall when they lie within ``tol`` of it, away from the corners, and
farther than ``box_clear`` from every known box; points more than ``outlier`` off a first fit
(an unknown object by the wall) are dropped; a wall needs ``min_points`` of them spanning
``min_span``. Walls are combined weighted by their fit variance. Returns (heading, σ) or None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.navigation.map_geometry import MapGeometry
from primitives.navigation.tracking import wrap_angle
from primitives.world_map import Pose2D

__all__ = ["WallParams", "wall_heading"]


@dataclass(frozen=True, slots=True)
class WallParams:
    tol: float = 0.12
    box_clear: float = 0.25
    min_points: int = 6
    min_span: float = 0.8
    sigma_range: float = 0.01  # per-point noise assumed for the fit (sensor + modelling)
    sigma_floor: float = math.radians(0.15)
    max_error: float = math.radians(8.0)
    outlier: float = 0.03  # m off the first fit: dropped before the second


_DEFAULT = WallParams()


def wall_heading(
    angles: npt.ArrayLike,
    ranges: npt.ArrayLike,
    pose: Pose2D,
    geometry: MapGeometry,
    params: WallParams = _DEFAULT,
) -> tuple[float, float] | None:
    """The base heading the walls say, and its σ (rad); None if no wall is seen well enough.

    ``angles``/``ranges``: a planar scan from the base centre (non-finite ranges ignored);
    ``pose``: the estimate the points are placed with.
    """
    ang = np.asarray(angles, dtype=np.float64).ravel()
    rng = np.asarray(ranges, dtype=np.float64).ravel()
    ok = np.isfinite(rng) & (rng > 0.0)
    th = ang[ok] + pose.yaw
    pts = np.stack([pose.x + rng[ok] * np.cos(th), pose.y + rng[ok] * np.sin(th)], axis=1)
    if len(pts) == 0:
        return None
    xmin, ymin, xmax, ymax = geometry.bounds
    inside = (pts[:, 0] > xmin - params.tol) & (pts[:, 0] < xmax + params.tol) \
        & (pts[:, 1] > ymin - params.tol) & (pts[:, 1] < ymax + params.tol)
    far = geometry.box_distance(pts) > params.box_clear
    walls = ((0, xmin), (0, xmax), (1, ymin), (1, ymax))  # (coordinate fixed, value)
    errs, weights = [], []
    for axis, value in walls:
        sel = inside & far & (np.abs(pts[:, axis] - value) < params.tol)
        # Not in the corners, where the perpendicular walls' returns come within tol too.
        other = pts[:, 1 - axis]
        lo, hi = (ymin, ymax) if axis == 0 else (xmin, xmax)
        sel &= (other - lo > 2 * params.tol) & (hi - other > 2 * params.tol)
        q = pts[sel]
        if len(q) < params.min_points:
            continue
        q = _inliers(q, params.outlier)
        if len(q) < params.min_points:
            continue
        along = q[:, 1 - axis]
        span = float(along.max() - along.min())
        if span < params.min_span:
            continue
        fitted = _line_angle(q - q.mean(axis=0))
        wall_dir = math.pi / 2 if axis == 0 else 0.0
        e = wrap_angle(2.0 * (fitted - wall_dir)) / 2.0  # a line's direction is mod π
        if abs(e) > params.max_error:
            continue
        var = params.sigma_range**2 * 12.0 / (len(q) * span**2)
        errs.append(e)
        weights.append(1.0 / var)
    if not errs:
        return None
    w = np.asarray(weights)
    e_hat = float(np.dot(w, errs) / w.sum())
    sigma = math.hypot(math.sqrt(1.0 / float(w.sum())), params.sigma_floor)
    return wrap_angle(pose.yaw - e_hat), sigma


def _inliers(q: npt.NDArray[np.float64], tol: float) -> npt.NDArray[np.float64]:
    """The points within ``tol`` of their own total-least-squares line."""
    c = q - q.mean(axis=0)
    a = _line_angle(c)
    resid = np.abs(c @ np.array([-math.sin(a), math.cos(a)]))
    return np.asarray(q[resid <= tol], dtype=np.float64)


def _line_angle(c: npt.NDArray[np.float64]) -> float:
    """The direction (mod π) of the total-least-squares line through the centred points ``c``:
    the scatter matrix's principal axis, in closed form (what an SVD of ``c`` gives, without
    its cost at every camera period)."""
    sxx, syy, sxy = float(c[:, 0] @ c[:, 0]), float(c[:, 1] @ c[:, 1]), float(c[:, 0] @ c[:, 1])
    return 0.5 * math.atan2(2.0 * sxy, sxx - syy)
