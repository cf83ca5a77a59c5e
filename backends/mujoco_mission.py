"""The book mission's primitives on the simulated robot, and the world abstracted for the monitor.

:class:`SimMission` builds one run: the :class:`~sim.mujoco_robot.MujocoRobot` in a world (with
its fault plan), the map the robot is given (:func:`~sim.known_map.known_map`) and its RGVG,
the target's catalogue entry (template image and spine size), and the primitives of the book
mission, all on the Robot interface (through :class:`~sim.run_recording.RecordingRobot`):

- ``MOVE_TO`` — one :class:`~primitives.navigation.move_to.MoveTo` shared by every MOVE_TO row
  (START, TARGET_POS, GOAL), so obstacles it saw are in the map of the next plan;
- ``SEARCH`` / ``APPROACH`` — one :class:`~primitives.perception.search.Search` and
  :class:`~primitives.perception.approach.Approach` per shelf, the shelf chosen from the call's
  knowledge exactly as MOVE_TO chooses ``TARGET_POS`` (``shelves_left``); APPROACH starts from
  that shelf's last SEARCH estimate;
- ``PICK_OUT`` / ``RELEASE`` — :class:`~primitives.manipulation.pick_out.PickOut` from the
  pose APPROACH left the hand in (:func:`~primitives.manipulation.pick_out.estimate_ahead`
  with APPROACH's standoff), :class:`~primitives.manipulation.release.Release` of what it holds.

Each is wrapped in :class:`~sim.injection.Injected` (forced outcomes from the fault plan) and
measured: the true base pose, arm and finger joints at its start and end, so every Fail's
restore error is on record (:class:`StepMeasure`). ``primitives`` is a plain dict: the
planner's ``Registry`` is made by the caller (``sim`` never imports the planner).

:meth:`SimMission.abstract` is the monitor's view: ``at``, ``holding`` and ``near`` from
:func:`~sim.ground_truth.ground_truth` (tolerances in :class:`~sim.ground_truth.Tolerances`:
``at`` within 15 cm and 0.35 rad of a place — for a shelf, anywhere along its frontage —
else ``elsewhere``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from primitives.base import ActionPrimitive, Call, PrimitiveResult
from primitives.manipulation.motion_player import BookEstimate
from primitives.manipulation.pick_out import PickOut, estimate_ahead
from primitives.manipulation.release import Release
from primitives.navigation.move_params import MoveReport, footprint_radius
from primitives.navigation.move_targets import MoveTargets
from primitives.navigation.move_to import MoveTo
from primitives.navigation.rgvg import build_rgvg
from primitives.perception.approach import Approach, ApproachConfig
from primitives.perception.search import Search, SearchConfig
from primitives.world_map import Shelf
from sim.faults import FaultPlan
from sim.ground_truth import Tolerances, ground_truth
from sim.injection import ForcedFailure, ForcedPattern, Injected, Injector
from sim.known_map import known_map, target_entry
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_JOINTS, HAND_JOINTS
from sim.run_recording import RecordingRobot
from sim.world import World

__all__ = ["RestoreTolerance", "SearchLook", "SimMission", "StepMeasure"]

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


class _Measured:
    """A primitive as the executor calls it: forced outcomes inside, measurements around."""

    def __init__(self, owner: SimMission, inner: ActionPrimitive) -> None:
        self._owner = owner
        self.inner = inner

    def run(self, call: Call) -> PrimitiveResult:
        o = self._owner
        before, t0, w0 = _Snapshot(o.robot), o.robot.time, time.perf_counter()
        label = f"{call.primitive}({call.param})" if call.param else call.primitive
        o.say(f"[{t0:7.1f} s] row {call.row:2d} {label} ...")
        result = self.inner.run(call)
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
    """One simulated run of the book mission (see the module docstring)."""

    def __init__(self, world: World, *, seed: int = 0, faults: FaultPlan | None = None,
                 forced: tuple[ForcedFailure, ...] = (), pattern: ForcedPattern | None = None,
                 record_every: float | None = 0.4, video_size: tuple[int, int] = (400, 300),
                 keep_views: bool = True, progress: Progress | None = None,
                 tolerances: Tolerances | None = None,
                 restore_tolerance: RestoreTolerance | None = None) -> None:
        self.world = world
        self.robot = MujocoRobot(world, seed=seed, faults=faults)
        self.io = RecordingRobot(self.robot, record_every, video_size)
        self.tolerances = tolerances or Tolerances()
        self.restore_tolerance = restore_tolerance or RestoreTolerance()
        self.progress = progress
        self.world_map = known_map(world)
        self.entry = target_entry(world)
        self.targets = MoveTargets.from_map(self.world_map)
        rgvg = build_rgvg(self.world_map, robot_radius=footprint_radius(self.robot.description))
        self.move = MoveTo(self.io, rgvg, self.targets)
        self.injector = Injector(lambda: self.robot.time, forced, pattern)
        self.measures: list[StepMeasure] = []
        self.move_reports: list[tuple[int, MoveReport]] = []
        self.looks: list[SearchLook] = []
        self._search_cfg = SearchConfig(keep_views=keep_views)
        self._approach_cfg = ApproachConfig()
        self._searches: dict[str, Search] = {}
        self._approaches: dict[str, Approach] = {}
        spine = (self.entry.thickness, self.entry.height)
        self._spine = spine
        self.pick = PickOut(self.io, self._book_ahead)
        self.release = Release(self.io, lambda: self.pick.held,
                               monitor=self.pick.grasp_monitor)
        stop = self._stop
        inj = self.injector
        self.primitives: dict[str, _Measured] = {
            "MOVE_TO": _Measured(self, Injected(lambda c: self.move, inj, stop=stop)),
            "SEARCH": _Measured(self, Injected(self._search_for, inj, {"located": False},
                                               stop=stop)),
            "APPROACH": _Measured(self, Injected(self._approach_for, inj, stop=stop)),
            "PICK_OUT": _Measured(self, Injected(lambda c: self.pick, inj, stop=stop)),
            "RELEASE": _Measured(self, Injected(lambda c: self.release, inj, stop=stop)),
        }

    # ------------------------------------------------------------ the backend's side
    def abstract(self) -> dict[str, Value]:
        """The mission's physical variables, from ground truth.

        ``at == shelf`` also covers the shelf's frontage: APPROACH slides the base along the
        shelf to put the shoulder on the spine's normal (up to half the shelf's width from
        the stand pose for a book at the end of a row), and its contract keeps ``at``.
        """
        gt = ground_truth(self.robot, self.tolerances)
        at = gt["at"]
        if at == "elsewhere" and self._in_front_of_a_shelf():
            at = "shelf"
        return {"at": at, "holding": gt["holding"], "near": gt["near"]}

    def _in_front_of_a_shelf(self) -> bool:
        tol = self.tolerances
        p = self.robot.true_pose()
        for s in self.world_map.shelves:
            st = s.stand
            c, sn = math.cos(st.yaw), math.sin(st.yaw)
            dx, dy = p.x - st.x, p.y - st.y
            ahead, left = c * dx + sn * dy, -sn * dx + c * dy
            half = s.region_half[1]
            if (abs(ahead) <= tol.at_position and abs(left) <= half
                    and abs(_wrap(p.yaw - st.yaw)) <= tol.at_yaw):
                return True
        return False

    def truth(self) -> dict[str, Value]:
        """Everything :func:`~sim.ground_truth.ground_truth` knows (``on_desk`` and more)."""
        return ground_truth(self.robot, self.tolerances)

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

    # ------------------------------------------------------------ primitives per shelf
    def shelf_for(self, call: Call) -> Shelf:
        return self.world_map.shelves[self.targets.shelf_index(call.knowledge)]

    def _search_for(self, call: Call) -> Search:
        shelf = self.shelf_for(call)
        s = self._searches.get(shelf.name)
        if s is None:
            s = self._searches[shelf.name] = Search(self.io, shelf, self.entry.image, self._spine,
                                                    self._search_cfg)
        return s

    def _approach_for(self, call: Call) -> Approach:
        shelf = self.shelf_for(call)
        a = self._approaches.get(shelf.name)
        if a is None:
            search = self._search_for(call)
            a = self._approaches[shelf.name] = Approach(
                self.io, shelf, self.entry.image, self._spine, lambda: search.estimate,
                self._approach_cfg)
        return a

    def _book_ahead(self) -> BookEstimate:
        """PICK_OUT's book: straight ahead of the hand at APPROACH's standoff."""
        return estimate_ahead(self.io.description, self.io.arm_state().positions,
                              self.entry.thickness, self.entry.height,
                              standoff=self._approach_cfg.standoff_m)

    def _stop(self) -> None:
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
            restored = (pos <= tol.position_m and yaw <= tol.yaw_deg and arm <= tol.joint_deg
                        and lift <= tol.lift_m and hand <= tol.finger_rad)
        return StepMeasure(index, call.row, call.primitive, call.param, result.outcome.value,
                           t0, self.robot.time - t0, wall, pos, yaw, arm, lift, hand, restored,
                           result.message)

    def after_run(self, m: StepMeasure, prim: ActionPrimitive) -> None:
        inner = prim.inner if isinstance(prim, Injected) else None
        if isinstance(inner, MoveTo) and inner.last_report is not None:
            self.move_reports.append((m.index, inner.last_report))
        if isinstance(inner, Search):
            self.looks.append(_best_look(m.index, inner))


def _best_look(step: int, s: Search) -> SearchLook:
    dets = s.detections
    if not dets or not s.views:
        return SearchLook(step, s.shelf.name, False, -1.0, None, None)
    k = max(range(len(dets)), key=lambda i: (dets[i].found, dets[i].score))
    d = dets[k]
    image = s.views[k] if k < len(s.views) else None
    return SearchLook(step, s.shelf.name, d.found, float(d.score), d.box, image)
