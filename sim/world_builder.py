"""Turn a :class:`sim.world.World` into a MuJoCo model, by code (``mujoco.MjSpec``).

The physics options follow MuJoCo's advice for grasping: the ``implicitfast`` integrator,
elliptic friction cones and ``impratio=10`` (so frictional contacts are stiff enough to hold a
book without slip creeping), 2 ms steps. Books are free bodies allowed to sleep (MuJoCo 4 island
sleeping); they start asleep, resting exactly on their boards, and wake on contact.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import numpy.typing as npt

from sim.robot_model import (
    ARM_JOINTS,
    ARM_STOWED,
    CONTACT_BOOK,
    CONTACT_ENV,
    CONTACT_FLOOR,
    HAND_JOINTS,
    HAND_OPEN,
    add_robot,
)
from sim.spine_textures import aruco_image, spine_image
from sim.world import (
    BOARD_THICKNESS,
    SIDE_THICKNESS,
    World,
    book_placements,
    dock_pose,
    landmark_pose,
)

__all__ = [
    "CAMERA_NEAR", "PARKED_Z", "TIMESTEP", "build_model", "build_spec", "start_qpos", "yaw_quat",
]

TIMESTEP = 0.002
CAMERA_NEAR = 0.01  # m: the hand camera sees a spine 1 cm from its lens
PARKED_Z = -10.0  # hidden obstacles that are not present wait here, under the floor
FLOOR_GRID = 1.0  # m: the floor plane's rendering grid (see _room)

G = mujoco.mjtGeom


def yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]


def _texture(spec: mujoco.MjSpec, name: str, img: npt.NDArray[np.uint8]) -> str:
    tex = spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D,
                           width=img.shape[1], height=img.shape[0], nchannel=3)
    tex.data = np.ascontiguousarray(img).tobytes()
    mat = spec.add_material(name=name, specular=0.05, shininess=0.1)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    return name


def _static(body: mujoco.MjsBody, name: str, size: list[float], pos: list[float],
            rgba: list[float], material: str = "") -> None:
    g = body.add_geom(name=name, type=G.mjGEOM_BOX, size=size, pos=pos, rgba=rgba)
    if material:
        g.material = material
    g.contype, g.conaffinity = CONTACT_ENV


def _options(spec: mujoco.MjSpec, sleep: bool) -> None:
    spec.compiler.degree = False  # joint ranges in radians, like everything else here
    o = spec.option
    o.timestep = TIMESTEP
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = 10.0
    if sleep:
        o.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
    spec.visual.quality.shadowsize = 2048
    # Sensor frames: no multisampling and one quad per plane keep a 320x240 frame at ~4 ms on
    # Mesa; snapshots for people raise offsamples again (sim.view).
    spec.visual.quality.offsamples = 0
    spec.visual.quality.numquads = 1


def _room(spec: mujoco.MjSpec, world: World) -> None:
    r = world.room
    wb = spec.worldbody
    floor_tex = spec.add_texture(name="floor", type=mujoco.mjtTexture.mjTEXTURE_2D,
                                 builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256,
                                 height=256, rgb1=[0.55, 0.56, 0.58], rgb2=[0.50, 0.51, 0.53])
    floor_mat = spec.add_material(name="floor", texrepeat=[1, 1], texuniform=True)
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = floor_tex.name
    cx, cy = (r.xmin + r.xmax) / 2, (r.ymin + r.ymax) / 2
    # The third size is the plane's rendering grid: 1 m squares, not 0.1 m (17,000 quads, half
    # of a base-camera frame's CPU on Mesa). The lights are directional, so the floor's shading
    # is the same on any grid: frames differ by at most 1 grey level on a few edge pixels.
    floor = wb.add_geom(name="floor", type=G.mjGEOM_PLANE, pos=[cx, cy, 0],
                        size=[(r.xmax - r.xmin) / 2 + 3, (r.ymax - r.ymin) / 2 + 3, FLOOR_GRID],
                        material="floor")
    floor.contype, floor.conaffinity = CONTACT_FLOOR
    t, h = r.wall_thickness, r.wall_height
    wall_rgba = [0.86, 0.84, 0.78, 1.0]
    walls = {
        "north": (r.ymax + t / 2, True, r.xmin - t, r.xmax + t),
        "south": (r.ymin - t / 2, True, r.xmin - t, r.xmax + t),
        "east": (r.xmax + t / 2, False, r.ymin, r.ymax),
        "west": (r.xmin - t / 2, False, r.ymin, r.ymax),
    }
    for wall, (fixed, along_x, lo, hi) in walls.items():
        gaps = sorted((d.center - d.width / 2, d.center + d.width / 2)
                      for d in world.doors if d.wall == wall)
        cuts = [lo]
        for a, b in gaps:
            cuts += [a, b]
        cuts.append(hi)
        for k in range(0, len(cuts), 2):
            a, b = cuts[k], cuts[k + 1]
            if b - a < 1e-6:
                continue
            mid, half = (a + b) / 2, (b - a) / 2
            size = [half, t / 2, h / 2] if along_x else [t / 2, half, h / 2]
            pos = [mid, fixed, h / 2] if along_x else [fixed, mid, h / 2]
            _static(wb, f"wall_{wall}_{k // 2}", size, pos, wall_rgba)
        for j, (a, b) in enumerate(gaps):  # lintel above each door
            if h > 2.1:
                mid, half = (a + b) / 2, (b - a) / 2
                size = [half, t / 2, (h - 2.0) / 2] if along_x else [t / 2, half, (h - 2.0) / 2]
                pos = [mid, fixed, (h + 2.0) / 2] if along_x else [fixed, mid, (h + 2.0) / 2]
                _static(wb, f"lintel_{wall}_{j}", size, pos, wall_rgba)
    span = max(r.xmax - r.xmin, r.ymax - r.ymin)
    for i, (direction, diffuse, shadow) in enumerate((((-0.3, -0.2, -1.0), 0.5, True),
                                                      ((0.4, 0.5, -1.0), 0.25, False))):
        wb.add_light(name=f"ceiling_{i}", pos=[cx, cy, h + 3.0], dir=list(direction),
                     diffuse=[diffuse, diffuse, diffuse * 0.96], castshadow=shadow,
                     type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    eye = (r.xmin + 0.5, r.ymin + 0.4, h + 1.0)
    wb.add_camera(name="overview", pos=list(eye), fovy=62.0,
                  xyaxes=_look_xyaxes(eye, (cx + 0.9, cy + 1.0, 0.5)))
    top = wb.add_camera(name="topdown", pos=[cx, cy, h + 6.0], xyaxes=[1, 0, 0, 0, 1, 0],
                        fovy=span * 1.05)
    top.proj = mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC


def _look_xyaxes(eye: tuple[float, float, float],
                 target: tuple[float, float, float]) -> list[float]:
    f = np.subtract(target, eye)
    f = f / np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right)
    up = np.cross(right, f)
    return [*right.tolist(), *up.tolist()]


def _shelves(spec: mujoco.MjSpec, world: World) -> None:
    wood, dark = [0.55, 0.38, 0.22, 1.0], [0.42, 0.28, 0.16, 1.0]
    for s in world.shelves:
        body = spec.worldbody.add_body(name=f"shelf_{s.name}", pos=[s.x, s.y, 0.0],
                                       quat=yaw_quat(s.yaw))
        hd, hw = s.depth / 2, s.width / 2
        for side in (-1, 1):
            _static(body, f"{s.name}_side_{'lr'[side > 0]}",
                    [hd, SIDE_THICKNESS / 2, s.height / 2],
                    [0, side * (hw - SIDE_THICKNESS / 2), s.height / 2], wood)
        _static(body, f"{s.name}_back", [0.01, hw, s.height / 2], [-hd + 0.01, 0, s.height / 2],
                dark)
        _static(body, f"{s.name}_top", [hd, hw, BOARD_THICKNESS / 2],
                [0, 0, s.height - BOARD_THICKNESS / 2], wood)
        base_h = s.boards[0] - BOARD_THICKNESS
        _static(body, f"{s.name}_plinth", [hd, hw - SIDE_THICKNESS, base_h / 2],
                [0, 0, base_h / 2], dark)
        for i, z in enumerate(s.boards):
            _static(body, f"{s.name}_board_{i}", [hd, hw - SIDE_THICKNESS, BOARD_THICKNESS / 2],
                    [0, 0, z - BOARD_THICKNESS / 2], wood)


def _desk(spec: mujoco.MjSpec, world: World) -> None:
    d = world.desk
    body = spec.worldbody.add_body(name="desk", pos=[d.x, d.y, 0.0], quat=yaw_quat(d.yaw))
    _static(body, "desk_top", [d.depth / 2, d.width / 2, 0.02], [0, 0, d.height - 0.02],
            [0.78, 0.66, 0.48, 1.0])
    _static(body, "desk_body", [d.depth / 2 - 0.03, d.width / 2 - 0.03, (d.height - 0.04) / 2],
            [-0.01, 0, (d.height - 0.04) / 2], [0.35, 0.36, 0.4, 1.0])


def _books(spec: mujoco.MjSpec, world: World, sleep: bool) -> None:
    policy = mujoco.mjtSleepPolicy.mjSLEEP_INIT if sleep else mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    for p in book_placements(world):
        b = p.book
        mat = _texture(spec, f"spine_{b.id}", spine_image(b))
        body = spec.worldbody.add_body(name=f"book_{b.id}", pos=[p.x, p.y, p.z],
                                       quat=yaw_quat(p.yaw))
        body.sleep = policy
        body.add_freejoint(name=f"book_{b.id}")
        cover = [0.8 * c / 255.0 for c in b.colour] + [1.0]
        g = body.add_geom(name=f"book_{b.id}", type=G.mjGEOM_BOX,
                          size=[b.depth / 2, b.thickness / 2, b.height / 2], mass=b.mass,
                          rgba=cover, friction=[0.8, 0.01, 0.0005], condim=4)
        g.contype, g.conaffinity = CONTACT_BOOK
        spine = body.add_geom(name=f"spine_{b.id}", type=G.mjGEOM_BOX,
                              size=[0.0006, b.thickness / 2 - 0.0004, b.height / 2 - 0.0004],
                              pos=[b.depth / 2 + 0.0006, 0, 0], material=mat, group=1, mass=0.0)
        spine.contype, spine.conaffinity = 0, 0


def _landmarks(spec: mujoco.MjSpec, world: World) -> None:
    for lm in world.landmarks:
        x, y, z, normal = landmark_pose(world.room, lm)
        mat = _texture(spec, f"marker_{lm.name}", aruco_image(lm.marker_id))
        # The image is the marker plus a one-cell margin: 8 cells where the marker is 6.
        half = lm.size / 2 * 8 / 6
        body = spec.worldbody.add_body(name=f"landmark_{lm.name}", pos=[x, y, z],
                                       quat=yaw_quat(normal))
        g = body.add_geom(name=f"landmark_{lm.name}", type=G.mjGEOM_BOX,
                          size=[0.002, half, half], pos=[0.002, 0, 0], material=mat, group=1)
        g.contype, g.conaffinity = 0, 0


def _docks(spec: mujoco.MjSpec, world: World) -> None:
    """Each dock: a thin plate on the floor (seen, not collided with: the base drives onto it)."""
    for d in world.docks:
        p = dock_pose(world, d)
        body = spec.worldbody.add_body(name=f"dock_{d.name}", pos=[p.x, p.y, 0.0],
                                       quat=yaw_quat(p.yaw))
        g = body.add_geom(name=f"dock_{d.name}", type=G.mjGEOM_BOX, size=[0.25, 0.25, 0.002],
                          pos=[0, 0, 0.002], rgba=[0.15, 0.55, 0.25, 1.0], group=1)
        g.contype, g.conaffinity = 0, 0


def _hinged_doors(spec: mujoco.MjSpec, world: World) -> None:
    """Each hinged door: a panel body on a hinge joint (axis z) with a spring that closes it
    (stiffness, damping; springref 0 = closed) and a range that lets it open only towards
    side B. It is held closed by the spring alone: the robot opens it by pushing."""
    for d in world.hinged_doors:
        c, s = math.cos(d.yaw), math.sin(d.yaw)
        left = (-s, c)
        side = 1.0 if d.hinge == "left" else -1.0
        hx, hy = d.x + side * left[0] * d.width / 2, d.y + side * left[1] * d.width / 2
        panel_yaw = math.atan2(-side * left[1], -side * left[0])  # from the hinge across
        body = spec.worldbody.add_body(name=f"door_{d.name}", pos=[hx, hy, 0.0],
                                       quat=yaw_quat(panel_yaw))
        swing = 0.01 if d.locked else 1.75
        lo, hi = (0.0, swing) if side > 0 else (-swing, 0.0)
        body.add_joint(name=f"door_{d.name}_hinge", type=mujoco.mjtJoint.mjJNT_HINGE,
                       axis=[0, 0, 1], stiffness=d.stiffness, springref=0.0, damping=d.damping,
                       range=[lo, hi], limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        g = body.add_geom(name=f"door_{d.name}", type=G.mjGEOM_BOX,
                          size=[d.width / 2 - 0.015, 0.02, 1.0], pos=[d.width / 2, 0.0, 1.005],
                          rgba=[0.55, 0.38, 0.2, 1.0], mass=6.0)
        g.contype, g.conaffinity = CONTACT_ENV


def _obstacles(spec: mujoco.MjSpec, world: World) -> None:
    for o in world.obstacles:
        rgba = [0.85, 0.3, 0.2, 1.0] if o.hidden else [0.45, 0.5, 0.42, 1.0]
        z = 0.0 if o.present else PARKED_Z
        body = spec.worldbody.add_body(name=f"obstacle_{o.name}", pos=[o.x, o.y, z],
                                       quat=yaw_quat(o.yaw), mocap=o.hidden)
        _static(body, f"obstacle_{o.name}", [o.half_x, o.half_y, o.height / 2],
                [0, 0, o.height / 2], rgba)


def build_spec(world: World, *, sleep: bool = True, books: bool = True) -> mujoco.MjSpec:
    """The MjSpec of ``world`` with the robot at its start pose.

    ``sleep=False`` turns island sleeping off; ``books=False`` leaves the books out (both exist
    for benchmarks and tests).
    """
    spec = mujoco.MjSpec()
    spec.modelname = world.name
    _options(spec, sleep)
    _room(spec, world)
    _shelves(spec, world)
    _desk(spec, world)
    if books:
        _books(spec, world, sleep)
    _landmarks(spec, world)
    _docks(spec, world)
    _hinged_doors(spec, world)
    _obstacles(spec, world)
    add_robot(spec)
    return spec


def start_qpos(model: mujoco.MjModel, world: World) -> npt.NDArray[np.float64]:
    """``qpos0`` with the base at the start pose, the arm stowed and the hand open."""
    q: npt.NDArray[np.float64] = np.array(model.qpos0, dtype=float)
    s = world.start
    for name, value in zip(("base_x", "base_y", "base_yaw"), (s.x, s.y, s.yaw)):
        q[model.joint(name).qposadr[0]] = value
    for name, value in zip(ARM_JOINTS + HAND_JOINTS, ARM_STOWED + HAND_OPEN):
        q[model.joint(name).qposadr[0]] = value
    return q


def build_model(world: World, *, sleep: bool = True, books: bool = True) -> mujoco.MjModel:
    """The compiled model; raises ``ValueError`` if MuJoCo refuses it (a bug, not bad input:
    the loader checks worlds before they get here).

    The near clipping plane is set to ``CAMERA_NEAR`` metres: MuJoCo's default is 1 % of the
    model's extent (15 cm for the office), which clipped a spine at the pre-grasp distance and
    a book held in the hand out of the hand camera's view.
    """
    model = build_spec(world, sleep=sleep, books=books).compile()
    model.vis.map.znear = CAMERA_NEAR / max(float(model.stat.extent), 1e-6)
    return model

