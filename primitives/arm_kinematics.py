"""Arm kinematics on the robot's description: forward kinematics, Jacobians, inverse kinematics.

The one place the arm's chain is computed, for every primitive that moves or looks with the
arm (SEARCH's sweep, APPROACH's servo, PICK_OUT, PICK_UP, PLACE, RELEASE) and for the
simulator's vision-benchmark views. Everything here is computed from
:class:`primitives.robot.RobotDescription` alone (the URDF of a real robot would give the same
numbers), so primitives plan arm motions without touching a simulator. Poses are in the *base
frame* (x forward, y left, z up); a hand pose is the tool point (the grasp centre between the
pads, ``description.tool_offset`` in the last link) and the last link's rotation, whose columns
are the hand axes: x = approach direction, y = the direction the fingers close along (thumb
side to finger side), z = the hand's "up".

- :func:`forward_kinematics` (the last link's pose) and :func:`tool_pose` (the tool point) are
  one chain, :func:`_chain`; :func:`jacobian` is its geometric Jacobian.
- Two inverse kinematics solvers of that chain. :func:`solve_point` is closed-form for the
  lift / shoulder yaw / three pitch / wrist roll arm (:class:`ArmGeometry`): a point on the
  last link's x axis (the camera or the tool) at a given pitch and roll, every solution checked
  against :func:`forward_kinematics`. :func:`solve_ik` is damped least squares toward a full
  hand pose, with a null-space posture, for any chain.

Example::

    pose = tool_pose(desc, q)                    # where the grasp centre is now
    goal = HandPose(pose.position + (0.05, 0, 0), pose.rotation)
    sol = solve_ik(desc, goal, seed=q)          # 5 cm further forward, same orientation
    assert sol.converged
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from primitives.robot import RobotDescription

__all__ = [
    "ArmGeometry",
    "HandPose",
    "IkSolution",
    "clip_to_limits",
    "forward_kinematics",
    "hand_frame",
    "interpolate",
    "jacobian",
    "rotation_error",
    "solve_ik",
    "solve_point",
    "tool_pose",
]

Vec = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class HandPose:
    """A tool-point position (m) and hand rotation (3×3, columns = hand axes), base frame."""

    position: tuple[float, float, float]
    rotation: tuple[tuple[float, ...], ...]

    @staticmethod
    def of(position: Sequence[float] | Vec, rotation: Vec) -> HandPose:
        p = tuple(float(v) for v in position)
        r = tuple(tuple(float(v) for v in row) for row in np.asarray(rotation, dtype=float))
        return HandPose((p[0], p[1], p[2]), r)

    @property
    def p(self) -> Vec:
        return np.asarray(self.position, dtype=float)

    @property
    def r(self) -> Vec:
        return np.asarray(self.rotation, dtype=float)

    def moved(self, delta: Sequence[float]) -> HandPose:
        """The same orientation, the tool point moved by ``delta`` (base frame)."""
        return HandPose.of(self.p + np.asarray(delta, dtype=float), self.r)


@dataclass(frozen=True, slots=True)
class IkSolution:
    """Joint values and what is left of the error: position (m) and rotation (rad)."""

    q: tuple[float, ...]
    position_error: float
    rotation_error: float
    iterations: int
    converged: bool


def hand_frame(approach_yaw: float, pitch: float = 0.0, roll: float = 0.0) -> Vec:
    """Hand rotation whose x axis points along azimuth ``approach_yaw`` tilted down by ``pitch``
    (rad, positive = pointing down), rolled by ``roll`` about its x axis; with ``pitch = roll = 0``
    the hand's z is the base's z."""
    cy, sy = math.cos(approach_yaw), math.sin(approach_yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    out: Vec = rz @ ry @ rx
    return out


def _skew(axis: Vec) -> Vec:
    return np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])


def _axis_rotation(axis: Vec, angle: float) -> Vec:
    k = _skew(axis)
    out: Vec = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return out


_EYE = np.eye(3)
_EYE.setflags(write=False)
_ZERO = np.zeros(3)
_ZERO.setflags(write=False)


@dataclass(frozen=True, slots=True)
class _Joint:
    """What :func:`_chain` needs of a joint, computed once per description."""

    slide: bool
    origin: Vec
    axis: Vec   # unit
    k: Vec      # its skew matrix and that squared (Rodrigues' formula)
    kk: Vec


@functools.lru_cache(maxsize=16)
def _joints(desc: RobotDescription) -> tuple[tuple[_Joint, ...], Vec]:
    """The description's joints, prepared for :func:`_chain`, and the tool offset: the same
    arrays :func:`_chain` would build at every call (the IK calls it thousands of times)."""
    out = []
    for joint in desc.arm:
        a = np.asarray(joint.axis, dtype=float)
        a = a / np.linalg.norm(a)
        k = _skew(a)
        out.append(_Joint(joint.kind == "slide", np.asarray(joint.origin, dtype=float), a, k,
                          k @ k))
    return tuple(out), np.asarray(desc.tool_offset, dtype=float)


def _cross(a: Vec, b: Vec) -> tuple[float, float, float]:
    """``np.cross`` of two 3-vectors, the same arithmetic without its dispatch overhead."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


def _chain(desc: RobotDescription, q: Sequence[float]) -> tuple[list[Vec], list[Vec], Vec, Vec]:
    """Per joint: its axis and its origin in the base frame; then the last link's pose."""
    if len(q) != len(desc.arm):
        raise ValueError(f"expected {len(desc.arm)} joint values, got {len(q)}")
    joints, _ = _joints(desc)
    pos, rot = _ZERO, _EYE  # never written to: every update below makes a new array
    axes: list[Vec] = []
    origins: list[Vec] = []
    for joint, value in zip(joints, q):
        pos = pos + rot @ joint.origin
        a = joint.axis
        axes.append(rot @ a)
        origins.append(pos.copy())
        if joint.slide:
            pos = pos + rot @ (a * float(value))
        else:
            v = float(value)
            rot = rot @ (_EYE + math.sin(v) * joint.k + (1.0 - math.cos(v)) * joint.kk)
    return axes, origins, pos, rot


def forward_kinematics(description: RobotDescription, q: Sequence[float]) -> tuple[Vec, Vec]:
    """Position and rotation matrix of the last arm link in the base frame for joint values ``q``.

    The tool point is ``pos + rot @ description.tool_offset``; the wrist force-torque sensor's
    frame (:class:`~primitives.robot.Wrench`) is this link's.

    Raises:
        ValueError: if ``q`` does not have one value per arm joint.
    """
    _, _, pos, rot = _chain(description, q)
    return np.array(pos), np.array(rot)  # the caller's own arrays (_chain may share constants)


def tool_pose(desc: RobotDescription, q: Sequence[float]) -> HandPose:
    """The tool point and hand rotation for joint values ``q``."""
    _, _, pos, rot = _chain(desc, q)
    return HandPose.of(pos + rot @ _joints(desc)[1], rot)


def _jacobian_of(desc: RobotDescription, chain: tuple[list[Vec], list[Vec], Vec, Vec],
                 offset: Vec | None = None) -> Vec:
    """The Jacobian of the point ``offset`` of the last link (default: the tool point)."""
    axes, origins, pos, rot = chain
    tool = pos + rot @ (_joints(desc)[1] if offset is None else offset)
    jac = np.zeros((6, len(desc.arm)))
    for i, joint in enumerate(desc.arm):
        if joint.kind == "slide":
            jac[:3, i] = axes[i]
        else:
            jac[:3, i] = _cross(axes[i], tool - origins[i])
            jac[3:, i] = axes[i]
    return jac


def jacobian(desc: RobotDescription, q: Sequence[float]) -> Vec:
    """The 6×n geometric Jacobian of the tool point (rows: linear velocity, angular velocity)."""
    return _jacobian_of(desc, _chain(desc, q))


def rotation_error(current: Vec, goal: Vec) -> Vec:
    """A small-angle rotation vector taking ``current`` to ``goal`` (base frame)."""
    x = y = z = 0.0
    for i in range(3):
        cx, cy, cz = _cross(current[:, i], goal[:, i])
        x, y, z = x + cx, y + cy, z + cz
    out: Vec = 0.5 * np.array([x, y, z])
    return out


def clip_to_limits(desc: RobotDescription, q: Sequence[float]) -> tuple[float, ...]:
    return tuple(min(max(float(v), j.lower), j.upper) for v, j in zip(q, desc.arm))


def solve_ik(desc: RobotDescription, goal: HandPose, seed: Sequence[float], *,
             posture: Sequence[float] | None = None,
             posture_weights: Sequence[float] | None = None, posture_gain: float = 0.3,
             settle_posture: bool = True,
             orientation_weight: float = 0.3, damping: float = 1e-3, max_iterations: int = 200,
             position_tolerance: float = 2e-4, rotation_tolerance: float = 2e-3,
             step: float = 0.7, point: Sequence[float] | None = None) -> IkSolution:
    """Damped least squares from ``seed`` toward ``goal``, joint limits respected.

    ``goal.position`` is where the tool point goes, or with ``point`` where that point of the
    last link goes (``description.hand_camera_offset``: the hand camera); errors are of it.

    ``orientation_weight`` scales rotation errors (rad) against position errors (m): 0.3 says a
    radian matters like 30 cm. The arm is redundant in its vertical plane (the lift against the
    shoulder pitch); ``posture`` resolves that: while converging, each iteration also moves
    ``posture_gain`` of the way toward it (per joint scaled by ``posture_weights``) inside the
    Jacobian's null space (until it settles, or with ``settle_posture=False`` only until the
    pose is reached: a path solved waypoint by waypoint then drifts toward the posture a little
    at each); a final polish without it removes what the damping leaked into the tool pose.
    The solution is the last iterate whether or not it converged; check ``converged`` (a goal
    out of reach leaves it False, never raises).

    Raises:
        ValueError: ``seed`` (or ``posture``) has the wrong length.
    """
    n = len(desc.arm)
    q = np.asarray(clip_to_limits(desc, seed), dtype=float)
    pref = None if posture is None else np.asarray(posture, dtype=float)
    if pref is not None and pref.shape != (n,):
        raise ValueError(f"posture: expected {n} joint values, got {pref.shape[0]}")
    pw = np.ones(n) if posture_weights is None else np.asarray(posture_weights, dtype=float)
    lo = np.array([j.lower for j in desc.arm])
    hi = np.array([j.upper for j in desc.arm])
    w = np.array([1.0, 1.0, 1.0, orientation_weight, orientation_weight, orientation_weight])
    goal_p, goal_r = goal.p, goal.r
    offset = _joints(desc)[1] if point is None else np.asarray(point, dtype=float)
    total = 0
    ep = er = math.inf
    for phase_posture in ((True, False) if pref is not None else (False,)):
        for _ in range(max_iterations):
            chain = _chain(desc, q.tolist())
            e_p = goal_p - (chain[2] + chain[3] @ offset)
            e_r = rotation_error(chain[3], goal_r)
            ep, er = float(np.linalg.norm(e_p)), float(np.linalg.norm(e_r))
            pull = (posture_gain * pw * (pref - q)) if (phase_posture and pref is not None) \
                else None
            if ep < position_tolerance and er < rotation_tolerance and (
                    pull is None or not settle_posture or float(np.max(np.abs(pull))) < 1e-4):
                break
            total += 1
            jac = _jacobian_of(desc, chain, offset) * w[:, None]
            err = np.concatenate([e_p, e_r]) * w
            pinv = jac.T @ np.linalg.inv(jac @ jac.T + damping * np.eye(6))
            dq = pinv @ err
            if pull is not None:
                dq = dq + (np.eye(n) - pinv @ jac) @ pull
            q = np.clip(q + step * dq, lo, hi)
    _, _, pos, rot = _chain(desc, q.tolist())
    ep = float(np.linalg.norm(goal_p - (pos + rot @ offset)))
    er = float(np.linalg.norm(rotation_error(rot, goal_r)))
    ok = ep < 5 * position_tolerance and er < 5 * rotation_tolerance
    return IkSolution(tuple(float(v) for v in q), ep, er, total, ok)


def interpolate(a: HandPose, b: HandPose, s: float) -> HandPose:
    """The pose a fraction ``s`` of the way from ``a`` to ``b``: positions linearly, rotations
    along the shortest arc (axis-angle of ``aᵀb`` scaled by ``s``)."""
    rel = a.r.T @ b.r
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(rel)) - 1.0) / 2.0)))
    if angle < 1e-9:
        rot = a.r
    else:
        axis = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:  # a half turn: any axis orthogonal to the fixed points will do
            w, v = np.linalg.eigh(rel + rel.T)
            axis = v[:, int(np.argmax(w))]
        else:
            axis = axis / norm
        rot = a.r @ _axis_rotation(axis, s * angle)
    return HandPose.of(a.p + s * (b.p - a.p), rot)


# ------------------------------------------------------------ closed form

_KINDS = (("slide", (0, 0, 1)), ("hinge", (0, 0, 1)), ("hinge", (0, 1, 0)), ("hinge", (0, 1, 0)),
          ("hinge", (0, 1, 0)), ("hinge", (1, 0, 0)))


@dataclass(frozen=True, slots=True)
class ArmGeometry:
    """The numbers of the lift / yaw / pitch-pitch-pitch / roll chain the closed form needs.

    ``shoulder_xy`` is the shoulder yaw axis in the base frame; ``shoulder_z0`` the height of
    the first pitch joint at lift 0; ``l1``, ``l2`` the upper arm and forearm; ``wrist`` the
    wrist pitch joint to the last link's origin; ``lower``/``upper`` the joint limits.
    """

    description: RobotDescription
    shoulder_xy: tuple[float, float]
    shoulder_z0: float
    radial0: float
    l1: float
    l2: float
    wrist: float
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    @staticmethod
    def from_description(desc: RobotDescription) -> ArmGeometry:
        """Raises ``ValueError`` if the arm is not the chain this closed form is for."""
        arm = desc.arm
        if len(arm) != 6 or any((j.kind, tuple(j.axis)) != k for j, k in zip(arm, _KINDS)):
            raise ValueError("arm_kinematics: expected a lift, shoulder yaw, three pitch joints "
                             "and a wrist roll (slide z, hinge z, hinge y x3, hinge x)")
        for j in arm[3:]:
            if abs(j.origin[1]) > 1e-12 or abs(j.origin[2]) > 1e-12:
                raise ValueError(f"arm_kinematics: joint {j.name} origin must lie on the link "
                                 "x axis")
        if abs(arm[2].origin[1]) > 1e-12 or abs(arm[1].origin[0]) > 1e-12 \
                or abs(arm[1].origin[1]) > 1e-12:
            raise ValueError("arm_kinematics: the shoulder pitch must sit on the shoulder yaw axis")
        lift, yaw, pitch = arm[0].origin, arm[1].origin, arm[2].origin
        return ArmGeometry(desc, (lift[0], lift[1]), lift[2] + yaw[2] + pitch[2], pitch[0],
                           arm[3].origin[0], arm[4].origin[0], arm[5].origin[0],
                           tuple(j.lower for j in arm), tuple(j.upper for j in arm))


def _two_link(g: ArmGeometry, rho: float, dz: float, elbow_up: bool
              ) -> tuple[float, float] | None:
    """Shoulder and elbow pitch (down-positive) putting the wrist pitch joint at (rho, dz)."""
    r2 = rho * rho + dz * dz
    c = (r2 - g.l1 ** 2 - g.l2 ** 2) / (2.0 * g.l1 * g.l2)
    if abs(c) > 0.9995:
        return None
    b2 = -math.acos(c) if elbow_up else math.acos(c)  # up-positive elbow bend
    b1 = math.atan2(dz, rho) - math.atan2(g.l2 * math.sin(b2), g.l1 + g.l2 * math.cos(b2))
    return -b1, -b2


def _margin(g: ArmGeometry, q: Sequence[float]) -> float:
    return min(min(v - lo, hi - v) for v, lo, hi in zip(q, g.lower, g.upper))


def solve_point(g: ArmGeometry, point_base: Sequence[float] | Vec, offset_x: float,
                pitch: float = 0.0, roll: float = 0.0,
                prefer: Sequence[float] | Vec | None = None,
                min_margin: float = 0.03) -> tuple[float, ...] | None:
    """Joint values putting the point ``offset_x`` along the last link's x axis (the camera or
    the tool) at ``point_base`` (base frame), the hand pitched ``pitch`` rad down and rolled
    ``roll``; the hand's heading is then the direction from the shoulder axis to the point.

    Returns ``None`` when no solution is inside the joint limits by ``min_margin``. With
    ``prefer`` (usually the current joints) its lift is kept if that works, and the solution
    nearest to it is chosen; otherwise the one with the largest limit margin.
    """
    px, py, pz = (float(v) for v in point_base)
    dx, dy = px - g.shoulder_xy[0], py - g.shoulder_xy[1]
    radius = math.hypot(dx, dy)
    reach = g.wrist + offset_x
    rho = radius - reach * math.cos(pitch) - g.radial0
    if radius < 1e-6:
        return None
    yaw = math.atan2(dy, dx)
    wz = pz + reach * math.sin(pitch)
    lo, hi = g.lower[0], g.upper[0]
    lifts = [float(v) for v in np.linspace(lo, hi, 35)]
    if prefer is not None:
        lifts.insert(0, min(hi, max(lo, float(prefer[0]))))
    best: tuple[float, ...] | None = None
    best_key = -math.inf
    for k, lift in enumerate(lifts):
        for up in (True, False):
            sol = _two_link(g, rho, wz - (g.shoulder_z0 + lift), up)
            if sol is None:
                continue
            q = (lift, yaw, sol[0], sol[1], pitch - sol[0] - sol[1], roll)
            m = _margin(g, q)
            if m < min_margin:
                continue
            if prefer is not None:
                key = -float(np.abs(np.subtract(q, prefer)).sum())
                if k == 0 and m >= 0.2:
                    key += 100.0  # keep the lift: smooth sweeps and servo steps
            else:
                key = m
            if key > best_key:
                best, best_key = q, key
    if best is None:
        return None
    pos, rot = forward_kinematics(g.description, best)
    got = pos + rot @ np.array([offset_x, 0.0, 0.0])
    if float(np.linalg.norm(got - np.array([px, py, pz]))) > 1e-6:  # pragma: no cover
        raise AssertionError("arm_kinematics: closed form disagrees with forward kinematics: "
                             f"{got}")
    return best
