"""Whether a base-camera frame could correct the pose estimate at all, before it is taken.

MOVE_TO fuses the map landmarks its :class:`~primitives.navigation.landmarks.MarkerDetector`
finds in a frame with :func:`~primitives.navigation.localisation.correct`, which rejects a
sighting whose normalised innovation squared exceeds the χ² gate. A frame in which every
landmark's sighting would be rejected, or could not be made, changes nothing: the estimate
after it is the estimate before it. :class:`SightingGate` finds such frames from the estimate
alone, so that they need not be rendered, read back and searched (most of a short mission's
CPU in simulation: docs/performance.md, issue 13 session 6).

The argument, per landmark, from the code of the detector and of :func:`correct`:

* A sighting's bearing is the horizontal direction of a ray through a pixel of the frame (the
  marker centre, inside the frame since all four corners must be), so it lies in the frame's
  azimuth span ``[a_min, a_max]`` (the extremes over its border rays, in the base frame).
  Its range is at most ``MarkerParams.max_range``, and — when the elevation cue is used
  (``|Δz| > min_height_gap``) — at least ``|Δz| / max tan(elevation)`` over the frame.
* For a 2-vector innovation ν and a positive-definite ``S``, ``νᵀS⁻¹ν ≥ ν_i² / S_ii``
  (Cauchy–Schwarz). ``S_ii`` is the pose covariance projected on that component plus the
  sighting's noise, which the detector bounds above (its σ grows with range; taken at
  ``max_range`` and at the frame's flattest ray). So if the predicted bearing lies farther
  than ``sqrt(gate · S_bb)`` outside the azimuth span, or the predicted range farther than
  ``sqrt(gate · S_rr)`` outside the range interval, every sighting of that landmark is rejected.

A frame is skipped only when that holds for every map landmark: then the skipped frame would
not have moved the estimate, whatever its pixels. (The noise draws of the frames not taken are
not made, so later frames get other noise: same distribution, the same seed gives the same run.)
Nothing about occlusion or marker size is assumed — those only make a real frame see less.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.navigation.landmarks import MarkerDetector
from primitives.navigation.localisation import LANDMARK_GATE, PoseEstimate, expected_observation
from primitives.navigation.tracking import wrap_angle
from primitives.robot import CameraImage
from primitives.world_map import Landmark

__all__ = ["SightingGate"]

_BORDER_SAMPLES = 9  # points per image edge at which the frame's rays are taken


@dataclass(frozen=True, slots=True)
class SightingGate:
    """The frame geometry of one base camera (from a frame it delivered) and the detector's
    noise bounds; :meth:`may_correct` says whether a frame could change an estimate.

    Example::

        gate = SightingGate.from_frame(detector, image)
        if gate.may_correct(est):
            for s in detector.detect(robot.camera_image("base")): ...
    """

    detector: MarkerDetector
    width: int
    height: int
    fovy_deg: float
    azimuth_min: float
    azimuth_max: float
    max_tan_elevation: float
    min_horizontal: float
    gate: float = LANDMARK_GATE
    size_margin: float = 1.1

    @staticmethod
    def from_frame(detector: MarkerDetector, image: CameraImage,
                   gate: float = LANDMARK_GATE) -> SightingGate:
        """The gate for frames shaped like ``image`` (its size and reported field of view)."""
        h, w = int(image.pixels.shape[0]), int(image.pixels.shape[1])
        f = image.focal_px
        us = np.linspace(0.0, w - 1.0, _BORDER_SAMPLES)
        vs = np.linspace(0.0, h - 1.0, _BORDER_SAMPLES)
        border = np.concatenate([
            np.stack([us, np.zeros_like(us)], 1), np.stack([us, np.full_like(us, h - 1.0)], 1),
            np.stack([np.zeros_like(vs), vs], 1), np.stack([np.full_like(vs, w - 1.0), vs], 1)])
        cam = np.stack([(border[:, 0] - (w - 1) / 2.0) / f, (border[:, 1] - (h - 1) / 2.0) / f,
                        np.ones(len(border))], 1)
        rays = cam @ detector.rotation.T  # base frame, x forward, y left, z up
        horiz = np.hypot(rays[:, 0], rays[:, 1])
        az = np.arctan2(rays[:, 1], rays[:, 0])
        # The flattest ray of the whole frame is on its border or at its centre column.
        centre = detector.rotation @ np.array([0.0, 0.0, 1.0])
        min_h = float(min(horiz.min(), math.hypot(centre[0], centre[1])))
        return SightingGate(detector, w, h, float(image.fovy_deg), float(az.min()),
                            float(az.max()), float(np.abs(rays[:, 2] / horiz).max()), min_h, gate)

    def fits(self, image: CameraImage) -> bool:
        """Whether ``image`` has the size and field of view this gate was made for."""
        return (int(image.pixels.shape[1]), int(image.pixels.shape[0])) == (
            self.width, self.height) and float(image.fovy_deg) == self.fovy_deg

    def may_correct(self, est: PoseEstimate) -> bool:
        """False only if no map landmark can give a sighting :func:`correct` would accept
        from ``est`` (module docstring); True otherwise."""
        p = self.detector.params
        f = 0.5 * self.height / math.tan(math.radians(self.fovy_deg) / 2.0)
        ang = p.sigma_px / f
        sigma_b = math.hypot(ang / max(self.min_horizontal, 1e-9) * math.sqrt(2.0) / 2.0,
                             p.floor_bearing)
        P = est.pose_cov
        R = p.max_range
        for lm in self.detector.landmarks.values():
            try:
                r_hat, b_hat, J = expected_observation(est.pose, (lm.x, lm.y),
                                                       self.detector.sensor_offset)
            except ValueError:
                return True
            s = J @ P @ J.T
            dz = lm.z - self.detector.camera_height
            elevation = abs(dz) > p.min_height_gap  # which range cue the detector uses
            sigma = (R * R + dz * dz) * (p.sigma_px_elevation / f) / abs(dz) if elevation \
                else R * R * ang / lm.size + p.size_bias * R
            sigma_r = math.hypot(sigma, p.floor_range)
            if b_hat < self.azimuth_min:
                off_b = abs(wrap_angle(self.azimuth_min - b_hat))
            elif b_hat > self.azimuth_max:
                off_b = abs(wrap_angle(b_hat - self.azimuth_max))
            else:
                off_b = 0.0
            r_lo = abs(dz) / self.max_tan_elevation if elevation else 0.0
            off_r = max(0.0, r_lo - r_hat, r_hat - R)
            if off_b * off_b <= self.gate * (float(s[1, 1]) + sigma_b * sigma_b) and \
                    off_r * off_r <= self.gate * (float(s[0, 0]) + sigma_r * sigma_r) and \
                    self._large_enough(lm, est, r_hat, b_hat, s, f):
                return True
        return False

    def _large_enough(self, lm: Landmark, est: PoseEstimate, r_hat: float, b_hat: float,
                      s: npt.NDArray[np.float64], f: float) -> bool:
        """Whether the marker can appear with the detector's ``min_side_px`` from anywhere
        within 4σ of ``est``: its mean side is about ``f·size·(1 + cos φ)/(2·D) · m(θ)`` px
        (φ its incidence, D its distance, θ its angle off the optical axis: a square's two
        sides across the tilt shrink by cos φ; off-axis the image scale grows by 1/cos²θ
        radially and 1/cos θ across, ``m`` their mean), here with φ and θ 4σ + 5° in the
        marker's favour, D 4σ + 0.1 m nearer, and the whole ``size_margin`` larger. Unlike
        the gate test this is a model of the image, not of the code: docs/decisions.md has
        the frames it was checked on."""
        p = self.detector.params
        spread = 4.0 * math.sqrt(max(float(s[1, 1]), 0.0)) + math.radians(5.0)
        r_min = max(r_hat - 4.0 * math.sqrt(max(float(s[0, 0]), 0.0)) - 0.1, 0.05)
        dz = lm.z - self.detector.camera_height
        c, sn = math.cos(est.pose.yaw), math.sin(est.pose.yaw)
        ox, oy = self.detector.sensor_offset
        cx, cy = est.pose.x + c * ox - sn * oy, est.pose.y + sn * ox + c * oy
        phi = abs(wrap_angle(math.atan2(cy - lm.y, cx - lm.x) - lm.normal_yaw))
        phi_min = max(0.0, phi - spread)
        if phi_min >= math.pi / 2:
            return False  # the camera is behind the marker's face
        fwd = self.detector.rotation[:, 2]
        ray = np.array([r_hat * math.cos(b_hat), r_hat * math.sin(b_hat), dz])
        theta = math.acos(max(-1.0, min(1.0, float(ray @ fwd) / float(np.linalg.norm(ray)))))
        theta_max = min(theta + spread, math.radians(80.0))
        ct = math.cos(theta_max)
        side = f * lm.size * (1.0 + math.cos(phi_min)) / (2.0 * math.hypot(r_min, dz)) \
            * (1.0 / ct + 1.0 / (ct * ct)) / 2.0
        return side * self.size_margin >= p.min_side_px
