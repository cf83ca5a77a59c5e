"""The appearance gap's pure parts (issue 16): the sensor model, the catalogue photo, the map
error and the fault-file fields. Each is checked to change what it should, to be the same for
the same seed, and (the planted control) to be exactly the ideal thing when switched off."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from sim.appearance import (
    AppearanceGap,
    CameraNoise,
    TemplatePhoto,
    corrupt_frame,
    motion_blur_px,
    photo_rng,
    spine_photo,
)
from sim.fault_file import parse_sim_faults, sim_faults_from_json, sim_faults_to_json
from sim.known_map import catalogue_entry, known_map
from sim.spine_textures import catalogue_image
from sim.world_loader import DEFAULT_WORLD, load_world
from spec.errors import Location, SpecError


@pytest.fixture(scope="module")
def scene() -> np.ndarray:
    rng = np.random.default_rng(3)
    img = cv2.resize(rng.integers(0, 256, (24, 32, 3), dtype=np.uint8), (320, 240),
                     interpolation=cv2.INTER_CUBIC)
    return np.ascontiguousarray(img)


def test_sensor_model_off_is_the_render_itself(scene: np.ndarray) -> None:
    off = AppearanceGap.none().camera
    rng = np.random.default_rng(1)
    out = corrupt_frame(scene, off, rng)
    assert np.array_equal(out, scene)
    assert rng.random() == np.random.default_rng(1).random()  # and it drew nothing


def test_sensor_model_is_deterministic_per_seed_and_changes_the_frame(scene: np.ndarray) -> None:
    noise = CameraNoise()
    a = corrupt_frame(scene, noise, np.random.default_rng(5), (1.5, -2.0), (2.0, 1.0))
    b = corrupt_frame(scene, noise, np.random.default_rng(5), (1.5, -2.0), (2.0, 1.0))
    c = corrupt_frame(scene, noise, np.random.default_rng(6), (1.5, -2.0), (2.0, 1.0))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.abs(a.astype(int) - scene).mean() > 2.0


def test_noise_is_read_plus_shot() -> None:
    """On a flat grey frame the noise variance is read² + shot × level (no exposure change)."""
    noise = CameraNoise(read=2.0, shot=0.04, exposure=0.0, shutter_s=0.0)
    for level in (40, 200):
        flat = np.full((200, 200, 3), level, np.uint8)
        out = corrupt_frame(flat, noise, np.random.default_rng(level)).astype(float)
        expect = math.sqrt(2.0 ** 2 + 0.04 * level)
        assert abs(out.std() - expect) < 0.1 * expect
        assert abs(out.mean() - level) < 0.1


def test_motion_blur_follows_the_camera_motion() -> None:
    noise = CameraNoise()
    still = motion_blur_px(np.zeros(6), 433.0, noise)
    assert still == (0.0, 0.0)
    lift = motion_blur_px(np.array([0, 0, 0, 0, 0.1, 0]), 433.0, noise)  # moving up (cam y)
    assert abs(lift[0]) < 1e-9 and abs(abs(lift[1]) - 433 * 0.1 / 0.4 * 0.01) < 1e-9
    pan = motion_blur_px(np.array([0, 0.2, 0, 0, 0, 0]), 433.0, noise)  # yaw about cam y
    assert abs(abs(pan[0]) - 433 * 0.2 * 0.01) < 1e-9 and abs(pan[1]) < 1e-9


def test_calibration_draws_the_base_camera_only_on_request() -> None:
    from sim.appearance import Calibration, draw_calibration

    off = draw_calibration(Calibration(), np.random.default_rng(2))
    on = draw_calibration(Calibration(base_camera=True), np.random.default_rng(2))
    assert off.focal_scale["base"] == 1.0 and off.principal_shift["base"] == (0.0, 0.0)
    assert on.focal_scale["base"] != 1.0 and on.hand_eye_rotvec == off.hand_eye_rotvec
    assert on.focal_scale["hand"] == off.focal_scale["hand"] != 1.0
    assert abs(off.focal_scale["hand"] - 1.0) <= 0.02
    assert all(abs(v) <= 0.003 for v in off.hand_eye_shift)
    assert all(abs(v) <= math.radians(1.0) for v in off.hand_eye_rotvec)


def test_catalogue_photo_is_not_the_texture() -> None:
    world = load_world(DEFAULT_WORLD)
    book = world.book(world.target)
    texture = catalogue_image(book)
    assert np.array_equal(catalogue_entry(world, book.id).image, texture)  # control: no gap
    gap = AppearanceGap()
    photo = catalogue_entry(world, book.id, gap, seed=4).image
    assert photo.shape == texture.shape
    assert np.array_equal(photo, catalogue_entry(world, book.id, gap, seed=4).image)
    assert not np.array_equal(photo, catalogue_entry(world, book.id, gap, seed=5).image)
    diff = np.abs(photo.astype(int) - texture)
    assert diff.mean() > 3.0
    # Still a photo of the same spine: the grey images correlate well, but not perfectly.
    g1 = cv2.cvtColor(photo, cv2.COLOR_RGB2GRAY).astype(np.float32)
    g0 = cv2.cvtColor(texture, cv2.COLOR_RGB2GRAY).astype(np.float32)
    ncc = float(cv2.matchTemplate(g1, g0, cv2.TM_CCOEFF_NORMED)[0, 0])
    assert 0.7 < ncc < 0.995
    none = spine_photo(texture, AppearanceGap.none().template, photo_rng(4, book.id))
    assert np.array_equal(none, texture)
    assert TemplatePhoto().jpeg_quality > 0


def test_known_map_furniture_is_off_within_the_bounds() -> None:
    world = load_world(DEFAULT_WORLD)
    exact = known_map(world)
    assert known_map(world, AppearanceGap.none(), 3) == exact  # control
    told = known_map(world, AppearanceGap(), 3)
    assert told == known_map(world, AppearanceGap(), 3)
    assert told != known_map(world, AppearanceGap(), 4)
    assert told.landmarks == exact.landmarks and told.start == exact.start
    moved = 0
    for a, b in zip(told.shelves, exact.shelves):
        dx, dy = a.footprint.cx - b.footprint.cx, a.footprint.cy - b.footprint.cy
        dyaw = math.degrees(a.footprint.yaw - b.footprint.yaw)
        assert abs(dx) <= 0.03 + 1e-9 and abs(dy) <= 0.03 + 1e-9 and abs(dyaw) <= 2.0 + 1e-9
        moved += math.hypot(dx, dy) > 1e-4
        assert a.boards == b.boards  # heights are not part of the error
    assert moved == len(exact.shelves)
    assert told.goal != exact.goal  # the desk is furniture too


def test_fault_file_appearance_fields() -> None:
    f = parse_sim_faults("kind: sim-faults\nappearance:\n  camera: false\n"
                         "  calibration: {focal: 0.01}\n")
    gap = f.plan.appearance
    assert gap.camera == AppearanceGap.none().camera
    assert gap.calibration.focal == 0.01 and gap.calibration.principal_px == 3.0
    assert gap.template == AppearanceGap().template
    assert parse_sim_faults("kind: sim-faults\n").plan.appearance == AppearanceGap()
    assert parse_sim_faults("kind: sim-faults\nappearance: false\n").plan.appearance \
        == AppearanceGap.none()
    back = sim_faults_from_json(sim_faults_to_json(f), Location("t"))
    assert back.plan == f.plan
    old = sim_faults_to_json(f)
    del old["appearance"]  # a trace written before the gap existed replays without it
    assert sim_faults_from_json(old, Location("t")).plan.appearance == AppearanceGap.none()


@pytest.mark.parametrize(("text", "message"), [
    ("appearance:\n  camera: {read: 80}\n", "3:18: appearance.camera.read: must be <= 50"),
    ("appearance:\n  map: {positon_m: 0.01}\n", "3:9: appearance.map.positon_m: unknown field"),
    ("appearance:\n  template: {jpeg_quality: 0.5}\n",
     "appearance.template.jpeg_quality: expected an integer"),
    ("appearance:\n  calibration: {hand_eye_deg: -1}\n", "must be >= 0"),
    ("appearance: 3\n", "appearance: expected a mapping"),
    ("appearance:\n  calibration: {base_camera: 1}\n", "base_camera: expected true or false"),
])
def test_bad_appearance_values_are_located(text: str, message: str) -> None:
    with pytest.raises(SpecError) as err:
        parse_sim_faults("kind: sim-faults\n" + text, "plan.yaml")
    assert message in str(err.value) and str(err.value).startswith("plan.yaml:")
