"""SightingGate: a base-camera frame is skipped only when no sighting it could give would pass
the EKF's gate — checked against :func:`correct` itself, over every bearing and range the
frame can report, with the detector's largest noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from primitives.navigation.landmarks import MarkerDetector
from primitives.navigation.localisation import (
    LandmarkNoise,
    LandmarkObservation,
    PoseEstimate,
    correct,
)
from primitives.navigation.sighting_gate import SightingGate
from primitives.robot import CameraImage
from primitives.world_map import Landmark, Pose2D
from sim.robot_model import DESCRIPTION

WALL = Landmark("east", 4.0, 0.0, 1.2, math.pi, 0)  # on the east wall, facing west


def _gate(marker: Landmark = WALL, size: bool = False) -> SightingGate:
    """The gate for a 320x240, 60 deg frame; ``size=False`` turns its image-size test off
    (``size_margin`` huge) so that only the EKF-gate argument is exercised."""
    detector = MarkerDetector([marker], DESCRIPTION)
    frame = CameraImage(0.0, "base", np.zeros((240, 320, 3), np.uint8), 60.0)
    gate = SightingGate.from_frame(detector, frame)
    return gate if size else dataclasses.replace(gate, size_margin=1e6)


def _est(yaw_deg: float, sigma_yaw_deg: float = 1.0, x: float = 0.0) -> PoseEstimate:
    return PoseEstimate.create(Pose2D(x, 0.0, math.radians(yaw_deg)), 0.02,
                               math.radians(sigma_yaw_deg))


def _any_accepted(gate: SightingGate, est: PoseEstimate) -> bool:
    """Whether some observation the frame could report passes correct()'s gate (a grid over
    the frame's azimuth span and the detector's ranges, with a generous noise)."""
    noise = LandmarkNoise(0.07, math.radians(0.4))
    for b in np.linspace(gate.azimuth_min, gate.azimuth_max, 17):
        for r in np.linspace(0.2, gate.detector.params.max_range, 16):
            obs = LandmarkObservation(WALL.marker_id, float(r), float(b))
            if correct(est, obs, (WALL.x, WALL.y), noise,
                       sensor_offset=gate.detector.sensor_offset).accepted:
                return True
    return False


def test_the_frame_geometry_comes_from_the_frame() -> None:
    gate = _gate()
    # 60 deg vertical at 4:3, pitched up: a little wider than the 37.6 deg half-width level.
    assert math.radians(37.0) < gate.azimuth_max < math.radians(50.0)
    assert abs(gate.azimuth_min + gate.azimuth_max) < 1e-9
    assert gate.fits(CameraImage(1.0, "base", np.zeros((240, 320, 3), np.uint8), 60.0))
    assert not gate.fits(CameraImage(1.0, "base", np.zeros((480, 640, 3), np.uint8), 60.0))


def test_facing_the_marker_the_frame_is_taken() -> None:
    gate = _gate()
    for yaw in (0.0, 30.0, -40.0):
        assert gate.may_correct(_est(yaw)), yaw
        assert _any_accepted(gate, _est(yaw))


def test_a_skipped_frame_could_not_have_corrected() -> None:
    """Wherever the gate says no, correct() rejects every observation the frame could give."""
    gate = _gate()
    skipped = 0
    for yaw in range(-180, 180, 30):
        est = _est(float(yaw))
        if not gate.may_correct(est):
            skipped += 1
            assert not _any_accepted(gate, est), yaw
    assert skipped >= 6  # facing away from the only marker: most headings skip


def test_uncertainty_and_range_keep_frames() -> None:
    """Controls: the same heading away from the marker is taken when the heading is uncertain
    enough for the marker to be in view, and a marker beyond the detector's range skips."""
    gate = _gate()
    away = 90.0
    assert not gate.may_correct(_est(away))
    assert gate.may_correct(_est(away, sigma_yaw_deg=30.0))
    assert _any_accepted(gate, _est(away, sigma_yaw_deg=30.0))
    far = _est(0.0, x=4.0 - gate.detector.params.max_range - 1.0)
    assert not gate.may_correct(far)
    assert not _any_accepted(gate, far)


def test_markers_too_small_or_too_oblique_to_read_skip() -> None:
    """The image-size test: a 0.2 m marker squarely ahead is read at 2-3 m (11 px at ~3.8 m
    on this camera), not at 5.5 m; nor at 3.7 m seen at 85 deg incidence (while squarely it is). Control: the same
    estimates with the size test off keep every frame (the EKF gate alone would take them)."""
    ahead = _gate(size=True)
    for x, taken in ((4.0 - 2.0, True), (4.0 - 3.0, True), (4.0 - 5.5, False)):
        assert ahead.may_correct(_est(0.0, x=x)) is taken, x
        assert _gate().may_correct(_est(0.0, x=x))
    # The marker turned 85 deg away from the robot on the same wall spot, 3.7 m ahead.
    slanted = Landmark("slanted", 4.0, 0.0, 1.2, math.pi - math.radians(85.0), 0)
    assert ahead.may_correct(_est(0.0))
    assert not _gate(slanted, size=True).may_correct(_est(0.0))
    assert _gate(slanted).may_correct(_est(0.0))
    # Uncertainty works for the marker: the far one is taken again with a 0.5 m sigma.
    far = PoseEstimate.create(Pose2D(4.0 - 5.5, 0.0, 0.0), 0.5, math.radians(1.0))
    assert ahead.may_correct(far)
