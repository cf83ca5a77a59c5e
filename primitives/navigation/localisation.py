"""Pose estimation: odometry dead reckoning corrected at landmarks by a small EKF.

The state is the pose (x, y, yaw) plus two *traction factors*: ``k_trans`` and ``k_rot``, the
ratio of true to odometered translation and rotation. Wheel slip is not zero-mean — a slipping
wheel covers less ground than its encoder says — and a filter over the pose alone that models
slip as zero-mean noise lags behind the truth by about ``bias / gain`` (several centimetres at
5 % slip with a camera fix every 0.1 s, measured). Estimating the factors removes that bias
after the first few landmark fixes; they start at 1 and wander slowly (random walk per metre /
radian moved).

- :func:`predict` integrates one odometry increment (body-frame ``dx, dy, dyaw`` measured by the
  wheels, which do not see slip) and grows the covariance in proportion to the motion.
- :func:`correct` fuses one camera observation of a known landmark as range and bearing in the
  robot frame (from a camera at ``sensor_offset`` on the base). Observations whose normalised
  innovation squared exceeds ``gate`` (χ², 2 dof; 13.8 ≈ 99.9 %) are rejected, so a misread
  marker cannot throw the estimate away. Joseph-form update for a symmetric, positive covariance.
- :func:`visible_landmarks` says which landmarks a forward camera can see from a pose (field of
  view, range, and the marker facing the camera), for simulations and for choosing where to look.

Pure maths on immutable values; no simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.navigation.tracking import wrap_angle
from primitives.world_map import Landmark, Pose2D

__all__ = [
    "LANDMARK_GATE", "Correction", "LandmarkNoise", "LandmarkObservation", "OdometryIncrement", "OdometryNoise",
    "PoseEstimate", "correct", "correct_heading", "expected_observation", "predict",
    "visible_landmarks",
]

Matrix = npt.NDArray[np.float64]

#: :func:`correct`'s default χ² gate (2 dof, ≈ 99.9 %) on a landmark's normalised innovation.
LANDMARK_GATE = 13.8


@dataclass(frozen=True, slots=True)
class PoseEstimate:
    """Mean pose, traction factors and the 5×5 covariance over (x, y, yaw, k_trans, k_rot).

    Nested tuples keep it immutable; :attr:`pose_cov` is the 3×3 pose block.
    """

    pose: Pose2D
    k_trans: float
    k_rot: float
    cov: tuple[tuple[float, ...], ...]

    @staticmethod
    def create(
        pose: Pose2D, sigma_xy: float = 0.01, sigma_yaw: float = math.radians(1.0),
        sigma_traction: float = 0.1,
    ) -> PoseEstimate:
        """An estimate at ``pose`` with traction factors 1 ± ``sigma_traction``."""
        return PoseEstimate.from_arrays(
            np.array([pose.x, pose.y, pose.yaw, 1.0, 1.0]),
            np.diag([sigma_xy**2, sigma_xy**2, sigma_yaw**2, sigma_traction**2, sigma_traction**2]),
        )

    @staticmethod
    def from_arrays(mean: Matrix, cov: Matrix) -> PoseEstimate:
        if mean.shape != (5,) or cov.shape != (5, 5):
            raise ValueError("PoseEstimate needs a 5-vector and a 5×5 covariance")
        c = 0.5 * (cov + cov.T)
        return PoseEstimate(
            Pose2D(float(mean[0]), float(mean[1]), wrap_angle(float(mean[2]))),
            float(mean[3]), float(mean[4]),
            tuple(tuple(row) for row in c.tolist()),
        )

    def mean_array(self) -> Matrix:
        return np.array([self.pose.x, self.pose.y, self.pose.yaw, self.k_trans, self.k_rot])

    def cov_array(self) -> Matrix:
        return np.array(self.cov, dtype=np.float64)

    @property
    def pose_cov(self) -> Matrix:
        return self.cov_array()[:3, :3]


@dataclass(frozen=True, slots=True)
class OdometryIncrement:
    """Body-frame motion since the last step, as the wheel encoders report it."""

    dx: float
    dy: float
    dyaw: float


@dataclass(frozen=True, slots=True)
class OdometryNoise:
    """Standard deviations proportional to the motion (slip), plus a small floor per step."""

    frac_trans: float = 0.05
    frac_rot: float = 0.05
    rot_per_trans: float = 0.02  # rad of yaw error per metre travelled
    traction_walk: float = 0.02  # traction-factor random walk per metre (or radian) moved
    floor: float = 1e-5


@dataclass(frozen=True, slots=True)
class LandmarkObservation:
    """Range (m) and bearing (rad, robot frame, CCW from forward) to landmark ``marker_id``."""

    marker_id: int
    range: float
    bearing: float


@dataclass(frozen=True, slots=True)
class LandmarkNoise:
    sigma_range: float = 0.03
    sigma_bearing: float = math.radians(1.5)


@dataclass(frozen=True, slots=True)
class Correction:
    estimate: PoseEstimate
    accepted: bool
    nis: float  # normalised innovation squared (χ² with 2 dof when the models are right)


def predict(est: PoseEstimate, odo: OdometryIncrement, noise: OdometryNoise = OdometryNoise()) -> PoseEstimate:
    """Integrate one odometry increment, scaled by the traction factors, at the midpoint heading."""
    x, y, th, kt, kr = est.mean_array()
    dth = kr * odo.dyaw
    mid = th + 0.5 * dth
    c, s = math.cos(mid), math.sin(mid)
    wx, wy = c * odo.dx - s * odo.dy, s * odo.dx + c * odo.dy  # odometered step, world frame
    dwx, dwy = -s * odo.dx - c * odo.dy, c * odo.dx - s * odo.dy  # its derivative in heading
    mean = np.array([x + kt * wx, y + kt * wy, th + dth, kt, kr])
    F = np.eye(5)
    F[0, 2], F[1, 2] = kt * dwx, kt * dwy
    F[0, 3], F[1, 3] = wx, wy
    F[0, 4], F[1, 4] = kt * dwx * 0.5 * odo.dyaw, kt * dwy * 0.5 * odo.dyaw
    F[2, 4] = odo.dyaw
    # Noise enters through the odometry increment (dx, dy, dyaw) and the factors' random walk.
    G = np.zeros((5, 5))
    G[0, :2], G[1, :2] = kt * np.array([c, -s]), kt * np.array([s, c])
    G[0, 2], G[1, 2], G[2, 2] = kt * dwx * 0.5 * kr, kt * dwy * 0.5 * kr, kr
    G[3, 3] = G[4, 4] = 1.0
    trans = math.hypot(odo.dx, odo.dy)
    q = np.diag([
        (noise.frac_trans * abs(odo.dx)) ** 2 + noise.floor**2,
        (noise.frac_trans * abs(odo.dy)) ** 2 + noise.floor**2,
        (noise.frac_rot * abs(odo.dyaw) + noise.rot_per_trans * trans) ** 2 + noise.floor**2,
        noise.traction_walk**2 * trans,
        noise.traction_walk**2 * abs(odo.dyaw),
    ])
    P = est.cov_array()
    return PoseEstimate.from_arrays(mean, F @ P @ F.T + G @ q @ G.T)


def expected_observation(
    pose: Pose2D, landmark_xy: tuple[float, float], sensor_offset: tuple[float, float] = (0.0, 0.0)
) -> tuple[float, float, Matrix]:
    """Predicted (range, bearing) and its 2×3 Jacobian with respect to (x, y, yaw)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    d = np.array([landmark_xy[0] - pose.x, landmark_xy[1] - pose.y])
    rot_t = np.array([[c, s], [-s, c]])
    q = rot_t @ d - np.asarray(sensor_offset, dtype=np.float64)
    rng = float(np.hypot(*q))
    if rng < 1e-6:
        raise ValueError("landmark coincides with the sensor")
    bearing = math.atan2(q[1], q[0])
    dq = np.zeros((2, 3))
    dq[:, :2] = -rot_t
    dq[:, 2] = np.array([[-s, c], [-c, -s]]) @ d
    J = np.vstack([q / rng, np.array([-q[1], q[0]]) / rng**2]) @ dq
    return rng, bearing, J


def correct(
    est: PoseEstimate,
    obs: LandmarkObservation,
    landmark_xy: tuple[float, float],
    noise: LandmarkNoise = LandmarkNoise(),
    sensor_offset: tuple[float, float] = (0.0, 0.0),
    gate: float = LANDMARK_GATE,
) -> Correction:
    """EKF update with one range–bearing observation of the landmark at ``landmark_xy``.

    Raises:
        ValueError: non-positive or non-finite range, or non-finite bearing.
    """
    if not (math.isfinite(obs.range) and obs.range > 0.0 and math.isfinite(obs.bearing)):
        raise ValueError(f"bad landmark observation {obs}")
    r_hat, b_hat, H3 = expected_observation(est.pose, landmark_xy, sensor_offset)
    H = np.hstack([H3, np.zeros((2, 2))])
    nu = np.array([obs.range - r_hat, wrap_angle(obs.bearing - b_hat)])
    Rm = np.diag([noise.sigma_range**2, noise.sigma_bearing**2])
    P = est.cov_array()
    S = H @ P @ H.T + Rm
    nis = float(nu @ np.linalg.solve(S, nu))
    if nis > gate:
        return Correction(est, False, nis)
    K = P @ H.T @ np.linalg.inv(S)
    mean = est.mean_array() + K @ nu
    A = np.eye(5) - K @ H
    return Correction(PoseEstimate.from_arrays(mean, A @ P @ A.T + K @ Rm @ K.T), True, nis)


def correct_heading(est: PoseEstimate, yaw: float, sigma: float, gate: float = 9.0) -> Correction:
    """EKF update with a direct measurement of the heading (e.g. from the map's walls in a range
    scan), σ ``sigma`` rad; a normalised innovation squared above ``gate`` (χ², 1 dof) is
    rejected.

    Raises:
        ValueError: non-finite ``yaw`` or non-positive ``sigma``.
    """
    if not (math.isfinite(yaw) and math.isfinite(sigma) and sigma > 0.0):
        raise ValueError(f"bad heading measurement {yaw} ± {sigma}")
    P = est.cov_array()
    H = np.zeros((1, 5))
    H[0, 2] = 1.0
    nu = wrap_angle(yaw - est.pose.yaw)
    S = float(P[2, 2]) + sigma**2
    nis = nu * nu / S
    if nis > gate:
        return Correction(est, False, nis)
    K = P @ H.T / S
    A = np.eye(5) - K @ H
    mean = est.mean_array() + K[:, 0] * nu
    return Correction(PoseEstimate.from_arrays(mean, A @ P @ A.T + (K @ K.T) * sigma**2), True, nis)


def visible_landmarks(
    pose: Pose2D,
    landmarks: Sequence[Landmark],
    fov: float = math.radians(90.0),
    max_range: float = 4.0,
    max_incidence: float = math.radians(70.0),
    camera_yaw: float = 0.0,
) -> tuple[Landmark, ...]:
    """Landmarks inside the camera's horizontal field of view and range, facing the camera.

    ``camera_yaw`` is the camera's heading relative to the base. Occlusion is not modelled.
    """
    out = []
    for lm in landmarks:
        dx, dy = lm.x - pose.x, lm.y - pose.y
        dist = math.hypot(dx, dy)
        if not 1e-6 < dist <= max_range:
            continue
        look = math.atan2(dy, dx)
        if abs(wrap_angle(look - pose.yaw - camera_yaw)) > fov / 2:
            continue
        if abs(wrap_angle(look + math.pi - lm.normal_yaw)) > max_incidence:
            continue
        out.append(lm)
    return tuple(out)
