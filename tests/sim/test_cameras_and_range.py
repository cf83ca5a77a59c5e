"""Sensors against the geometry: range readings, the hand camera on the target, landmarks."""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt
import pytest

from primitives.robot import CameraImage
from primitives.world_map import Pose2D
from sim.arm_pose import face_book, look_at_book, place_base
from sim.faults import SensorNoise, WheelSlip, WorldFaults
from sim.known_map import CatalogueEntry, known_map, target_entry
from sim.mujoco_robot import MujocoRobot
from sim.world import World


def _wall_distance(world: World, pose: Pose2D, angle: float) -> float:
    """Distance from ``pose`` along ``angle`` (base frame) to the room's inner wall faces."""
    r = world.room
    a = pose.yaw + angle
    c, s = math.cos(a), math.sin(a)
    ts = []
    if c > 1e-9:
        ts.append((r.xmax - pose.x) / c)
    if c < -1e-9:
        ts.append((r.xmin - pose.x) / c)
    if s > 1e-9:
        ts.append((r.ymax - pose.y) / s)
    if s < -1e-9:
        ts.append((r.ymin - pose.y) / s)
    return min(ts)


@pytest.mark.parametrize("noise", [0.0, 0.003], ids=["ideal", "nominal-noise"])
def test_range_to_a_wall_matches_geometry_within_1cm(office: World, noise: float) -> None:
    plan = WorldFaults(slip=WheelSlip(), noise=SensorNoise(range=noise))
    robot = MujocoRobot(office, seed=5, faults=plan)
    pose = Pose2D(1.2, 1.5, 0.4)  # open floor near the south-west corner
    place_base(robot, pose)
    scan = robot.range_scan()
    checked = 0
    for angle, rng in zip(scan.angles, scan.ranges):
        expected = _wall_distance(office, pose, angle)
        heading = pose.yaw + angle
        hx = pose.x + expected * math.cos(heading)
        hy = pose.y + expected * math.sin(heading)
        # From here, rays ending on the west wall below y = 3 (the door starts at 3.05) or on
        # the south wall west of x = 3.5 cross only open floor.
        on_west = abs(hx - office.room.xmin) < 1e-6 and hy < 3.0
        on_south = abs(hy - office.room.ymin) < 1e-6 and hx < 3.5
        if on_west or on_south:
            assert abs(rng - expected) < 0.01, (angle, rng, expected)
            checked += 1
    assert checked >= 20


def test_range_sees_a_known_obstacle_face(ideal_robot: MujocoRobot) -> None:
    # The table is 1.2 × 0.8 at (3.6, 3.0): its west face is at x = 3.0.
    place_base(ideal_robot, Pose2D(2.0, 3.0, 0.0))
    scan = ideal_robot.range_scan()
    forward = scan.angles.index(min(scan.angles, key=abs))
    assert abs(scan.ranges[forward] - 1.0) < 0.01


def _match(img: CameraImage, entry: CatalogueEntry, distance: float
           ) -> tuple[float, tuple[float, float]]:
    """Normalised cross-correlation of the catalogue spine, scaled to its expected size."""
    f = img.focal_px
    w = round(f * entry.thickness / distance)
    h = round(f * entry.height / distance)
    tpl = cv2.resize(entry.image, (w, h), interpolation=cv2.INTER_AREA)
    res = cv2.matchTemplate(np.asarray(img.pixels), tpl, cv2.TM_CCOEFF_NORMED)
    _, best, _, loc = cv2.minMaxLoc(res)
    return float(best), (loc[0] + w / 2, loc[1] + h / 2)


def _hand_view(robot: MujocoRobot, book: str, distance: float) -> CameraImage:
    shelf = next(s for s in robot.world.shelves if any(book in row for row in s.rows))
    face_book(robot, book, shelf.stand_distance + 0.01)
    assert look_at_book(robot, book, distance) < 0.01
    img = robot.camera_image("hand")
    assert img is not None
    return img


def test_hand_camera_at_a_known_pose_shows_the_target(ideal_robot: MujocoRobot) -> None:
    entry = target_entry(ideal_robot.world)
    img = _hand_view(ideal_robot, entry.id, 0.3)
    assert img.pixels.shape == (480, 640, 3)
    score, centre = _match(img, entry, 0.3)
    assert score > 0.85
    assert math.dist(centre, (320, 240)) < 20  # the spine is where the camera points
    # The look-alike on the first shelf resembles the target but matches clearly worse.
    look_alike, _ = _match(_hand_view(ideal_robot, "a05", 0.3), entry, 0.3)
    assert 0.4 < look_alike < score - 0.1
    # An unrelated spine does not match.
    other, _ = _match(_hand_view(ideal_robot, "a01", 0.3), entry, 0.3)
    assert other < 0.6


def _aruco_ids(pixels: npt.NDArray[np.uint8]) -> set[int]:
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(pixels, cv2.COLOR_RGB2GRAY))
    return set() if ids is None else {int(i) for i in ids.ravel()}


def test_base_camera_reads_a_wall_landmark(ideal_robot: MujocoRobot) -> None:
    lm = next(m for m in known_map(ideal_robot.world).landmarks if m.name == "west_south")
    place_base(ideal_robot, Pose2D(lm.x + 1.7, lm.y, math.pi))
    img = ideal_robot.camera_image("base")
    assert img is not None
    assert lm.marker_id in _aruco_ids(np.asarray(img.pixels))
