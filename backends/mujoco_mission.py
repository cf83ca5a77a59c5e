"""A bound mission on the simulated robot: the binding's primitives, and the world abstracted
through the binding's predicates for the monitor.

:class:`SimMission` builds one run: the :class:`~sim.mujoco_robot.MujocoRobot` in a world (with
its fault plan), the map the robot is given (:func:`~sim.known_map.known_map`) and its RGVG,
and one implementation per primitive (and param) from a :class:`~backends.binding.Binding`:
a built-in of :mod:`backends.builtin_primitives` or a user's plug-in class
(:mod:`backends.plugins`), every one on the Robot interface (through
:class:`~sim.run_recording.RecordingRobot`). Nothing here knows a mission: which primitive
is which, and which variable is read how, is the binding's.

Each is wrapped in :class:`~sim.injection.Injected` (forced outcomes from the fault plan) and
measured: the true base pose, arm and finger joints at its start and end, so every Fail's
restore error is on record (:class:`StepMeasure`). After every Give up, forced or the
primitive's own, and after a primitive that raised, the backend stops all motion
(:meth:`SimMission.stop_motion`): a user's plug-in may not stop the base itself.
``primitives`` is a plain dict: the planner's ``Registry`` is made by the caller.

:meth:`SimMission.abstract` is the monitor's view: every physical variable through its
binding predicate (:mod:`backends.world_predicates`), from ground truth; :meth:`SimMission.done`
is the binding's ``done`` evidence.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from backends.bound import BoundMission
from backends.builtin_primitives import BUILTINS, Kit
from backends.plugins import Resolved
from primitives.base import ActionPrimitive, Call, PrimitiveResult
from primitives.navigation.move_params import MoveReport
from primitives.navigation.move_to import MoveTo
from primitives.perception.search import Search
from sim.dynamics import Peaks
from sim.faults import WorldFaults
from sim.ground_truth import ground_truth, hand_grips_a_book
from sim.injection import ForcedFailure, ForcedPattern, Injected, Injector
from sim.known_map import known_map
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_JOINTS, HAND_JOINTS
from sim.run_recording import RecordingRobot
from sim.world import World
from spec.model import Outcome

__all__ = ["PLAYBACK", "RECORD_EVERY", "VIDEO_SIZE", "RestoreTolerance", "SearchLook",
           "SimMission", "StepMeasure"]

#: The recording: one frame of each view every RECORD_EVERY simulated seconds, played back
#: PLAYBACK times faster than simulated time, at the base camera's size (its renderer shared).
#: Every 0.4 s at 400×300 it was a third of a short mission's CPU (issue 13's mission bench).
RECORD_EVERY = 0.8
PLAYBACK = 4.0
VIDEO_SIZE = (320, 240)

Value = bool | int | str
Progress = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class RestoreTolerance:
    """How close a Fail must bring the robot back to its start (issue 8): base position and
    heading, every revolute arm joint, the lift (prismatic, metres) and the fingers."""

    position_m: float = 0.05
    yaw_deg: float = 3.0
    joint_deg: float = 1.0
    lift_m: float = 0.01
    finger_rad: float = 0.05


@dataclass(frozen=True, slots=True)
class StepMeasure:
    """One primitive run as the simulator saw it: true-state errors between its start and its
    end (for a Fail these are the restore errors), times, and what was forced."""

    index: int
    row: int
    primitive: str
    param: str | None
    outcome: str
    sim_start: float
    sim_seconds: float
    wall_seconds: float
    base_error_m: float
    yaw_error_deg: float
    arm_error_deg: float
    lift_error_m: float
    finger_error_rad: float
    restored: bool | None      # a Fail within RestoreTolerance (None: not a Fail)
    message: str
    #: physics steps in this run with an arm–robot contact (MuJoCo's, ``sim.self_contact``)
    self_contacts: int = 0
    #: the run's fastest lift (m/s) and largest base accelerations (m/s²; with a payload at
    #: the wrist), from MuJoCo's true velocities (``sim.dynamics``)
    peak_lift_speed: float = 0.0
    peak_base_accel: float = 0.0
    peak_base_accel_loaded: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True, slots=True)
class SearchLook:
    """One SEARCH run's best frame: the rectified view (BGR) and its detection box."""

    step: int
    shelf: str
    found: bool
    score: float
    box: tuple[int, int, int, int] | None
    image: Any


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class _Snapshot:
    """The true state errors are measured on."""

    def __init__(self, robot: MujocoRobot) -> None:
        m, d = robot.model, robot.data
        self.pose = robot.true_pose()
        self.arm = [float(d.qpos[m.joint(j).qposadr[0]]) for j in ARM_JOINTS]
        self.hand = [float(d.qpos[m.joint(j).qposadr[0]]) for j in HAND_JOINTS]
        self.holds_book = hand_grips_a_book(robot)
        self.self_contacts = robot.self_contacts.steps


class _Measured:
    """A primitive as the executor calls it: forced outcomes inside, measurements around."""

    def __init__(self, owner: SimMission, inner: ActionPrimitive,
                 knowledge: tuple[str, ...] | None = None) -> None:
        self._owner = owner
        self.inner = inner
        self._knowledge = knowledge

    def run(self, call: Call) -> PrimitiveResult:
        o = self._owner
        if self._knowledge is not None:  # the binding says what this primitive is handed
            call = Call(call.row, call.primitive, call.param,
                        {k: v for k, v in call.knowledge.items() if k in self._knowledge})
        before, t0, w0 = _Snapshot(o.robot), o.robot.time, time.perf_counter()
        o.robot.dynamics.restart()
        label = f"{call.primitive}({call.param})" if call.param else call.primitive
        o.say(f"[{t0:7.1f} s] row {call.row:2d} {label} ...")
        try:
            result = self.inner.run(call)
        except BaseException:
            o.stop_motion()  # a broken primitive: all motion stops, the error goes on
            raise
        if result.outcome is Outcome.GIVEUP:
            o.stop_motion()  # whatever primitive ran (a plug-in may not stop the base)
        after = _Snapshot(o.robot)
        m = o.measure(len(o.measures), call, result, before, after, t0, time.perf_counter() - w0)
        o.measures.append(m)
        extra = "" if m.restored is None else (
            f"; restored to {m.base_error_m * 100:.1f} cm, {m.yaw_error_deg:.2f} deg, "
            f"arm {m.arm_error_deg:.2f} deg")
        o.say(f"[{o.robot.time:7.1f} s] row {call.row:2d} {label} -> {result.outcome.value} "
              f"({m.sim_seconds:.1f} s sim, {m.wall_seconds:.1f} s wall): {result.message}{extra}")
        o.after_run(m, self.inner)
        return result


class SimMission:
    """One simulated run of a bound mission (see the module docstring)."""

    def __init__(self, world: World, bound: BoundMission, *, seed: int = 0,
                 faults: WorldFaults | None = None,
                 forced: tuple[ForcedFailure, ...] = (), pattern: ForcedPattern | None = None,
                 record_every: float | None = RECORD_EVERY,
                 video_size: tuple[int, int] = VIDEO_SIZE,
                 keep_views: bool = True, progress: Progress | None = None,
                 restore_tolerance: RestoreTolerance | None = None) -> None:
        self.world = world
        self.bound = bound
        self.robot = MujocoRobot(world, seed=seed, faults=faults)
        self.io = RecordingRobot(self.robot, record_every, video_size)
        self.restore_tolerance = restore_tolerance or RestoreTolerance()
        self.progress = progress
        gap = self.robot.faults.appearance  # the map and the catalogue photos are off too
        self.world_map = known_map(world, gap, seed)
        self.kit = Kit(self.io, self.world_map, world, keep_views,
                       tuple((p, b, s) for p, b, s, _ in bound.binding.objects), gap, seed)
        self.move = self.kit.move
        self.injector = Injector(lambda: self.robot.time, forced, pattern)
        self.measures: list[StepMeasure] = []
        self.move_reports: list[tuple[int, MoveReport]] = []
        self.looks: list[SearchLook] = []
        #: primitive runs that were a SEARCH at the shelf holding the target (ground truth)
        self.target_searches: list[int] = []
        self.primitives: dict[str, _Measured] = {}
        for name, by_param in bound.implementations().items():
            makers = {param: self._maker(r) for param, r in by_param.items()}
            fail_knowledge: dict[str, Value] = {}
            for r in by_param.values():
                if r.builtin is not None:
                    fail_knowledge.update(BUILTINS[r.builtin].fail_knowledge)
            self.primitives[name] = _Measured(self, Injected(
                _chooser(name, makers), self.injector, fail_knowledge),
                bound.binding.knowledge_for(name))

    def _maker(self, r: Resolved) -> Callable[[Call], ActionPrimitive]:
        if r.builtin is not None:
            return BUILTINS[r.builtin].make(self.kit)
        cls = r.plugin
        assert cls is not None
        made: list[ActionPrimitive] = []

        def one(call: Call) -> ActionPrimitive:
            if not made:  # one instance per run, built on first use: (robot, world map)
                made.append(cls(self.io, self.world_map))  # type: ignore[call-arg]
            return made[0]
        return one

    # ------------------------------------------------------------ the backend's side
    def abstract(self) -> dict[str, Value]:
        """The mission's physical variables, each read by its binding predicate."""
        return {name: read(self.robot) for name, read in self.bound.readers}

    def done(self) -> bool | None:
        """The binding's ``done`` evidence (None when the binding gives none)."""
        if not self.bound.done:
            return None
        return all(bool(read(self.robot)) for read in self.bound.done)

    def sim_time(self) -> float:
        return float(self.robot.time)

    def step_notes(self) -> dict[str, Any]:
        """What the simulator measured about the last primitive run (for the trace)."""
        return self.measures[-1].to_json() if self.measures else {}

    def say(self, line: str) -> None:
        if self.progress is not None:
            self.progress(line)

    def close(self) -> None:
        self.io.close()
        self.robot.close()

    def stop_motion(self) -> None:
        """All motion stops (the seed's Give up): the base's velocity command is zeroed. The
        arm and the fingers are position-controlled, so they already hold where they are."""
        self.robot.set_base_twist(0.0, 0.0, 0.0)

    # ------------------------------------------------------------ measuring
    def measure(self, index: int, call: Call, result: PrimitiveResult, a: _Snapshot,
                b: _Snapshot, t0: float, wall: float) -> StepMeasure:
        tol = self.restore_tolerance
        pos = math.hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y)
        yaw = abs(math.degrees(_wrap(b.pose.yaw - a.pose.yaw)))
        arm = max(abs(math.degrees(q1 - q0)) for q0, q1 in zip(a.arm[1:], b.arm[1:]))
        lift = abs(b.arm[0] - a.arm[0])
        hand = max(abs(q1 - q0) for q0, q1 in zip(a.hand, b.hand))
        restored = None
        if result.outcome.value == "fail":
            # A book in the hand before and after: the fingers' angles are where the grip on
            # it left them (a restore that took the book again closes afresh); the contract's
            # part, the book held, is the monitor's `holding` check. An empty hand must be
            # back within the finger tolerance.
            fingers_ok = hand <= tol.finger_rad or (a.holds_book and b.holds_book)
            restored = (pos <= tol.position_m and yaw <= tol.yaw_deg and arm <= tol.joint_deg
                        and lift <= tol.lift_m and fingers_ok)
        return StepMeasure(index, call.row, call.primitive, call.param, result.outcome.value,
                           t0, self.robot.time - t0, wall, pos, yaw, arm, lift, hand, restored,
                           result.message, b.self_contacts - a.self_contacts,
                           *_peaks(self.robot.dynamics.window))

    def after_run(self, m: StepMeasure, prim: ActionPrimitive) -> None:
        inner = prim.inner if isinstance(prim, Injected) else None
        if isinstance(inner, MoveTo) and inner.last_report is not None:
            self.move_reports.append((m.index, inner.last_report))
        if isinstance(inner, Search):
            self.looks.append(_best_look(m.index, inner))
            gt = ground_truth(self.robot)
            if gt["at_shelf"] and gt["at_shelf"] == gt["target_on_shelf"]:
                self.target_searches.append(m.index)


def _peaks(p: Peaks) -> tuple[float, float, float]:
    return (round(p.lift_speed, 4), round(p.base_accel, 4), round(p.base_accel_loaded, 4))


def _best_look(step: int, s: Search) -> SearchLook:
    dets = s.detections
    if not dets or not s.views:
        return SearchLook(step, s.shelf.name, False, -1.0, None, None)
    k = max(range(len(dets)), key=lambda i: (dets[i].found, dets[i].score))
    d = dets[k]
    image = s.views[k] if k < len(s.views) else None
    return SearchLook(step, s.shelf.name, d.found, float(d.score), d.box, image)


def _chooser(name: str, makers: dict[str | None, Callable[[Call], ActionPrimitive]]
             ) -> Callable[[Call], ActionPrimitive]:
    def choose(call: Call) -> ActionPrimitive:
        make = makers.get(call.param) or makers.get(None)
        if make is None:  # check_binding makes this unreachable for a checked binding
            raise ValueError(f"no implementation of {name}({call.param}) in the binding")
        return make(call)
    return choose
