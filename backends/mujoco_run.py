"""The MuJoCo backend's run path: one bound mission, executed once, with its run directory.

:func:`run_in_sim` builds a :class:`~backends.mujoco_mission.SimMission` from a
:class:`~backends.bound.BoundMission` (found beside the mission file when not given), runs the
planner's executor on it, checks the run against the model (:mod:`planner.conformance`,
with the binding's ``done`` evidence) and, with ``out``, writes the trace, ``check.json``,
``run.json``, the pictures (:mod:`sim.run_media`) and ``report.html``
(:mod:`reports.run_report`). Nothing in it knows a mission.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from backends.binding import Binding
from backends.bound import BoundMission, bind
from backends.mujoco_mission import PLAYBACK, RECORD_EVERY, SimMission, StepMeasure
from planner.conformance import Conformance, check_conformance
from planner.executor import Executor, RunResult
from planner.registry import FunctionBackend, Registry
from planner.trace import TraceHeader, write_atomic, write_trace
from reports.run_report import ReportInputs, write_run_report
from sim.fault_file import SimFaults, sim_faults_to_json
from sim.ground_truth import dropped_books
from sim.injection import ForcedPattern
from sim.world import World
from spec.model import Mission

__all__ = ["SimRun", "run_in_sim", "sim_backend"]

BindingArg = BoundMission | Binding | str | Path | None


@dataclass(frozen=True, slots=True)
class SimRun:
    result: RunResult
    conformance: Conformance
    delivered: bool
    measures: tuple[StepMeasure, ...]
    sim_seconds: float
    status: str                 # the run's status, "violation" when conformance failed
    report: Path | None
    #: forced outcomes that happened: (primitive run, "fail"/"giveup", simulated time)
    forced: tuple[tuple[int, str, float], ...] = ()
    dropped: tuple[str, ...] = ()   # books on no support at the end (sim.ground_truth)
    target_searches: tuple[int, ...] = ()   # SEARCH runs at the shelf holding the target

    @property
    def ok(self) -> bool:
        return self.result.ok and self.conformance.ok

    @property
    def self_contacts(self) -> int:
        """Physics steps with an arm–robot contact over the whole run (``sim.self_contact``)."""
        return sum(m.self_contacts for m in self.measures)

    @property
    def max_restore(self) -> StepMeasure | None:
        fails = [m for m in self.measures if m.outcome == "fail"]
        return max(fails, key=lambda m: m.base_error_m) if fails else None


def sim_backend(sm: SimMission) -> FunctionBackend:
    """The planner's view of a :class:`SimMission`."""
    return FunctionBackend(Registry(dict(sm.primitives)), sm.abstract, sm.sim_time,
                           sm.step_notes)


def run_in_sim(mission: Mission, world: World, *, binding: BindingArg = None, seed: int = 0,
               faults: SimFaults | None = None, pattern: ForcedPattern | None = None,
               executor: Executor | None = None, unverified: bool = False,
               step_limit: int | None = None, out: Path | None = None,
               check: dict[str, Any] | None = None, record_every: float | None = RECORD_EVERY,
               progress: Callable[[str], None] | None = None,
               trace_out: Path | None = None) -> SimRun:
    """Execute ``mission`` once in MuJoCo through its binding (``binding``, else the file
    beside the mission); with ``out``, write the run directory there; with only
    ``trace_out``, write just the trace there (what a sim campaign keeps of a run). Raises
    :class:`spec.errors.SpecError` (located) when the binding cannot serve the mission."""
    f = faults or SimFaults()
    bound = binding if isinstance(binding, BoundMission) else bind(mission, world, binding)
    ex = executor or Executor(mission, unverified=unverified, step_limit=step_limit)
    sm = SimMission(world, bound, seed=seed, faults=f.plan, forced=f.forced, pattern=pattern,
                    record_every=record_every if out is not None else None,
                    keep_views=out is not None, progress=progress)
    try:
        result = ex.run(sim_backend(sm), seed=seed, record=True)
        done = sm.done()
        truth: dict[str, Any] = {**sm.abstract(), "done": done}
        delivered = bool(done) if done is not None else result.status.value == "goal"
        conf = check_conformance(ex.mission, result, delivered=done,
                                 done_text=bound.done_text)
        status = result.status.value if conf.ok else "violation"
        report = None
        if out is None and trace_out is not None:
            trace_out.parent.mkdir(parents=True, exist_ok=True)
            write_trace(trace_out, _header(ex, result, sm, f, pattern), ex.mission, result)
        if out is not None:
            report = _write_run_dir(out, ex, result, sm, f, pattern, check, conf, status,
                                    truth)
        return SimRun(result, conf, delivered, tuple(sm.measures), sm.sim_time(), status,
                      report, tuple(sm.injector.forced), dropped_books(sm.robot),
                      tuple(sm.target_searches))
    finally:
        sm.close()


def _header(ex: Executor, result: RunResult, sm: SimMission, f: SimFaults,
            pattern: ForcedPattern | None) -> TraceHeader:
    plan = sim_faults_to_json(f)
    plan["world"] = sm.world.name
    plan["world_file"] = str(sm.world.source)  # for aprim replay (aprim.sim_replay)
    if pattern is not None:
        plan["pattern"] = {"outcomes": list(pattern.outcomes), "loop_start": pattern.loop_start}
    return TraceHeader.for_run(ex.mission, result, fault_plan=plan, backend="sim",
                               unverified=not ex.verification.verified,
                               verification=ex.verification.reason, step_limit=ex.step_limit)


def _write_run_dir(out: Path, ex: Executor, result: RunResult, sm: SimMission, f: SimFaults,
                   pattern: ForcedPattern | None, check: dict[str, Any] | None,
                   conf: Conformance, status: str, truth: dict[str, Any]) -> Path:
    import json

    from sim.run_media import StepMark, write_run_media

    out.mkdir(parents=True, exist_ok=True)
    write_trace(out / "trace.jsonl", _header(ex, result, sm, f, pattern), ex.mission, result)
    if check is not None:
        write_atomic(out / "check.json", json.dumps(check, indent=2) + "\n")
    marks, clock = [], 0.0  # the video's banner names the trace's steps
    for rec in result.records:
        start = float(rec.notes.get("sim_start", clock)) if rec.notes else clock
        label = rec.primitive + (f"({rec.param})" if rec.param else "")
        marks.append(StepMark(rec.index, rec.row, label, start, start + max(rec.sim_time, 0.0)))
        clock = start + max(rec.sim_time, 0.0)
    every = sm.io.every or RECORD_EVERY
    media = write_run_media(sm, out, marks=marks, fps=PLAYBACK / every)
    summary = {"status": status, "executor_status": result.status.value,
               "conformance": {"ok": conf.ok, "summary": conf.summary()}, "truth": truth,  # the binding's reading of the world at the end
               "sim_seconds": sm.sim_time(), "world": sm.world.name,
               "self_contacts": sm.robot.self_contacts.steps,
               "dynamics": {"peak_lift_speed": sm.robot.dynamics.run.lift_speed,
                            "peak_base_accel": sm.robot.dynamics.run.base_accel,
                            "peak_base_accel_loaded": sm.robot.dynamics.run.base_accel_loaded},
               "measures": [m.to_json() for m in sm.measures],
               "forced": [{"run": k, "outcome": o, "at": t} for k, o, t in sm.injector.forced]}
    write_atomic(out / "run.json", json.dumps(summary, indent=2) + "\n")
    fails = [m for m in sm.measures if m.outcome == "fail"]
    final = ", ".join(f"{k} = {v}" for k, v in sm.abstract().items())
    peaks = sm.robot.dynamics.run
    done = sm.done()
    notes = [
        f"world {sm.world.name} (binding {sm.bound.binding.source.name}); "
        f"{sm.sim_time():.1f} s simulated",
        f"conformance: {conf.summary()}",
        f"self-collisions (MuJoCo arm–robot contacts): {sm.robot.self_contacts.summary()}",
        f"dynamics (MuJoCo's true velocities): peak lift {peaks.lift_speed:.3f} m/s, base "
        f"acceleration {peaks.base_accel:.2f} m/s² ({peaks.base_accel_loaded:.2f} with a "
        "payload at the wrist)",
        f"at the end (the binding's predicates): {final}"
        + ("" if done is None else f"; done ({sm.bound.done_text}): {done}"),
    ]
    if status != result.status.value:
        notes.insert(0, f"VIOLATION: the executor ended {result.status.value}, but {conf.summary()}")
    if fails:
        worst = max(fails, key=lambda m: (m.base_error_m, m.arm_error_deg))
        notes.append(f"{len(fails)} Fail(s), every one restored within 5 cm / 3° / 1° per "
                     f"joint: {all(m.restored for m in fails)}; worst: {worst.primitive} "
                     f"{worst.base_error_m * 100:.1f} cm, {worst.yaw_error_deg:.2f}°, arm "
                     f"{worst.arm_error_deg:.2f}°")
    forced = sm.injector.forced
    if forced:
        notes.append("forced: " + ", ".join(f"run {k} {o} at {t:.1f} s" for k, o, t in forced))
    first_plan = None if result.plan is None else tuple(result.plan.rows)
    return write_run_report(out, ReportInputs(check=check, pictures=media.pictures,
                                              frames=media.frames, video=media.video,
                                              notes=tuple(notes), status=status,
                                              timing=media.timing, mission=ex.mission,
                                              plan=first_plan))
