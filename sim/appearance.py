"""The appearance gap: how what the robot is told and sees differs from the simulated world.

An :class:`AppearanceGap` is pure data (a field of :class:`sim.faults.FaultPlan`, on by
default); the functions here apply it, every random draw from an explicit generator:

- :class:`TemplatePhoto` — the catalogue's template is a *photo* of the spine, not the
  texture the renderer draws: colour gain and gamma shift, blur, a small scale and rotation
  error of the spine in the photo, a JPEG re-encode (:func:`spine_photo`).
- :class:`CameraNoise` — read and shot noise, per-frame exposure variation, motion blur while
  the camera moves (:func:`corrupt_frame`), applied where the Robot interface hands out a
  frame (``sim.MujocoRobot.camera_image``).
- :class:`Lighting` — the room's lights brighter or dimmer and tinted, once per run.
- :class:`Calibration` — the primitives' camera model is not the renderer's: focal length and
  principal point off (the hand camera; the base camera on request), the hand camera
  mounted off its nominal place
  (:func:`draw_calibration`; the robot description keeps the nominal values).
- :class:`MapError` — the known map's furniture (shelves, desk, known obstacles) off its true
  pose (:func:`perturb_furniture`, used by ``sim.known_map``).

``AppearanceGap.none()`` is the idealised world of the earlier issues (the control in tests).
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from sim.world import World

__all__ = [
    "AppearanceGap",
    "Calibration",
    "CalibrationDraw",
    "CameraNoise",
    "Lighting",
    "MapError",
    "TemplatePhoto",
    "appearance_from_json",
    "corrupt_frame",
    "draw_calibration",
    "motion_blur_px",
    "perturb_furniture",
    "photo_rng",
    "spine_photo",
]

Image = npt.NDArray[np.uint8]


@dataclass(frozen=True, slots=True)
class TemplatePhoto:
    """The catalogue photo of a spine vs its texture. Each value is the largest error; the
    photo's own error is drawn uniformly within it: per-channel gain ``1 ± colour_gain``,
    gamma ``1 ± gamma``, Gaussian blur σ up to ``blur_px`` (template pixels, 1600 px/m),
    spine scale ``1 ± scale`` and in-plane rotation ``± rotation_deg`` inside the photo's
    frame, then a JPEG re-encode at ``jpeg_quality`` (0: none)."""

    colour_gain: float = 0.08
    gamma: float = 0.15
    blur_px: float = 1.0
    scale: float = 0.02
    rotation_deg: float = 1.0
    jpeg_quality: int = 75


@dataclass(frozen=True, slots=True)
class CameraNoise:
    """Per frame: read noise σ ``read`` grey levels, shot noise of variance ``shot`` × signal
    (grey levels²), an exposure gain drawn in ``1 ± exposure``; motion blur over a shutter of
    ``shutter_s`` seconds, the image motion taken at the centre for a scene ``blur_depth_m``
    away (the hand camera works at 0.3–0.5 m)."""

    read: float = 2.0
    shot: float = 0.04
    exposure: float = 0.10
    shutter_s: float = 0.01
    blur_depth_m: float = 0.4


@dataclass(frozen=True, slots=True)
class Lighting:
    """Once per run: each light's intensity in ``1 ± intensity``, each colour channel
    ``1 ± tint``."""

    intensity: float = 0.3
    tint: float = 0.03


@dataclass(frozen=True, slots=True)
class Calibration:
    """Largest calibration errors (each drawn uniformly within ±): focal length relative
    ``focal``, principal point ``principal_px`` on each axis (the hand camera; the base camera
    too with ``base_camera``); the hand camera's mount ``hand_eye_m`` on each axis and
    ``hand_eye_deg`` about each axis. ``base_camera`` is off by default: MOVE_TO's
    single-marker landmark fix is not robust to it (docs/simulation.md)."""

    focal: float = 0.02
    principal_px: float = 3.0
    hand_eye_m: float = 0.003
    hand_eye_deg: float = 1.0
    base_camera: bool = False


@dataclass(frozen=True, slots=True)
class MapError:
    """Each piece of furniture in the known map is off its true pose by up to ``position_m``
    on each axis and ``yaw_deg`` in heading."""

    position_m: float = 0.03
    yaw_deg: float = 2.0


@dataclass(frozen=True, slots=True)
class AppearanceGap:
    """Everything that makes the simulated robot's view of the world imperfect (see the
    module docstring). ``AppearanceGap()`` is the default, ``AppearanceGap.none()`` none."""

    template: TemplatePhoto = TemplatePhoto()
    camera: CameraNoise = CameraNoise()
    lighting: Lighting = Lighting()
    calibration: Calibration = Calibration()
    map: MapError = MapError()

    @staticmethod
    def none() -> AppearanceGap:
        return AppearanceGap(TemplatePhoto(0.0, 0.0, 0.0, 0.0, 0.0, 0),
                             CameraNoise(0.0, 0.0, 0.0, 0.0), Lighting(0.0, 0.0),
                             Calibration(0.0, 0.0, 0.0, 0.0, False), MapError(0.0, 0.0))


def appearance_from_json(data: Any) -> AppearanceGap:
    """Rebuild an :class:`AppearanceGap` from ``dataclasses.asdict`` output; ``None`` (a trace
    written before the gap existed) is no gap. Raises KeyError/TypeError on anything else."""
    if data is None:
        return AppearanceGap.none()
    return AppearanceGap(TemplatePhoto(**data["template"]), CameraNoise(**data["camera"]),
                         Lighting(**data["lighting"]), Calibration(**data["calibration"]),
                         MapError(**data["map"]))


# ------------------------------------------------------------------------- template photo
def photo_rng(seed: int, book_id: str) -> np.random.Generator:
    """The generator of book ``book_id``'s catalogue photo in run ``seed``."""
    return np.random.default_rng([seed, zlib.crc32(book_id.encode()), 0x9407])


def _u(rng: np.random.Generator, half: float) -> float:
    return float(rng.uniform(-half, half)) if half > 0.0 else 0.0


def spine_photo(texture: Image, photo: TemplatePhoto, rng: np.random.Generator) -> Image:
    """A photo of ``texture`` (RGB) as ``photo`` says; the texture itself when every error
    is zero. Same generator state -> same photo."""
    h, w = texture.shape[:2]
    s = 1.0 + _u(rng, photo.scale)
    rot = _u(rng, photo.rotation_deg)
    blur = photo.blur_px * float(rng.uniform(0.5, 1.0)) if photo.blur_px > 0.0 else 0.0
    gains = np.array([1.0 + _u(rng, photo.colour_gain) for _ in range(3)], np.float32)
    gamma = 1.0 + _u(rng, photo.gamma)
    img: Image = texture
    if s != 1.0 or rot != 0.0:
        m = cv2.getRotationMatrix2D((w / 2.0, h / 2.0), rot, s)
        img = np.asarray(cv2.warpAffine(img, m, (w, h), flags=cv2.INTER_LINEAR,
                                        borderMode=cv2.BORDER_REPLICATE), np.uint8)
    if blur > 0.0:
        img = np.asarray(cv2.GaussianBlur(img, (0, 0), blur), np.uint8)
    if gamma != 1.0 or np.any(gains != 1.0):
        f = (img.astype(np.float32) / 255.0) ** np.float32(gamma) * gains * 255.0
        img = np.clip(f + 0.5, 0, 255).astype(np.uint8)
    if photo.jpeg_quality > 0:
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR),
                               [cv2.IMWRITE_JPEG_QUALITY, int(photo.jpeg_quality)])
        assert ok
        decoded = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), np.uint8)
        img = np.asarray(cv2.cvtColor(decoded, cv2.COLOR_BGR2RGB), np.uint8)
    return np.ascontiguousarray(img, np.uint8)


# ------------------------------------------------------------------------- camera frames
def motion_blur_px(cam_velocity: npt.NDArray[np.float64], focal_px: float,
                   noise: CameraNoise) -> tuple[float, float]:
    """Image motion (px, x right / y down) of the frame centre over one shutter, from the
    camera's velocity ``(wx, wy, wz, vx, vy, vz)`` in its own MuJoCo frame (x right, y up,
    looking down -z) for a scene ``blur_depth_m`` away."""
    wx, wy, _, vx, vy, _ = (float(v) for v in cam_velocity)
    z = noise.blur_depth_m
    # A point at (0, 0, -z) moves by -(w x p) - v in the camera frame.
    du = -(-wy * z) - vx  # d/dt of x: -(wy*pz - wz*py) - vx with pz = -z, py = 0
    dv = -(wx * z) - vy   # d/dt of y: -(wz*px - wx*pz) - vy
    t = noise.shutter_s
    return (focal_px * du / z * t, -focal_px * dv / z * t)  # image y points down


def _line_kernel(dx: float, dy: float) -> npt.NDArray[np.float32]:
    length = math.hypot(dx, dy)
    k = int(math.ceil(length)) | 1
    kern = np.zeros((k, k), np.float32)
    c = k // 2
    n = max(2, int(math.ceil(length * 4)))
    for i in range(n):
        t = i / (n - 1) - 0.5
        x, y = c + t * dx, c + t * dy
        x0, y0 = int(math.floor(x)), int(math.floor(y))
        fx, fy = x - x0, y - y0
        for xx, yy, wgt in ((x0, y0, (1 - fx) * (1 - fy)), (x0 + 1, y0, fx * (1 - fy)),
                            (x0, y0 + 1, (1 - fx) * fy), (x0 + 1, y0 + 1, fx * fy)):
            if 0 <= xx < k and 0 <= yy < k:
                kern[yy, xx] += wgt
    out: npt.NDArray[np.float32] = kern / kern.sum()
    return out


def corrupt_frame(img: Image, noise: CameraNoise, rng: np.random.Generator,
                  principal_shift: tuple[float, float] = (0.0, 0.0),
                  blur: tuple[float, float] = (0.0, 0.0)) -> Image:
    """What the sensor delivers for the ideal render ``img``: shifted by the principal-point
    error, motion-blurred by ``blur`` (px), scaled by an exposure gain, with shot and read
    noise, quantised. ``img`` itself when nothing applies (and no draw is made then)."""
    out: Image = img
    dx, dy = principal_shift
    if dx != 0.0 or dy != 0.0:
        m = np.array([[1.0, 0.0, dx], [0.0, 1.0, dy]])
        out = np.asarray(cv2.warpAffine(out, m, (img.shape[1], img.shape[0]),
                                        flags=cv2.INTER_LINEAR,
                                        borderMode=cv2.BORDER_REPLICATE), np.uint8)
    if math.hypot(*blur) >= 0.5:
        out = np.asarray(cv2.filter2D(out, -1, _line_kernel(*blur),
                                      borderType=cv2.BORDER_REPLICATE), np.uint8)
    if noise.exposure == 0.0 and noise.read == 0.0 and noise.shot == 0.0:
        return out
    gain = 1.0 + float(rng.uniform(-noise.exposure, noise.exposure)) if noise.exposure else 1.0
    exposed: Image = np.ascontiguousarray(  # convertScaleAbs saturates at 255
        cv2.convertScaleAbs(out, alpha=gain) if gain != 1.0 else out, np.uint8)
    if noise.read == 0.0 and noise.shot == 0.0:
        return exposed
    levels = np.arange(256, dtype=np.float32)
    sigma = np.sqrt(np.float32(noise.read ** 2) + np.float32(noise.shot) * levels)
    f: npt.NDArray[np.float32] = np.asarray(cv2.LUT(exposed, sigma.reshape(1, 256)),
                                            np.float32)
    f *= _standard_normal(rng, exposed.shape)
    f += exposed
    f += 0.5
    np.clip(f, 0.0, 255.0, out=f)
    return f.astype(np.uint8)


def _normal_table() -> npt.NDArray[np.float32]:
    """Standard normal quantiles at the 65536 mid-points of [0, 1] (a Gaussian draw from
    16 random bits: ~5x faster than ``standard_normal`` on a VGA frame)."""
    from statistics import NormalDist

    nd = NormalDist()
    return np.asarray([nd.inv_cdf((k + 0.5) / 65536.0) for k in range(65536)], np.float32)


_NORMAL = _normal_table()


def _standard_normal(rng: np.random.Generator, shape: tuple[int, ...]) -> npt.NDArray[np.float32]:
    n = int(np.prod(shape))
    bits = np.frombuffer(rng.bytes(2 * n), np.uint16)
    return np.take(_NORMAL, bits).reshape(shape)


# ------------------------------------------------------------------------- calibration
@dataclass(frozen=True, slots=True)
class CalibrationDraw:
    """One robot's drawn calibration errors: the true focal length is the nominal ×
    ``focal_scale``; the true principal point is ``principal_shift`` px off the centre; the
    hand camera sits ``hand_eye_shift`` m and ``hand_eye_rotvec`` rad (axis × angle, in its
    own frame) off its nominal mount."""

    focal_scale: dict[str, float]
    principal_shift: dict[str, tuple[float, float]]
    hand_eye_shift: tuple[float, float, float]
    hand_eye_rotvec: tuple[float, float, float]


def draw_calibration(cal: Calibration, rng: np.random.Generator) -> CalibrationDraw:
    """Draw one robot's calibration errors (hand camera first, then base; the base camera's
    are drawn, and used only with ``cal.base_camera``, so that switch moves no other draw)."""
    focal, shift = {}, {}
    for cam in ("hand", "base"):
        focal[cam] = 1.0 + _u(rng, cal.focal)
        shift[cam] = (_u(rng, cal.principal_px), _u(rng, cal.principal_px))
    if not cal.base_camera:
        focal["base"], shift["base"] = 1.0, (0.0, 0.0)
    t = tuple(_u(rng, cal.hand_eye_m) for _ in range(3))
    r = tuple(math.radians(_u(rng, cal.hand_eye_deg)) for _ in range(3))
    return CalibrationDraw(focal, shift, (t[0], t[1], t[2]), (r[0], r[1], r[2]))


# ------------------------------------------------------------------------- map error
def perturb_furniture(world: World, err: MapError, rng: np.random.Generator) -> World:
    """``world`` with each shelf, the desk and each obstacle moved by its own error (the map
    the robot is told is built from this). ``world`` itself when the error is zero."""
    if err.position_m == 0.0 and err.yaw_deg == 0.0:
        return world

    def moved(x: float, y: float, yaw: float) -> tuple[float, float, float]:
        return (x + _u(rng, err.position_m), y + _u(rng, err.position_m),
                yaw + math.radians(_u(rng, err.yaw_deg)))

    shelves = []
    for s in world.shelves:
        x, y, yaw = moved(s.x, s.y, s.yaw)
        shelves.append(dataclasses.replace(s, x=x, y=y, yaw=yaw))
    d = world.desk
    x, y, yaw = moved(d.x, d.y, d.yaw)
    desk = dataclasses.replace(d, x=x, y=y, yaw=yaw)
    obstacles = []
    for o in world.obstacles:
        x, y, yaw = moved(o.x, o.y, o.yaw)
        obstacles.append(dataclasses.replace(o, x=x, y=y, yaw=yaw))
    return dataclasses.replace(world, shelves=tuple(shelves), desk=desk,
                               obstacles=tuple(obstacles))
