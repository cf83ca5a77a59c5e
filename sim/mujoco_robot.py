"""``MujocoRobot``: the :class:`primitives.robot.Robot` interface on a MuJoCo world.

The primitives see only the Protocol methods. The rest of the public surface (``model``,
``data``, ``true_pose``, ``world``) is for the ground-truth monitor, tests, rendering and
recording, never for primitives.

Odometry is integrated at the encoder rate (every ``ENCODER_PERIOD`` s of simulated time) from
simulated wheel encoders: the wheel-angle increments that the base's true motion over the
period implies, inflated by each wheel's slip and perturbed by encoder noise, fed through the
mecanum forward kinematics. It is never set from the simulator's base pose.

Camera frames come through the appearance gap (``WorldFaults.appearance``, ``sim.appearance``):
the renderer draws the *true* camera (focal length, principal point and, for the hand camera,
the mount off by the run's drawn calibration error) and the sensor model adds motion blur,
exposure, shot and read noise; ``CameraImage.fovy_deg`` and the description stay nominal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from primitives.robot import (
    CameraImage,
    CameraName,
    HandState,
    JointState,
    RangeScan,
    RobotDescription,
    Wrench,
)
from primitives.world_map import Pose2D
from sim.appearance import CalibrationDraw, corrupt_frame, draw_calibration, motion_blur_px
from sim.drive_limits import BASE_RAMP, BASE_RAMP_LOADED, LIFT_RAMP, toward, toward_scalar
from sim.dynamics import DynamicsMeter, loaded
from sim.faults import Occlusion, Streams, WorldFaults, streams
from sim.footprint import Footprint
from sim.mecanum import MECANUM
from sim.rendering import CameraRenderer
from sim.robot_model import (
    ARM_JOINTS,
    DESCRIPTION,
    FINGERS,
    FOOTPRINT_HALF,
    HAND_JOINTS,
    SCAN_HEIGHT,
    SCAN_MAX_RANGE,
    SCAN_RAYS,
    WRIST_FT_SITE,
    scan_angles,
)
from sim.self_contact import SelfContactCounter
from sim.world import World, book_placements
from sim.world_builder import build_model, start_qpos
from sim.world_loader import DEFAULT_WORLD, load_world

__all__ = ["CONTACT_FORCE_THRESHOLD", "ENCODER_STEPS", "OCCLUSION_GREY", "MujocoRobot",
           "paint_occlusion"]

CONTACT_FORCE_THRESHOLD = 0.05  # N on a finger's touch sensors counts as a contact
ENCODER_STEPS = 5  # physics steps per encoder reading: 10 ms, a 100 Hz wheel-encoder loop
PARK_OFFSET = 3.0  # removed books wait this far outside the room, standing on the floor
OCCLUSION_GREY = 90  # the flat grey of a camera occlusion fault
#: a hidden obstacle a fault brings in is set down only this far (m) clear of the base (a person
#: puts a box down beside a robot, not on it); until then it waits
OBSTACLE_CLEARANCE = 0.10


def paint_occlusion(img: npt.NDArray[np.uint8], occ: Occlusion) -> None:
    """Grey out ``occ``'s rectangle (fractions of the frame) in ``img``, in place: what a
    :class:`~sim.faults.CameraFault` occlusion does to a frame."""
    h, w = img.shape[:2]
    img[int(occ.y0 * h):int(occ.y1 * h), int(occ.x0 * w):int(occ.x1 * w)] = OCCLUSION_GREY


class MujocoRobot:
    """The simulated mobile manipulator in ``world``.

    Args:
        world: a loaded :class:`~sim.world.World` or a path to a world file.
        seed: the one seed every random choice of the run flows from.
        faults: what goes wrong (:class:`~sim.faults.WorldFaults`; default: nominal noise).
        sleep: let resting books sleep (MuJoCo island sleeping); off only for benchmarks.
        camera_size: (width, height) of the base camera.
        hand_camera_size: (width, height) of the hand camera: VGA, because SEARCH tells a
            title from a one-word look-alike only with glyphs of ~10 px (docs/vision.md).
        books: leave the books out (a benchmark baseline; the target is then absent).
    """

    def __init__(self, world: World | str | Path = DEFAULT_WORLD, *, seed: int = 0,
                 faults: WorldFaults | None = None, sleep: bool = True,
                 camera_size: tuple[int, int] = (320, 240),
                 hand_camera_size: tuple[int, int] = (640, 480), books: bool = True) -> None:
        self.world = world if isinstance(world, World) else load_world(world)
        self.faults = WorldFaults() if faults is None else faults
        self.seed = seed
        self.model = build_model(self.world, sleep=sleep, books=books)
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = start_qpos(self.model, self.world)
        m = self.model
        self._arm_q = np.array([m.joint(n).qposadr[0] for n in ARM_JOINTS])
        self._arm_v = np.array([m.joint(n).dofadr[0] for n in ARM_JOINTS])
        self._hand_q = np.array([m.joint(n).qposadr[0] for n in HAND_JOINTS])
        self._arm_act = np.array([m.actuator(f"arm_{n}").id for n in ARM_JOINTS])
        hand_act = [f"hand_{f}_{p}" for f, _, _ in FINGERS for p in ("prox", "dist")]
        self._hand_act = np.array([m.actuator(n).id for n in hand_act])
        self._drive = [m.actuator(f"drive_{n}").id for n in ("x", "y", "yaw")]
        self._base_q = int(m.joint("base_x").qposadr[0])  # x, y, yaw are consecutive
        self._base_v = int(m.joint("base_x").dofadr[0])
        self._base_body = int(m.body("base").id)
        self._ray_group = np.array([1, 0, 1, 1, 0, 1], np.uint8)  # no visual-only groups 1, 4
        self._ray_geom = np.zeros(SCAN_RAYS, np.int32)
        self._ray_dist = np.zeros(SCAN_RAYS)
        self._touch_adr = np.array([[m.sensor(f"{f}_touch").adr[0],
                                     m.sensor(f"{f}_prox_touch").adr[0]] for f, _, _ in FINGERS])
        self._ft_adr = (int(m.sensor("wrist_force").adr[0]), int(m.sensor("wrist_torque").adr[0]))
        self._angles = scan_angles()
        #: ground truth: physics steps in which the robot touched itself (sim.self_contact)
        self.self_contacts = SelfContactCounter(m)
        #: ground truth: peak lift speed and base accelerations (sim.dynamics)
        self.dynamics = DynamicsMeter()
        self._hand_weight = DESCRIPTION.hand_mass * float(np.linalg.norm(m.opt.gravity))
        self._loaded = False  # a payload at the wrist (the meter's "with a book")
        self._ft_site = int(m.site(WRIST_FT_SITE).id)
        self._lift_v = int(self._arm_v[0])
        self.data.ctrl[self._arm_act] = self.data.qpos[self._arm_q]
        self.data.ctrl[self._hand_act] = self.data.qpos[self._hand_q]
        mujoco.mj_forward(m, self.data)

        self._rng: Streams = streams(seed)
        self._nominal_fovy = {c: float(m.cam_fovy[m.camera(f"{c}_cam").id])
                              for c in ("hand", "base")}
        self._nominal_light = m.light_diffuse.copy()
        hc = m.camera("hand_cam").id
        self._nominal_hand_cam = (m.cam_pos[hc].copy(), m.cam_quat[hc].copy())
        #: the drawn calibration errors (ground truth: what the robot's model gets wrong)
        self.calibration = self.draw_appearance(self._rng.appearance)
        slip = self.faults.slip
        self._slip = np.clip(slip.ratio * (1.0 + slip.spread * self._rng.slip.uniform(
            -1.0, 1.0, 4)), 0.0, 0.95)
        s = self.world.start
        self._odom = [s.x, s.y, s.yaw]
        self._enc_from = (s.x, s.y, s.yaw)  # true pose at the last encoder reading
        self._enc_count = 0
        self._cmd = (0.0, 0.0, 0.0)
        self._ground = (0.0, 0.0, 0.0)  # body twist the slipping wheels actually deliver
        self._delivered = (0.0, 0.0)  # world-frame base velocity the ramped drive commands
        self._lift_goal = float(self.data.ctrl[self._arm_act[0]])  # the lift's target
        self._camera_sizes = {"hand": hand_camera_size, "base": camera_size}
        self._renderers: dict[tuple[int, int], CameraRenderer] = {}
        self._events_done: set[int] = set()
        self._book_body = {p.book.id: int(m.body(f"book_{p.book.id}").id)
                           for p in book_placements(self.world)} if books else {}

    # ----------------------------------------------------------------------- Robot protocol
    @property
    def description(self) -> RobotDescription:
        return DESCRIPTION

    @property
    def time(self) -> float:
        return float(self.data.time)

    def odometry(self) -> Pose2D:
        """The estimate at the last encoder reading (at most 10 ms old, like a 100 Hz topic)."""
        x, y, yaw = self._odom
        return Pose2D(float(x), float(y), math.atan2(math.sin(yaw), math.cos(yaw)))

    def reset_odometry(self, pose: Pose2D) -> None:
        self.teleported()  # latch the encoder counters: motion is counted from now on
        self._odom = [float(pose.x), float(pose.y), float(pose.yaw)]

    def range_scan(self) -> RangeScan:
        x, y, yaw = self.data.qpos[self._base_q:self._base_q + 3]
        a = np.asarray(self._angles) + yaw
        vec = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1).ravel()
        mujoco.mj_multiRay(self.model, self.data, np.array([x, y, SCAN_HEIGHT]), vec,
                           self._ray_group, 1, self._base_body, self._ray_geom, self._ray_dist,
                           None, SCAN_RAYS, SCAN_MAX_RANGE)
        raw = self._ray_dist.copy()
        noise = self.faults.noise
        hit = (raw >= 0.0) & (raw <= SCAN_MAX_RANGE)
        if noise.range > 0.0:
            raw = raw + self._rng.range.normal(0.0, noise.range, raw.shape)
        if noise.range_dropout > 0.0:
            hit &= self._rng.range.random(raw.shape) >= noise.range_dropout
        ranges = np.where(hit, np.maximum(raw, 0.0), math.inf)
        return RangeScan(self.time, self._angles, tuple(ranges.tolist()),
                         SCAN_MAX_RANGE, SCAN_HEIGHT)

    def camera_image(self, camera: CameraName) -> CameraImage | None:
        if camera not in ("hand", "base"):
            raise ValueError(f"unknown camera {camera!r}; expected 'hand' or 'base'")
        fault = next((c for c in self.faults.cameras if c.camera == camera), None)
        if fault is not None and fault.dropout > 0.0 and self._rng.camera.random() < fault.dropout:
            return None
        name = f"{camera}_cam"
        img = self.renderer(*self._camera_sizes[camera]).render(self.data, name)
        img = self._sensor(camera, name, img)
        if self.faults.noise.pixel > 0.0:
            n = self._rng.camera.standard_normal(img.shape, dtype=np.float32)
            img = np.clip(img + n * self.faults.noise.pixel, 0, 255).astype(np.uint8)
        if fault is not None:
            for occ in fault.occlusions:
                if occ.start <= self.time < occ.end:
                    paint_occlusion(img, occ)
        img.setflags(write=False)
        # The nominal field of view: what the calibration says, not what the renderer used.
        return CameraImage(self.time, camera, img, self._nominal_fovy[camera])

    def arm_state(self) -> JointState:
        d = self.data
        q = np.array(d.qpos[self._arm_q], dtype=float)
        if self.faults.noise.joint > 0.0:
            q = q + self._rng.joint.normal(0.0, self.faults.noise.joint, q.shape)
        return JointState(tuple(map(float, q)), tuple(map(float, d.qvel[self._arm_v])),
                          tuple(map(float, d.actuator_force[self._arm_act])))

    def hand_state(self) -> HandState:
        d = self.data
        q = np.array(d.qpos[self._hand_q], dtype=float)
        if self.faults.noise.joint > 0.0:
            q = q + self._rng.joint.normal(0.0, self.faults.noise.joint, q.shape)
        forces = tuple(float(f) for f in d.sensordata[self._touch_adr].sum(axis=1))
        return HandState(tuple(map(float, q)), tuple(map(float, d.actuator_force[self._hand_act])),
                         forces, tuple(f > CONTACT_FORCE_THRESHOLD for f in forces))

    def wrist_wrench(self) -> Wrench:
        """MuJoCo's force and torque sensors at the wrist site, with the child (the hand) as
        the one pushing: the sign flipped so that a weight hanging from the hand pulls along
        gravity."""
        d = self.data
        fa, ta = self._ft_adr
        f = -np.array(d.sensordata[fa:fa + 3], dtype=float)
        t = -np.array(d.sensordata[ta:ta + 3], dtype=float)
        sigma = self.faults.noise.wrench
        if sigma > 0.0:
            f = f + self._rng.wrench.normal(0.0, sigma, 3)
            t = t + self._rng.wrench.normal(0.0, sigma / 10.0, 3)
        return Wrench(self.time, (float(f[0]), float(f[1]), float(f[2])),
                      (float(t[0]), float(t[1]), float(t[2])))

    def set_base_twist(self, vx: float, vy: float, wz: float) -> None:
        vals = (float(vx), float(vy), float(wz))
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"base twist must be finite, got {vals}")
        vmax, wmax = DESCRIPTION.max_base_speed, DESCRIPTION.max_base_yaw_rate
        speed = math.hypot(vals[0], vals[1])
        k = min(1.0, vmax / speed) if speed > 0 else 1.0
        self._cmd = (vals[0] * k, vals[1] * k, max(-wmax, min(wmax, vals[2])))
        self._update_ground_twist()

    def set_arm_targets(self, positions: Sequence[float]) -> None:
        """Position targets for the arm; the lift gets to its own at its rated speed
        (``sim.drive_limits``)."""
        lift = self._arm_act[0]
        setpoint = float(self.data.ctrl[lift])
        self._set_targets(positions, self._arm_act, "arm")
        self._lift_goal = float(self.data.ctrl[lift])
        self.data.ctrl[lift] = setpoint

    def set_hand_targets(self, positions: Sequence[float]) -> None:
        self._set_targets(positions, self._hand_act, "hand")

    def step(self, dt: float) -> None:
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"dt must be positive, got {dt}")
        h = self.model.opt.timestep
        n = max(1, round(dt / h))
        if self.faults.slip.jitter > 0.0:
            self._slip = np.clip(self._slip + self._rng.slip.normal(
                0.0, self.faults.slip.jitter, 4), 0.0, 0.95)
            self._update_ground_twist()
        for _ in range(n):
            self._events()
            self._drive_step()
            mujoco.mj_step(self.model, self.data)
            self.self_contacts.update(self.data)
            self._enc_count += 1
            if self._enc_count == ENCODER_STEPS:
                self._read_encoders(self._enc_count * h)
                self._meter_base(ENCODER_STEPS * h)

    # ----------------------------------------------------------------------- simulator side
    def true_pose(self) -> Pose2D:
        """The base pose in the simulator (ground truth; for monitors and tests only)."""
        q = self.data.qpos[self._base_q:self._base_q + 3]
        return Pose2D(float(q[0]), float(q[1]), math.atan2(math.sin(q[2]), math.cos(q[2])))

    def book_body(self, book_id: str) -> int:
        """The MuJoCo body id of a shelved book; KeyError if the book is not in the world."""
        return self._book_body[book_id]

    def teleported(self) -> None:
        """Tell the encoders the base was moved by hand (tests, snapshots): the jump is not
        wheel motion."""
        q = self.data.qpos
        b = self._base_q
        self._enc_from = (float(q[b]), float(q[b + 1]), float(q[b + 2]))
        self._enc_count = 0
        self.dynamics.teleported()

    def place_arm(self, q: Sequence[float]) -> None:
        """Put the arm at joints ``q`` by hand, at rest, its servos holding there (tests and
        scene set-ups): the lift's drive starts from there, not from where it was."""
        d = self.data
        d.qpos[self._arm_q] = np.asarray(list(q), dtype=float)
        d.qvel[self._arm_v] = 0.0
        self._set_targets(q, self._arm_act, "arm")
        self._lift_goal = float(d.ctrl[self._arm_act[0]])
        mujoco.mj_forward(self.model, d)

    def wheel_slip(self) -> tuple[float, ...]:
        """The current per-wheel slip ratios (ground truth of the slip fault)."""
        return tuple(float(s) for s in self._slip)

    def renderer(self, width: int, height: int) -> CameraRenderer:
        """The offscreen renderer for frames of this size, made on first use and shared by the
        robot's cameras and anything recording it (each is a GL context: ~0.3 CPU-s to make);
        :meth:`close` closes it."""
        renderer = self._renderers.get((width, height))
        if renderer is None:
            renderer = self._renderers[(width, height)] = CameraRenderer(self.model, width, height)
        return renderer

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def draw_appearance(self, rng: np.random.Generator,
                        camera_rng: np.random.Generator | None = None) -> CalibrationDraw:
        """Draw lighting and calibration errors from ``rng`` and put them into the model, from
        the nominal values each time: the renderer draws the true camera, the description and
        the reported ``fovy_deg`` stay nominal (``sim.appearance``). Done once at
        construction from the seed; the view generator redraws per view (and hands the
        per-frame noise its own ``camera_rng``, so each view is replayable alone)."""
        gap, m = self.faults.appearance, self.model
        if camera_rng is not None:
            self._rng = dataclasses.replace(self._rng, camera=camera_rng)
        light = gap.lighting
        for i in range(m.nlight):
            gain = 1.0 + (rng.uniform(-light.intensity, light.intensity)
                          if light.intensity > 0 else 0.0)
            tint = 1.0 + (rng.uniform(-light.tint, light.tint, 3) if light.tint > 0 else 0.0)
            m.light_diffuse[i] = np.clip(self._nominal_light[i] * gain * tint, 0.0, 1.0)
        cal = draw_calibration(gap.calibration, rng)
        for cam, nominal in self._nominal_fovy.items():
            half = math.radians(nominal) / 2.0
            m.cam_fovy[m.camera(f"{cam}_cam").id] = math.degrees(
                2.0 * math.atan(math.tan(half) / cal.focal_scale[cam]))
        cid = m.camera("hand_cam").id
        pos, quat = self._nominal_hand_cam
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, quat)
        m.cam_pos[cid] = pos + rot.reshape(3, 3) @ np.asarray(cal.hand_eye_shift)
        rv = np.asarray(cal.hand_eye_rotvec)
        angle = float(np.linalg.norm(rv))
        q = quat.copy()
        if angle > 0.0:
            dq = np.zeros(4)
            mujoco.mju_axisAngle2Quat(dq, rv / angle, angle)
            mujoco.mju_mulQuat(q, quat, dq)
        m.cam_quat[cid] = q
        mujoco.mj_forward(m, self.data)
        self.calibration = cal
        return cal

    # ----------------------------------------------------------------------- internals
    def _sensor(self, camera: CameraName, name: str,
                img: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
        """The appearance gap on a rendered frame: principal-point error, motion blur while
        the camera moves, exposure, shot and read noise."""
        gap = self.faults.appearance
        noise = gap.camera
        blur = (0.0, 0.0)
        if noise.shutter_s > 0.0:
            vel = np.zeros(6)
            mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_CAMERA,
                                     self.model.camera(name).id, vel, 1)
            focal = 0.5 * img.shape[0] / math.tan(math.radians(self._nominal_fovy[camera]) / 2)
            blur = motion_blur_px(vel, focal, noise)
        return corrupt_frame(img, noise, self._rng.camera,
                             self.calibration.principal_shift[camera], blur)

    def _set_targets(self, positions: Sequence[float], act: npt.NDArray[np.int_],
                     what: str) -> None:
        vals = np.asarray(list(positions), dtype=float)
        if vals.shape != (len(act),):
            raise ValueError(f"{what} targets: expected {len(act)} values, got {vals.shape[0]}")
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"{what} targets must be finite")
        lo, hi = self.model.actuator_ctrlrange[act].T
        self.data.ctrl[act] = np.clip(vals, lo, hi)

    def _update_ground_twist(self) -> None:
        w = MECANUM.wheel_speeds(*self._cmd)
        s = self._slip
        self._ground = MECANUM.twist((w[0] * (1 - s[0]), w[1] * (1 - s[1]),
                                      w[2] * (1 - s[2]), w[3] * (1 - s[3])))

    def _drive_step(self) -> None:
        """One physics step of the drives: the base's world-frame velocity ramped toward the
        commanded twist, the lift's setpoint toward its target (``sim.drive_limits``)."""
        vx, vy, wz = self._ground
        yaw = self.data.qpos[self._base_q + 2]
        c, s = math.cos(yaw), math.sin(yaw)
        h = float(self.model.opt.timestep)
        ramp = BASE_RAMP_LOADED if self._loaded else BASE_RAMP
        self._delivered = toward(self._delivered, (c * vx - s * vy, s * vx + c * vy), ramp * h)
        ctrl = self.data.ctrl
        ctrl[self._drive[0]] = self._delivered[0]
        ctrl[self._drive[1]] = self._delivered[1]
        ctrl[self._drive[2]] = wz
        lift = self._arm_act[0]
        ctrl[lift] = toward_scalar(float(ctrl[lift]), self._lift_goal, LIFT_RAMP * h)

    def _meter_base(self, period: float) -> None:
        """Every encoder period: the lift's true speed, the payload test and the base's true
        acceleration (``sim.dynamics``)."""
        fa = self._ft_adr[0]
        d = self.data
        self.dynamics.lift(float(d.qvel[self._lift_v]))
        # the vertical part of the wrist's load (world frame): a base acceleration loads the
        # wrist sideways, a book's weight straight down
        r = d.site_xmat[self._ft_site]
        f = d.sensordata
        vertical = abs(float(r[6] * f[fa] + r[7] * f[fa + 1] + r[8] * f[fa + 2]))
        self._loaded = loaded(vertical, self._hand_weight)
        v = self._base_v
        self.dynamics.base(float(d.qvel[v]), float(d.qvel[v + 1]), period, self._loaded)

    def _read_encoders(self, elapsed: float) -> None:
        """One encoder reading: wheel-angle increments over the last period -> odometry."""
        q = self.data.qpos
        b = self._base_q
        x, y, yaw = float(q[b]), float(q[b + 1]), float(q[b + 2])
        x0, y0, yaw0 = self._enc_from
        self._enc_from = (x, y, yaw)
        self._enc_count = 0
        dyaw = yaw - yaw0
        mid = yaw0 + 0.5 * dyaw
        c, s = math.cos(mid), math.sin(mid)
        dx, dy = x - x0, y - y0
        # Wheel-angle increments are linear in the body-frame displacement (same map as speeds).
        w = MECANUM.wheel_speeds(c * dx + s * dy, -s * dx + c * dy, dyaw)
        sl = self._slip
        enc = [w[i] / (1.0 - sl[i]) for i in range(4)]
        sigma = self.faults.noise.encoder
        if sigma > 0.0:
            e = self._rng.encoder.normal(1.0, sigma, 4).tolist()
            enc = [enc[i] * e[i] for i in range(4)]
        bias = self.faults.bias
        ex, ey, eyaw = MECANUM.twist((enc[0], enc[1], enc[2], enc[3]), bias.radius_scale)
        eyaw += bias.yaw_rate * elapsed
        o = self._odom
        mid_o = o[2] + 0.5 * eyaw
        cm, sm = math.cos(mid_o), math.sin(mid_o)
        o[0] += cm * ex - sm * ey
        o[1] += sm * ex + cm * ey
        o[2] += eyaw

    def _events(self) -> None:
        t = self.data.time
        plan = self.faults
        for i, ob in enumerate(plan.obstacles):
            # due, and set down only where it does not land on the robot (a box appearing
            # inside the base would throw it aside: no world does that); until then it waits
            if i not in self._events_done and t >= ob.at and self._clear_of_robot(ob.name,
                                                                                  ob.x, ob.y,
                                                                                  ob.yaw):
                self._events_done.add(i)
                self._place_obstacle(ob.name, ob.x, ob.y, ob.yaw)
        tf = plan.target
        if tf is not None and -1 not in self._events_done and t >= tf.at:
            self._events_done.add(-1)
            if tf.kind == "absent":
                self._teleport_out(self.world.target)
            else:
                self._swap_target(tf.swap_with)
        d = self.data
        for push in plan.pushes:
            body = self._book_body.get(push.book or self.world.target)
            if body is None:
                continue
            active = push.at <= t < push.at + push.duration
            d.xfrc_applied[body, :3] = push.force if active else (0.0, 0.0, 0.0)

    def _clear_of_robot(self, name: str, x: float | None, y: float | None,
                        yaw: float | None) -> bool:
        """Would obstacle ``name`` at that pose stay :data:`OBSTACLE_CLEARANCE` clear of the
        base's footprint (wheels included)?"""
        spec = next((o for o in self.world.obstacles if o.name == name), None)
        if spec is None:
            return True  # _place_obstacle names the mistake
        p = self.true_pose()
        robot = Footprint(p.x, p.y, p.yaw, *FOOTPRINT_HALF)
        box = Footprint(spec.x if x is None else x, spec.y if y is None else y,
                        spec.yaw if yaw is None else yaw, spec.half_x, spec.half_y)
        return not robot.inflated(OBSTACLE_CLEARANCE).overlaps(box)

    def _place_obstacle(self, name: str, x: float | None, y: float | None,
                        yaw: float | None) -> None:
        spec = next((o for o in self.world.obstacles if o.name == name), None)
        if spec is None or not spec.hidden:
            raise ValueError(f"no hidden obstacle {name!r} in world {self.world.name!r}")
        m = self.model
        mocap = m.body_mocapid[m.body(f"obstacle_{name}").id]
        a = spec.yaw if yaw is None else yaw
        self.data.mocap_pos[mocap] = (spec.x if x is None else x, spec.y if y is None else y, 0.0)
        self.data.mocap_quat[mocap] = (math.cos(a / 2), 0.0, 0.0, math.sin(a / 2))

    def _free_adr(self, book_id: str) -> tuple[int, int]:
        body = self._book_body[book_id]
        j = self.model.body_jntadr[body]
        return int(self.model.jnt_qposadr[j]), int(self.model.jnt_dofadr[j])

    def _teleport_out(self, book_id: str) -> None:
        if book_id not in self._book_body:
            return
        qa, va = self._free_adr(book_id)
        b = self.world.book(book_id)
        r = self.world.room
        k = sorted(self._book_body).index(book_id)
        self.data.qpos[qa:qa + 7] = (r.xmax + PARK_OFFSET, r.ymin + 0.3 * k, b.height / 2,
                                     1.0, 0.0, 0.0, 0.0)
        self._wake(va)

    def _swap_target(self, other: str | None) -> None:
        target = self.world.target
        if target not in self._book_body:
            return
        if other is None:
            here = next(p.shelf for p in book_placements(self.world) if p.book.id == target)
            choices = sorted(p.book.id for p in book_placements(self.world) if p.shelf != here)
            if not choices:
                return
            other = choices[int(self._rng.events.integers(len(choices)))]
        if other not in self._book_body:
            raise ValueError(f"no book {other!r} to swap the target with")
        qa, va = self._free_adr(target)
        qb, vb = self._free_adr(other)
        ta, tb = self.world.book(target), self.world.book(other)
        pa = self.data.qpos[qa:qa + 7].copy()
        pb = self.data.qpos[qb:qb + 7].copy()
        na = self.data.xmat[self._book_body[target]].reshape(3, 3)[:, 0]
        nb = self.data.xmat[self._book_body[other]].reshape(3, 3)[:, 0]
        # Each book stands on the board it moves to with its spine where the other's was.
        new_a, new_b = pb.copy(), pa.copy()
        new_a[2] += (ta.height - tb.height) / 2
        new_b[2] += (tb.height - ta.height) / 2
        new_a[:3] += (tb.depth - ta.depth) / 2 * nb
        new_b[:3] += (ta.depth - tb.depth) / 2 * na
        self.data.qpos[qa:qa + 7], self.data.qpos[qb:qb + 7] = new_a, new_b
        self._wake(va)
        self._wake(vb)

    def _wake(self, dofadr: int) -> None:
        """Wake a teleported (possibly sleeping) free body: MuJoCo wakes trees that move."""
        self.data.qvel[dofadr:dofadr + 6] = 0.0
        self.data.qvel[dofadr + 2] = 1e-4
