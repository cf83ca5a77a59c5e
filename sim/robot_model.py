"""The mobile manipulator, added to an ``MjSpec`` by code, and its :class:`RobotDescription`.

- **Base**: a 0.6 × 0.5 m box on planar joints (slide x, slide y, hinge yaw, in that order so
  the slides stay world-aligned) driven by velocity actuators. ``sim.mecanum`` turns a body twist
  into wheel speeds and back, which is where slip and odometry live.
- **Arm**: a lift (prismatic) and five revolute joints (shoulder yaw, shoulder pitch, elbow,
  wrist pitch, wrist roll) with position actuators and gravity compensation, reaching book
  heights from 0.35 m to 1.45 m.
- **Hand**: three two-joint fingers (a thumb facing two fingers) with box pads, ``condim=4``
  and high friction, each pad with a touch sensor; grasping is by contact and friction only.
- **Sensors**: a wrist force-torque sensor between the wrist and the palm, a hand-eye camera
  in the palm, a base camera pitched up toward the wall
  landmarks, and a planar range scanner: ``SCAN_RAYS`` rays cast with ``mj_multiRay`` (the
  ray caster behind MuJoCo's rangefinder) from the ``scanner`` site when a scan is read, so it
  costs nothing between reads. The rays ignore the base's own body, so the scan covers 360°,
  as a ring of range sensors around the base would.

Every number the primitives may rely on is in :data:`DESCRIPTION`, generated from the same
constants as the model, so the two cannot disagree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco

from primitives.robot import ArmJoint, RobotDescription
from sim.drive_limits import BASE_RAMP, BASE_RAMP_LOADED, LIFT_RAMP

__all__ = [
    "ARM_JOINTS",
    "BASE_JOINTS",
    "CONTACT_ARM",
    "CONTACT_BASE",
    "CONTACT_BOOK",
    "CONTACT_ENV",
    "CONTACT_FLOOR",
    "DESCRIPTION",
    "FINGERS",
    "FINGER_KP",
    "FINGER_TORQUE",
    "FOOTPRINT_HALF",
    "HAND_JOINTS",
    "MAST_BEHIND_LIFT",
    "SCAN_HEIGHT",
    "SCAN_MAX_RANGE",
    "SCAN_RAYS",
    "SELF_CONTACT_SENSOR",
    "WRIST_FT_SITE",
    "add_robot",
    "scan_angles",
]

# Contact categories (contype bit, conaffinity mask); see docs/simulation.md.
CONTACT_ENV = (1, 2 | 4 | 8)  # walls, furniture, obstacles: touch base, arm, books
CONTACT_FLOOR = (16, 4 | 8)  # the floor: arm and books (the base floats on its planar joints)
CONTACT_BASE = (2, 1 | 4 | 8)  # base and mast: environment, the arm, books
# Arm and hand: environment, base and mast, their own non-adjacent links (MuJoCo never
# collides a body with its parent; the hand's own parts are excluded in ``_exclude_hand_parts``),
# books, floor.
CONTACT_ARM = (4, 1 | 2 | 4 | 8 | 16)
CONTACT_BOOK = (8, 1 | 2 | 4 | 8 | 16)  # books: everything

BASE_HALF = (0.30, 0.25)
#: the base's outline on the floor, half sizes: the bumper (1.5 cm ahead) and the wheels
#: (their outer faces 6.5 cm beside the chassis) included
FOOTPRINT_HALF = (BASE_HALF[0] + 0.015, BASE_HALF[1] + 0.035 + 0.03)
BASE_TOP = 0.30
BASE_MASS = 30.0
BASE_JOINTS = ("base_x", "base_y", "base_yaw")
MAX_SPEED = 0.6
MAX_YAW_RATE = 1.2

SCAN_RAYS = 120
#: The mast's centre this far behind the lift's axis: at the base's back edge. The arm's
#: closed-form IK reaches low books with the lift at its bottom by leaning the upper arm
#: back (APPROACH's low-shelf views: 4–9°, more when allowed); 7 cm behind (the old place)
#: the shoulder was inside it, 13 cm behind the servo still pressed the upper arm into it.
#: Here the upper arm may lean back ~60° before it touches (docs/decisions.md).
MAST_BEHIND_LIFT = 0.39
MAST_HALF = (0.04, 0.06, 0.55)
WRIST_FT_SITE = "wrist_ft"
SELF_CONTACT_SENSOR = "self_contact"
SCAN_HEIGHT = 0.20
SCAN_MAX_RANGE = 8.0


@dataclass(frozen=True, slots=True)
class _JointDef:
    joint: ArmJoint
    kp: float
    damping: float
    armature: float
    force: float
    mass: float


_ARM: tuple[_JointDef, ...] = (
    _JointDef(ArmJoint("lift", "slide", (0.15, 0.0, BASE_TOP), (0, 0, 1), 0.0, 0.85),
              4000.0, 400.0, 1.0, 400.0, 3.0),
    _JointDef(ArmJoint("shoulder_yaw", "hinge", (0.0, 0.0, 0.20), (0, 0, 1), -2.6, 2.6),
              300.0, 40.0, 0.2, 80.0, 1.5),
    _JointDef(ArmJoint("shoulder_pitch", "hinge", (0.0, 0.0, 0.05), (0, 1, 0), -2.0, 2.0),
              400.0, 50.0, 0.2, 120.0, 1.5),
    _JointDef(ArmJoint("elbow", "hinge", (0.35, 0.0, 0.0), (0, 1, 0), -2.7, 2.7),
              300.0, 30.0, 0.1, 80.0, 1.0),
    _JointDef(ArmJoint("wrist_pitch", "hinge", (0.30, 0.0, 0.0), (0, 1, 0), -2.2, 2.2),
              60.0, 5.0, 0.02, 20.0, 0.4),
    _JointDef(ArmJoint("wrist_roll", "hinge", (0.06, 0.0, 0.0), (1, 0, 0), -3.1, 3.1),
              30.0, 3.0, 0.02, 10.0, 0.4),
)
ARM_JOINTS = tuple(d.joint.name for d in _ARM)
ARM_STOWED = (0.0, 0.0, -1.57, 2.6, 0.54, 0.0)

# Hand: fingers rooted at the palm front (x = PALM_DEPTH), closing in the palm's y direction.
PALM_DEPTH = 0.05
FINGER_Y = 0.045
PROX_LEN = 0.05
DIST_LEN = 0.04
FINGERS: tuple[tuple[str, float, float], ...] = (  # name, y of root, z of root
    ("thumb", -FINGER_Y, 0.0),
    ("index", FINGER_Y, 0.022),
    ("middle", FINGER_Y, -0.022),
)
HAND_JOINTS = tuple(f"{n}_{p}" for n, _, _ in FINGERS for p in ("prox", "dist"))
HAND_LOWER = (-0.5, -0.2) * 3
HAND_UPPER = (1.2, 1.4) * 3
HAND_OPEN = (-0.25, 0.0) * 3
HAND_CLOSED = (0.36, 0.22) * 3  # on a 3 cm book: a firm squeeze below the torque limit
FINGER_KP = (16.0, 12.0)  # finger position servo gains, proximal and distal (N·m/rad)
FINGER_TORQUE = 3.0  # finger actuator torque limit (N·m)
PROX_MASS, DIST_MASS, PAD_MASS = 0.03, 0.02, 0.005
HAND_MASS = _ARM[-1].mass + len(FINGERS) * (PROX_MASS + DIST_MASS + PAD_MASS)
TOOL_OFFSET = (PALM_DEPTH + PROX_LEN + DIST_LEN / 2.0 + 0.005, 0.0, 0.0)
HAND_CAMERA = (PALM_DEPTH + 0.002, 0.0, 0.0)
BASE_CAMERA = (BASE_HALF[0], 0.0, 0.34)
BASE_CAMERA_PITCH = 0.35

DESCRIPTION = RobotDescription(
    arm=tuple(d.joint for d in _ARM),
    tool_offset=TOOL_OFFSET,
    hand_camera_offset=HAND_CAMERA,
    base_camera_offset=BASE_CAMERA,
    base_camera_pitch=BASE_CAMERA_PITCH,
    finger_names=tuple(n for n, _, _ in FINGERS),
    hand_joint_names=HAND_JOINTS,
    hand_lower=HAND_LOWER,
    hand_upper=HAND_UPPER,
    hand_open=HAND_OPEN,
    hand_closed=HAND_CLOSED,
    arm_stowed=ARM_STOWED,
    base_half_extents=BASE_HALF,
    max_base_speed=MAX_SPEED,
    max_base_yaw_rate=MAX_YAW_RATE,
    hand_mass=HAND_MASS,
    max_base_accel=BASE_RAMP,
    max_base_accel_loaded=BASE_RAMP_LOADED,
    max_lift_speed=LIFT_RAMP,
)


def scan_angles() -> tuple[float, ...]:
    """Ray directions of the range ring in the base frame, counter-clockwise from forward."""
    return tuple(-math.pi + 2.0 * math.pi * k / SCAN_RAYS for k in range(SCAN_RAYS))


def _contact(geom: mujoco.MjsGeom, cat: tuple[int, int]) -> None:
    geom.contype, geom.conaffinity = cat


G = mujoco.mjtGeom


def _add_base(spec: mujoco.MjSpec) -> mujoco.MjsBody:
    base = spec.worldbody.add_body(name="base", pos=[0.0, 0.0, 0.0])
    base.sleep = mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    base.add_joint(name="base_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    base.add_joint(name="base_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
    base.add_joint(name="base_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    body = base.add_geom(name="base_chassis", type=G.mjGEOM_BOX,
                         size=[BASE_HALF[0], BASE_HALF[1], 0.12], pos=[0, 0, 0.18],
                         mass=BASE_MASS, rgba=[0.25, 0.27, 0.32, 1])
    _contact(body, CONTACT_BASE)
    bumper = base.add_geom(name="base_bumper", type=G.mjGEOM_BOX,
                           size=[0.01, BASE_HALF[1] - 0.02, 0.03],
                           pos=[BASE_HALF[0] + 0.005, 0, 0.12], rgba=[0.9, 0.55, 0.1, 1])
    _contact(bumper, (0, 0))
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        w = base.add_geom(name=f"wheel_{i}", type=G.mjGEOM_CYLINDER, size=[0.075, 0.03, 0],
                          pos=[sx * 0.2, sy * (BASE_HALF[1] + 0.035), 0.075],
                          quat=[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0],
                          rgba=[0.08, 0.08, 0.08, 1])
        _contact(w, (0, 0))
    mast = base.add_geom(name="mast", type=G.mjGEOM_BOX, size=list(MAST_HALF),
                         pos=[_ARM[0].joint.origin[0] - MAST_BEHIND_LIFT, 0,
                              BASE_TOP + MAST_HALF[2]],
                         rgba=[0.6, 0.62, 0.66, 1])
    _contact(mast, CONTACT_BASE)
    cam_pitch = BASE_CAMERA_PITCH
    base.add_camera(name="base_cam", pos=list(BASE_CAMERA), fovy=60.0,
                    xyaxes=[0, -1, 0, -math.sin(cam_pitch), 0, math.cos(cam_pitch)])
    base.add_site(name="scanner", pos=[0, 0, SCAN_HEIGHT], size=[0.02, 0, 0], group=4)
    for name, kv, force in (("base_x", 3000.0, 500.0), ("base_y", 3000.0, 500.0),
                            ("base_yaw", 600.0, 150.0)):
        act = spec.add_actuator(name=f"drive_{name[5:]}", target=name,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_velocity(kv=kv)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-force, force]
    return base


def _add_arm(spec: mujoco.MjSpec, base: mujoco.MjsBody) -> mujoco.MjsBody:
    parent = base
    colours = ([0.85, 0.45, 0.1, 1], [0.75, 0.76, 0.78, 1])
    for i, d in enumerate(_ARM):
        j = d.joint
        body = parent.add_body(name=f"link_{j.name}", pos=list(j.origin), gravcomp=1.0)
        kind = mujoco.mjtJoint.mjJNT_SLIDE if j.kind == "slide" else mujoco.mjtJoint.mjJNT_HINGE
        body.add_joint(name=j.name, type=kind, axis=list(j.axis), range=[j.lower, j.upper],
                       damping=d.damping, armature=d.armature,
                       limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        act = spec.add_actuator(name=f"arm_{j.name}", target=j.name,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=d.kp)
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [j.lower, j.upper]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-d.force, d.force]
        nxt = _ARM[i + 1].joint.origin if i + 1 < len(_ARM) else (PALM_DEPTH, 0.0, 0.0)
        colour = colours[i % 2]
        if j.name == "lift":
            # Its top 15 cm under the shoulder's pitch axis: the upper arm may point ~50°
            # down before it touches (SEARCH's low views point it 35° down; 0.16 m high, the
            # old box, took the upper arm's underside at 35°).
            g = body.add_geom(name="carriage", type=G.mjGEOM_BOX, size=[0.05, 0.07, 0.05],
                              pos=[0, 0, 0.05], mass=d.mass, rgba=colour)
        elif j.name == "wrist_roll":
            # The wrist force-torque sensor: what the hand (palm, fingers, anything they
            # hold) loads the wrist with, in this link's frame (docs/simulation.md).
            body.add_site(name=WRIST_FT_SITE, pos=[0, 0, 0], size=[0.01, 0, 0], group=4)
            spec.add_sensor(name="wrist_force", type=mujoco.mjtSensor.mjSENS_FORCE,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=WRIST_FT_SITE)
            spec.add_sensor(name="wrist_torque", type=mujoco.mjtSensor.mjSENS_TORQUE,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=WRIST_FT_SITE)
            g = body.add_geom(name="palm", type=G.mjGEOM_BOX, size=[PALM_DEPTH / 2, 0.058, 0.03],
                              pos=[PALM_DEPTH / 2, 0, 0], mass=d.mass, rgba=[0.2, 0.2, 0.22, 1])
        else:
            r = 0.035 if j.name in ("shoulder_yaw", "shoulder_pitch") else 0.028
            g = body.add_geom(name=f"{j.name}_link", type=G.mjGEOM_CAPSULE, size=[r, 0, 0],
                              fromto=[0, 0, 0, *nxt], mass=d.mass, rgba=colour)
        _contact(g, CONTACT_ARM)
        parent = body
    return parent


# Finger links (not pads) are smooth: a finger's back sliding along a neighbouring book must
# not drag it out with the target. ``priority`` makes their friction win over the book's 0.8
# (MuJoCo otherwise takes the larger of the two).
_SMOOTH: dict[str, object] = {"friction": [0.2, 0.005, 0.0001], "priority": 1}


def _add_hand(spec: mujoco.MjSpec, hand: mujoco.MjsBody) -> None:
    hand.add_camera(name="hand_cam", pos=list(HAND_CAMERA), fovy=58.0, xyaxes=[0, -1, 0, 0, 0, 1])
    hand.add_site(name="tool", pos=list(TOOL_OFFSET), size=[0.006, 0, 0], rgba=[0, 1, 0, 0.5],
                  group=4)
    for name, y, z in FINGERS:
        inward = 1.0 if y < 0 else -1.0  # +y for the thumb, -y for the opposing fingers
        axis = [0, 0, inward]  # positive joint angle closes the finger
        prox = hand.add_body(name=f"{name}_prox", pos=[PALM_DEPTH, y, z], gravcomp=1.0)
        prox.add_joint(name=f"{name}_prox", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                       range=[HAND_LOWER[0], HAND_UPPER[0]], damping=0.05, armature=0.002,
                       limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        g = prox.add_geom(name=f"{name}_prox_link", type=G.mjGEOM_CAPSULE, size=[0.008, 0, 0],
                          fromto=[0, 0, 0, PROX_LEN, 0, 0], mass=PROX_MASS, rgba=[0.3, 0.3, 0.33, 1],
                          **_SMOOTH)
        _contact(g, CONTACT_ARM)
        prox.add_site(name=f"{name}_prox_site", type=G.mjGEOM_BOX, size=[PROX_LEN / 2, 0.011, 0.011],
                      pos=[PROX_LEN / 2, 0, 0], group=4)
        spec.add_sensor(name=f"{name}_prox_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{name}_prox_site")
        dist = prox.add_body(name=f"{name}_dist", pos=[PROX_LEN, 0, 0], gravcomp=1.0)
        dist.add_joint(name=f"{name}_dist", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                       range=[HAND_LOWER[1], HAND_UPPER[1]], damping=0.05, armature=0.002,
                       limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        g = dist.add_geom(name=f"{name}_dist_link", type=G.mjGEOM_CAPSULE, size=[0.007, 0, 0],
                          fromto=[0, 0, 0, DIST_LEN, 0, 0], mass=DIST_MASS, rgba=[0.3, 0.3, 0.33, 1],
                          **_SMOOTH)
        _contact(g, CONTACT_ARM)
        pad_y = inward * 0.006
        pad = dist.add_geom(name=f"{name}_pad", type=G.mjGEOM_BOX, size=[0.016, 0.004, 0.009],
                            pos=[DIST_LEN / 2 + 0.004, pad_y, 0], mass=PAD_MASS, condim=4,
                            friction=[1.5, 0.02, 0.001], solref=[0.01, 1.0],
                            solimp=[0.95, 0.99, 0.001, 0.5, 2.0], priority=1,
                            rgba=[0.1, 0.5, 0.8, 1])
        _contact(pad, CONTACT_ARM)
        dist.add_site(name=f"{name}_pad_site", type=G.mjGEOM_BOX, size=[0.026, 0.011, 0.012],
                      pos=[DIST_LEN / 2 + 0.004, 0, 0], group=4)
        spec.add_sensor(name=f"{name}_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{name}_pad_site")
        for part, kp in (("prox", FINGER_KP[0]), ("dist", FINGER_KP[1])):
            act = spec.add_actuator(name=f"hand_{name}_{part}", target=f"{name}_{part}",
                                    trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=kp)
            idx = 0 if part == "prox" else 1
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [HAND_LOWER[idx], HAND_UPPER[idx]]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-FINGER_TORQUE, FINGER_TORQUE]


def _exclude_hand_parts(spec: mujoco.MjSpec) -> None:
    """The hand's own parts (palm, each finger's links) never collide with each other: a
    finger closing on nothing would otherwise stop on the fingers opposite and its touch
    sensors would read a grasp. An idealisation, listed in docs/simulation.md."""
    bodies = [f"link_{_ARM[-1].joint.name}"] + [f"{n}_{p}" for n, _, _ in FINGERS
                                                 for p in ("prox", "dist")]
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            spec.add_exclude(bodyname1=a, bodyname2=b)


def _add_self_contact_sensor(spec: mujoco.MjSpec) -> None:
    """MuJoCo's contact sensor over the robot's subtree against itself: its value after a step
    is the number of contacts between two robot geoms (read by ``sim.self_contact``; computed
    in C, so counting costs nothing when the robot does not touch itself)."""
    s = spec.add_sensor(name=SELF_CONTACT_SENSOR, type=mujoco.mjtSensor.mjSENS_CONTACT,
                        objtype=mujoco.mjtObj.mjOBJ_XBODY, objname="base",
                        reftype=mujoco.mjtObj.mjOBJ_XBODY, refname="base")
    s.intprm = [1, 0, 1]  # data "found" (the number of matching contacts), no reduction, 1 slot


def add_robot(spec: mujoco.MjSpec) -> None:
    """Add the robot to ``spec``. Its base body sits at the world origin, so the base joint
    values *are* the world pose (x, y, yaw); the caller sets them to the start pose."""
    base = _add_base(spec)
    hand = _add_arm(spec, base)
    _add_hand(spec, hand)
    _exclude_hand_parts(spec)
    _add_self_contact_sensor(spec)
