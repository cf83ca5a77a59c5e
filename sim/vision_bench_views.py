"""Detection benchmark data: labelled hand-camera views rendered from the MuJoCo world.

:func:`generate_views` yields :class:`primitives.vision.benchmark.LabelledView`\\ s, each a real
render of the hand camera looking at a shelf, labelled with the target's ground-truth pixel box
(the spine plate's four corners projected through the camera's true pose). View ``i`` of seed
``s`` draws every random choice from ``numpy.random.default_rng([s, i])``, so it is replayable
on its own; the worlds are built once per call.

What varies (see :class:`ViewConfig`):

- **scene** (:data:`SCENES`): the target in view on its shelf; the target swapped onto the
  first shelf (``TargetFault("moved")``); a randomised world where generated look-alikes of the
  target (one-word title change, a slightly different blue) stand beside it — and, with the
  target absent: the shipped look-alikes "Robot Visions" (a05) and "Robust Vision" (c06), the
  target's place with the target removed (``TargetFault("absent")``) or taken by a05, and the
  generated look-alikes with the target removed. About 40 % of views have no target.
- **pose**: the base stands square in front of the aim point, then off by up to
  ``base_offset_m`` sideways and in depth and ``base_yaw_deg`` in yaw (the planned-stop errors
  SEARCH must live with); the camera is ``distance_m`` from the spines, pitched and rolled a
  little. The arm has no wrist yaw, so the camera's yaw relative to the shelf is what the base
  yaw and the pan to the aim point make it.
- **lighting**: both ceiling lights' intensity, direction and colour, and the headlight's
  ambient and diffuse terms (the model's light properties, changed per view).
- **occlusion**: a flat grey bar over part of the target (or, without it, somewhere in the
  frame), painted by the same code as a camera occlusion fault (:func:`paint_occlusion`).
- **sensing**: pixel noise; the range is the *measured* depth of the shelf front along the
  optical axis (the spines stand 1 cm behind it), with ``range_sigma`` relative error.
- **appearance gap** (``ViewConfig.appearance``, on by default; ``sim.appearance``): the
  template is a per-view photo of the spine, the frame comes through the robot's sensor model
  (read and shot noise, exposure, motion blur: in ``moving_fraction`` of the views the arm is
  moving), and each view redraws the camera's calibration error — the matcher is told the
  nominal camera, the label is projected through the true one. With
  ``AppearanceGap.none()`` the views are those of the earlier benchmark (``pixel_noise``
  added instead of the sensor model).

Views in which the target or a look-alike is cut by the frame edge are redrawn: the matcher
needs the whole spine (SEARCH's sweep guarantees each spine is whole in some frame).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import mujoco
import numpy as np
import numpy.typing as npt

from primitives.arm_kinematics import ArmGeometry, solve_point
from primitives.vision.benchmark import LabelledView
from primitives.vision.camera import CameraIntrinsics, RigidTransform, optical_from_mujoco
from primitives.vision.template_match import Box
from sim.appearance import AppearanceGap
from sim.faults import Occlusion, TargetFault, WorldFaults
from sim.known_map import target_entry
from sim.mujoco_robot import MujocoRobot, paint_occlusion
from sim.robot_model import ARM_JOINTS
from sim.world import BookSpec, World, book_placements
from sim.world_loader import DEFAULT_WORLD, load_world

__all__ = ["LOOKALIKE_TITLES", "SCENES", "ViewConfig", "generate_views", "variant_world"]

#: Scene name -> (weight, world key, book to aim at or None for the target, target present).
SCENES: dict[str, tuple[float, str, str | None, bool]] = {
    "target": (0.30, "office", None, True),
    "target_moved": (0.06, "swapped", None, True),
    "target_with_lookalikes": (0.24, "variant", None, True),
    "lookalike_a05": (0.10, "office", "a05", False),
    "lookalike_c06": (0.10, "office", "c06", False),
    "target_removed": (0.06, "removed", "@target_place", False),
    "lookalike_in_place": (0.06, "swapped", "@target_place", False),
    "generated_lookalikes": (0.08, "variant_removed", "@variant", False),
}
LOOKALIKE_TITLES = ("Robot Visions", "Robust Vision", "Robot Motion", "Rover Vision",
                    "Robotic Vision", "Robot Visit")
_SWAP = "a05"  # the shipped look-alike the "moved" fault swaps the target with


@dataclass(frozen=True, slots=True)
class ViewConfig:
    """Ranges of what varies between views (uniform draws unless said otherwise)."""

    distance_m: tuple[float, float] = (0.28, 0.45)
    base_offset_m: float = 0.05
    base_yaw_deg: float = 5.0
    pitch_deg: float = 3.0
    roll_deg: float = 1.0
    base_distance_m: float = 0.75  # base centre to the spines, before the offset
    light_gain: tuple[float, float] = (0.6, 1.4)
    light_tilt_deg: float = 30.0
    ambient: tuple[float, float] = (0.2, 0.5)
    headlight: tuple[float, float] = (0.25, 0.6)
    occluded_fraction: float = 0.15
    occlusion_height: tuple[float, float] = (0.08, 0.18)  # of the target's spine
    range_sigma: float = 0.01
    pixel_noise: float = 2.0
    camera_size: tuple[int, int] = (640, 480)  # the hand camera's (sim.MujocoRobot)
    appearance: AppearanceGap = AppearanceGap()
    moving_fraction: float = 0.3  # views taken with the arm moving (motion blur)
    lift_speed: float = 0.08      # m/s, at most, when moving
    pan_speed: float = 0.15       # rad/s of the shoulder yaw, at most, when moving


def variant_world(world: World, seed: int) -> World:
    """``world`` with three generated look-alikes of the target: two beside it on its row,
    one on another shelf. Each has the target's size and pattern, a title from
    :data:`LOOKALIKE_TITLES` and a blue a few units off the target's."""
    rng = np.random.default_rng([seed, 1_000_003])
    t = world.book(world.target)
    titles = rng.choice(len(LOOKALIKE_TITLES), 3, replace=False)
    fakes = []
    for k, ti in enumerate(titles):
        colour = tuple(int(np.clip(c + rng.integers(-8, 9), 0, 255)) for c in t.colour)
        fakes.append(dataclasses.replace(t, id=f"v{k + 1:02d}", title=LOOKALIKE_TITLES[int(ti)],
                                         colour=colour))  # type: ignore[arg-type]
    shelves = []
    for s in world.shelves:
        rows = [list(r) for r in s.rows]
        for r in rows:
            if world.target in r:
                i = r.index(world.target)
                for j, fake in zip((i - 1, i + 1), fakes[:2]):
                    if 0 <= j < len(r):
                        r[j] = fake.id
        shelves.append(dataclasses.replace(s, rows=tuple(tuple(r) for r in rows)))
    other = next(k for k, s in enumerate(shelves) if not any(world.target in r for r in s.rows))
    rows = [list(r) for r in shelves[other].rows]
    r = rows[int(rng.integers(len(rows)))]
    r[int(rng.integers(len(r)))] = fakes[2].id
    shelves[other] = dataclasses.replace(shelves[other], rows=tuple(tuple(x) for x in rows))
    return dataclasses.replace(world, name=f"{world.name}_lookalikes", shelves=tuple(shelves),
                               catalogue=world.catalogue + tuple(fakes))


def _robots(world: World, seed: int, cfg: ViewConfig) -> dict[str, MujocoRobot]:
    variant = variant_world(world, seed)
    plans = {"office": (world, None), "swapped": (world, TargetFault("moved", 0.0, _SWAP)),
             "removed": (world, TargetFault("absent", 0.0)), "variant": (variant, None),
             "variant_removed": (variant, TargetFault("absent", 0.0))}
    out = {}
    for key, (w, fault) in plans.items():
        plan = dataclasses.replace(WorldFaults.ideal(), target=fault, appearance=cfg.appearance)
        robot = MujocoRobot(w, seed=seed, faults=plan, sleep=False,
                            hand_camera_size=cfg.camera_size)
        robot.step(robot.model.opt.timestep)  # a target fault at t = 0 takes effect
        out[key] = robot
    return out


def _spine_corners(robot: MujocoRobot, book_id: str) -> npt.NDArray[np.float64]:
    """World coordinates of the four corners of a book's spine plate (its outer face)."""
    m, d = robot.model, robot.data
    g = m.geom(f"spine_{book_id}").id
    size, rot, pos = m.geom_size[g], d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g]
    local = [(size[0], sy * size[1], sz * size[2]) for sy in (-1, 1) for sz in (-1, 1)]
    return np.array([pos + rot @ np.asarray(c) for c in local])


def _spine_face(robot: MujocoRobot, book_id: str) -> tuple[npt.NDArray[np.float64],
                                                           npt.NDArray[np.float64]]:
    """Centre of a book's spine face and its outward normal (world)."""
    corners = _spine_corners(robot, book_id)
    g = robot.model.geom(f"spine_{book_id}").id
    return corners.mean(axis=0), robot.data.geom_xmat[g].reshape(3, 3)[:, 0].copy()


def _box(cam: CameraIntrinsics, world_from_cam: RigidTransform,
         corners: npt.NDArray[np.float64], shift: tuple[float, float] = (0.0, 0.0)
         ) -> tuple[Box, bool] | None:
    """Pixel box of projected corners (the principal point ``shift`` px off the centre) and
    whether it lies wholly in the frame (2 px margin); ``None`` if it misses the frame."""
    inv = world_from_cam.inverse()
    pts = [inv.apply(c) for c in corners]
    if any(p[2] <= 0.01 for p in pts):
        return None
    uv = np.array([cam.project(p) for p in pts]) + np.asarray(shift)
    x0, y0 = uv.min(axis=0)
    x1, y1 = uv.max(axis=0)
    if x1 < 0 or y1 < 0 or x0 > cam.width or y0 > cam.height:
        return None
    inside = x0 >= 2 and y0 >= 2 and x1 <= cam.width - 2 and y1 <= cam.height - 2
    box = (int(round(x0)), int(round(y0)), int(round(x1 - x0)), int(round(y1 - y0)))
    return box, inside


def _set_lighting(robot: MujocoRobot, rng: np.random.Generator, cfg: ViewConfig) -> None:
    m = robot.model
    for i in range(m.nlight):
        gain = rng.uniform(*cfg.light_gain)
        tint = np.array([1.0, rng.uniform(0.96, 1.02), rng.uniform(0.9, 1.04)])
        m.light_diffuse[i] = np.clip((0.5 if i == 0 else 0.25) * gain * tint, 0.0, 1.0)
        tilt, azimuth = math.radians(rng.uniform(0.0, cfg.light_tilt_deg)), rng.uniform(0, 2 * math.pi)
        m.light_dir[i] = (math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth),
                          -math.cos(tilt))
    m.vis.headlight.ambient[:] = rng.uniform(*cfg.ambient)
    m.vis.headlight.diffuse[:] = rng.uniform(*cfg.headlight)


def _pose_camera(robot: MujocoRobot, geom: ArmGeometry, aim: npt.NDArray[np.float64],
                 normal: npt.NDArray[np.float64], rng: np.random.Generator,
                 cfg: ViewConfig) -> float | None:
    """Teleport base and arm so the hand camera looks at ``aim``; returns the distance drawn."""
    yaw0 = math.atan2(-normal[1], -normal[0])
    side = np.array([-normal[1], normal[0], 0.0])
    dist_base = cfg.base_distance_m + rng.uniform(-cfg.base_offset_m, cfg.base_offset_m)
    lateral = rng.uniform(-cfg.base_offset_m, cfg.base_offset_m)
    yaw = yaw0 + math.radians(rng.uniform(-cfg.base_yaw_deg, cfg.base_yaw_deg))
    # The shoulder (not the base centre) stands in front of the aim point, as SEARCH stands.
    heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    shoulder_w = aim + normal * (dist_base - geom.shoulder_xy[0]) + side * lateral
    base = shoulder_w - heading * geom.shoulder_xy[0]
    m, d = robot.model, robot.data
    qa = m.joint("base_x").qposadr[0]
    d.qpos[qa:qa + 3] = (base[0], base[1], yaw)
    c, s = math.cos(yaw), math.sin(yaw)
    to_base = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    aim_b = to_base @ (aim - np.array([base[0], base[1], 0.0]))
    n_b = to_base @ normal
    distance = rng.uniform(*cfg.distance_m)
    pitch = math.radians(rng.uniform(-cfg.pitch_deg, cfg.pitch_deg))
    shoulder = np.array([geom.shoulder_xy[0], geom.shoulder_xy[1]])
    towards = shoulder - aim_b[:2]
    towards /= np.linalg.norm(towards)
    cos_t = float(towards @ n_b[:2])
    if cos_t < 0.5:
        return None
    h = distance / cos_t
    cam = np.array([aim_b[0] + towards[0] * h, aim_b[1] + towards[1] * h,
                    aim_b[2] + h * math.tan(pitch)])
    q = solve_point(geom, cam, robot.description.hand_camera_offset[0], pitch,
                    math.radians(rng.uniform(-cfg.roll_deg, cfg.roll_deg)))
    if q is None:
        return None
    d.qpos[[m.joint(j).qposadr[0] for j in ARM_JOINTS]] = q
    mujoco.mj_forward(m, d)
    return distance


def _aim_book(robot: MujocoRobot, key: str, scene_book: str | None,
              rng: np.random.Generator) -> str:
    """The book a scene's camera aims at (it then looks a little to one side of it)."""
    if scene_book is None:
        return robot.world.target
    if scene_book == "@target_place":  # whatever stands where the target stood
        return robot.world.target if key == "removed" else _SWAP
    if scene_book == "@variant":
        return ("v01", "v02", "v03")[int(rng.integers(3))]
    return scene_book


def _original_face(robot: MujocoRobot, book_id: str) -> tuple[npt.NDArray[np.float64],
                                                             npt.NDArray[np.float64]]:
    """Spine centre and normal of a book at its world-file place (for a removed book)."""
    place = next(p for p in book_placements(robot.world) if p.book.id == book_id)
    normal = np.array([math.cos(place.yaw), math.sin(place.yaw), 0.0])
    return np.array([place.x, place.y, place.z]) + normal * (place.book.depth / 2), normal


def _one_view(robots: dict[str, MujocoRobot], geom: ArmGeometry, seed: int, index: int,
              cfg: ViewConfig) -> LabelledView:
    rng = np.random.default_rng([seed, index])
    names = list(SCENES)
    weights = np.array([SCENES[n][0] for n in names])
    scene = names[int(rng.choice(len(names), p=weights / weights.sum()))]
    _, key, book, present = SCENES[scene]
    robot = robots[key]
    aim_id = _aim_book(robot, key, book, rng)
    gap = cfg.appearance
    entry = target_entry(robot.world, gap, seed * 1_000_003 + index)
    template = np.ascontiguousarray(cv2.cvtColor(entry.image, cv2.COLOR_RGB2BGR), np.uint8)
    if aim_id not in _present_books(robot):
        centre, normal = _original_face(robot, aim_id)
    else:
        centre, normal = _spine_face(robot, aim_id)
    lookalikes = [b.id for b in robot.world.catalogue
                  if b.id != robot.world.target and _looks_like(b, robot.world.book(
                      robot.world.target))]
    w, h = cfg.camera_size
    for _attempt in range(50):
        robot.draw_appearance(rng, np.random.default_rng([seed, index, _attempt, 7]))
        _set_lighting(robot, rng, cfg)
        side = np.array([-normal[1], normal[0], 0.0])
        aim = centre + side * rng.uniform(-0.12, 0.12) + np.array([0, 0, rng.uniform(-0.03, 0.03)])
        distance = _pose_camera(robot, geom, aim, normal, rng, cfg)
        if distance is None:
            continue
        moving = rng.random() < cfg.moving_fraction
        _set_arm_velocity(robot, rng, cfg if moving else None)
        frame = robot.camera_image("hand")
        assert frame is not None  # an ideal plan has no dropouts
        cam = CameraIntrinsics(w, h, frame.fovy_deg)  # what the robot is told
        cid = robot.model.camera("hand_cam").id
        true_cam = CameraIntrinsics(w, h, float(robot.model.cam_fovy[cid]))
        shift = robot.calibration.principal_shift["hand"]
        world_from_cam = optical_from_mujoco(robot.data.cam_xpos[cid], robot.data.cam_xmat[cid])
        box: Box | None = None
        ok = True
        tags = [f"scene:{scene}"]
        for b in [robot.world.target, *lookalikes]:
            if b not in _present_books(robot):
                continue
            seen = _box(true_cam, world_from_cam, _spine_corners(robot, b), shift)
            if seen is None:
                continue
            if not seen[1]:
                ok = False  # cut by the frame edge: redraw
                break
            if b == robot.world.target:
                box = seen[0]
            else:
                tags.append(f"lookalike:{b}")
        if not ok or (present and box is None) or (not present and box is not None):
            continue
        image = np.ascontiguousarray(cv2.cvtColor(np.asarray(frame.pixels), cv2.COLOR_RGB2BGR),
                                     np.uint8)
        if rng.random() < cfg.occluded_fraction:
            image = _occlude(image, box, rng, cfg)
            tags.append("occluded")
        if moving:
            tags.append("moving")
        if cfg.pixel_noise > 0.0 and gap == AppearanceGap.none():
            noise = rng.normal(0.0, cfg.pixel_noise, image.shape)
            image = np.asarray(np.clip(image + noise, 0, 255), np.uint8)
        depth = _front_depth(world_from_cam, centre, normal)
        measured = depth * (1.0 + rng.normal(0.0, cfg.range_sigma))
        tags.append(f"distance:{distance:.2f}")
        return LabelledView(image, template, (entry.thickness, entry.height), present, box,
                            float(measured), cam, tuple(tags))
    raise RuntimeError(f"view {index} of seed {seed}: no usable pose in 50 draws")


def _set_arm_velocity(robot: MujocoRobot, rng: np.random.Generator,
                      cfg: ViewConfig | None) -> None:
    """The arm moving (lift and shoulder yaw at random speeds) or still (``cfg`` None): the
    sensor model blurs a frame taken while the camera moves."""
    m, d = robot.model, robot.data
    dofs = [m.joint(j).dofadr[0] for j in ARM_JOINTS]
    d.qvel[dofs] = 0.0
    if cfg is not None:
        d.qvel[dofs[0]] = rng.uniform(-cfg.lift_speed, cfg.lift_speed)
        d.qvel[dofs[1]] = rng.uniform(-cfg.pan_speed, cfg.pan_speed)
    mujoco.mj_forward(m, d)


def _looks_like(b: BookSpec, target: BookSpec) -> bool:
    return b.pattern == target.pattern and b.accent == target.accent \
        and sum(abs(x - y) for x, y in zip(b.colour, target.colour)) < 60


def _present_books(robot: MujocoRobot) -> set[str]:
    """Books standing in the room (a removed target is parked outside it)."""
    r = robot.world.room
    out = set()
    for p in book_placements(robot.world):
        pos = robot.data.xpos[robot.book_body(p.book.id)]
        if r.xmin <= pos[0] <= r.xmax and r.ymin <= pos[1] <= r.ymax:
            out.add(p.book.id)
    return out


def _front_depth(world_from_cam: RigidTransform, spine: npt.NDArray[np.float64],
                 normal: npt.NDArray[np.float64]) -> float:
    """Depth along the optical axis where it meets the shelf front (1 cm before the spines)."""
    rot = world_from_cam.matrix()
    origin = np.asarray(world_from_cam.translation)
    axis = rot[:, 2]
    front = spine + normal * 0.0088
    t = float((front - origin) @ normal) / float(axis @ normal)
    return t


def _occlude(image: npt.NDArray[np.uint8], box: Box | None, rng: np.random.Generator,
             cfg: ViewConfig) -> npt.NDArray[np.uint8]:
    h, w = image.shape[:2]
    if box is None:
        bx, by, bw, bh = int(rng.integers(0, w - 40)), int(rng.integers(0, h - 120)), 30, 110
    else:
        bx, by, bw, bh = box
    frac = rng.uniform(*cfg.occlusion_height)
    band_h = max(2, int(round(frac * bh)))
    where = rng.choice(3)  # a shelf lip from below, a label from above, a finger across
    y0 = by + bh - band_h if where == 0 else by if where == 1 else \
        by + int(rng.integers(band_h, max(band_h + 1, bh - 2 * band_h)))
    # Wider than the spine, as a shelf lip or a finger is (a patch inside the spine's outline
    # would be part of the book's look).
    x0 = bx - 3 - int(rng.integers(0, 2 * bw + 1))
    x1 = bx + bw + 3 + int(rng.integers(0, 2 * bw + 1))
    occ = Occlusion(0.0, math.inf, max(0, x0) / w, max(0, y0) / h, min(w, x1) / w,
                    min(h, y0 + band_h) / h)
    out = image.copy()
    paint_occlusion(out, occ)
    return out


def generate_views(n: int, seed: int, config: ViewConfig | None = None,
                   world: World | None = None) -> Iterator[LabelledView]:
    """``n`` labelled views (lazily); the same ``(n, seed, config)`` gives the same views."""
    cfg = config if config is not None else ViewConfig()
    base_world = world if world is not None else load_world(DEFAULT_WORLD)
    robots = _robots(base_world, seed, cfg)
    geom = ArmGeometry.from_description(next(iter(robots.values())).description)
    try:
        for i in range(n):
            yield _one_view(robots, geom, seed, i, cfg)
    finally:
        for r in robots.values():
            r.close()
