"""Composition root of a simulated mission run: wires ``sim`` to the ``planner``, nothing more.

``sim`` may not import the planner and the planner may not import ``sim``, so the one place
that holds both is here. Everything with logic lives in the parts: the robot, primitives,
abstraction, measurements and pictures in :mod:`sim.mission_backend` and :mod:`sim.run_media`;
execution, traces, conformance and the report in :mod:`planner`. This module only builds them
in order and puts their outputs into one run directory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.conformance import Conformance, check_conformance
from planner.executor import Executor, RunResult
from planner.registry import FunctionBackend, Registry
from planner.run_report import ReportInputs, write_run_report
from planner.trace import TraceHeader, write_atomic, write_trace
from sim.fault_file import SimFaults, sim_faults_to_json
from sim.injection import ForcedPattern
from sim.mission_backend import SimMission, StepMeasure
from sim.world import World
from spec.model import Mission

__all__ = ["SimJob", "SimRun", "prepare_sim_run", "run_in_sim", "sim_backend", "sim_run_main"]


@dataclass(frozen=True, slots=True)
class SimRun:
    result: RunResult
    conformance: Conformance
    delivered: bool
    measures: tuple[StepMeasure, ...]
    sim_seconds: float
    status: str                 # the run's status, "violation" when conformance failed
    report: Path | None

    @property
    def ok(self) -> bool:
        return self.result.ok and self.conformance.ok

    @property
    def max_restore(self) -> StepMeasure | None:
        fails = [m for m in self.measures if m.outcome == "fail"]
        return max(fails, key=lambda m: m.base_error_m) if fails else None


def sim_backend(sm: SimMission) -> FunctionBackend:
    """The planner's view of a :class:`SimMission`."""
    return FunctionBackend(Registry(dict(sm.primitives)), sm.abstract, sm.sim_time,
                           sm.step_notes)


def run_in_sim(mission: Mission, world: World, *, seed: int = 0,
               faults: SimFaults | None = None, pattern: ForcedPattern | None = None,
               executor: Executor | None = None, unverified: bool = False,
               step_limit: int | None = None, out: Path | None = None,
               check: dict[str, Any] | None = None, record_every: float | None = 0.4,
               progress: Callable[[str], None] | None = None,
               trace_out: Path | None = None) -> SimRun:
    """Execute ``mission`` once in MuJoCo; with ``out``, write the run directory there; with
    only ``trace_out``, write just the trace there (what a sim campaign keeps of every run)."""
    f = faults or SimFaults()
    ex = executor or Executor(mission, unverified=unverified, step_limit=step_limit)
    sm = SimMission(world, seed=seed, faults=f.plan, forced=f.forced, pattern=pattern,
                    record_every=record_every if out is not None else None,
                    keep_views=out is not None, progress=progress)
    try:
        result = ex.run(sim_backend(sm), seed=seed, record=True)
        truth = sm.truth()
        delivered = bool(truth["on_desk"])
        conf = check_conformance(ex.mission, result, delivered=delivered)
        status = result.status.value if conf.ok else "violation"
        report = None
        if out is None and trace_out is not None:
            trace_out.parent.mkdir(parents=True, exist_ok=True)
            write_trace(trace_out, _header(ex, result, sm, f, pattern), ex.mission, result)
        if out is not None:
            report = _write_run_dir(out, ex, result, sm, f, pattern, check, conf, status,
                                    truth)
        return SimRun(result, conf, delivered, tuple(sm.measures), sm.sim_time(), status,
                      report)
    finally:
        sm.close()


def _header(ex: Executor, result: RunResult, sm: SimMission, f: SimFaults,
            pattern: ForcedPattern | None) -> TraceHeader:
    plan = sim_faults_to_json(f)
    plan["world"] = sm.world.name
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
    marks, clock = [], 0.0
    for rec in result.records:
        start = float(rec.notes.get("sim_start", clock)) if rec.notes else clock
        label = rec.primitive + (f"({rec.param})" if rec.param else "")
        marks.append(StepMark(rec.index, rec.row, label, start, start + max(rec.sim_time, 0.0)))
        clock = start + max(rec.sim_time, 0.0)
    media = write_run_media(sm, out, marks=marks)
    summary = {"status": status, "executor_status": result.status.value,
               "conformance": {"ok": conf.ok, "summary": conf.summary()}, "truth": truth,
               "sim_seconds": sm.sim_time(), "world": sm.world.name,
               "measures": [m.to_json() for m in sm.measures],
               "forced": [{"run": k, "outcome": o, "at": t} for k, o, t in sm.injector.forced]}
    write_atomic(out / "run.json", json.dumps(summary, indent=2) + "\n")
    fails = [m for m in sm.measures if m.outcome == "fail"]
    notes = [
        f"world {sm.world.name} (target {sm.world.target} on {sm.world.target_shelf()}); "
        f"{sm.sim_time():.1f} s simulated",
        f"conformance: {conf.summary()}",
        f"at the end: book on the goal desk: {truth['on_desk']}; holding: {truth['holding']}; "
        f"robot at: {truth['at']}",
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


# ------------------------------------------------------------------ the command line's side


@dataclass(frozen=True, slots=True)
class SimJob:
    """``aprim run --backend sim``'s inputs, every one loaded and checked (nothing written)."""

    mission: Mission
    world: World
    faults: SimFaults
    pattern: ForcedPattern | None
    replay: str | None
    seed: int
    unverified: bool
    step_limit: int | None
    out: Path


def prepare_sim_run(mission: str | None, *, world: str | None, seed: int, faults: str | None,
                    replay: str | None, unverified: bool, step_limit: int | None,
                    out: Path) -> SimJob:
    """Load and check every input; raises :class:`spec.errors.SpecError` (located) on bad ones."""
    from planner.counterexample import load_counterexample
    from sim.fault_file import check_against_world, load_sim_faults
    from sim.world_loader import load_world, resolve_world_path
    from spec.bundled import resolve_mission_path
    from spec.errors import Location, SpecError
    from spec.loader import load_mission

    pattern = None
    if replay is not None:
        cex = load_counterexample(replay)
        m = load_mission(resolve_mission_path(mission or cex.source))
        cex = load_counterexample(replay, m)
        pattern = ForcedPattern(tuple(cex.outcomes), cex.loop_start)  # type: ignore[arg-type]
        step_limit = step_limit or cex.step_limit()
    else:
        m = load_mission(resolve_mission_path(mission or "book_fetch"))
    w = load_world(resolve_world_path(world or "office"))
    f = load_sim_faults(faults) if faults else SimFaults()
    check_against_world(f, w)
    if out.exists() and not out.is_dir():
        raise SpecError(Location("<arguments>"), "--out", f"{out} exists and is not a directory")
    return SimJob(m, w, f, pattern, replay, seed, unverified, step_limit, out)


def sim_run_main(job: SimJob, *, stream: Any, stdout: Any, quiet: bool = False,
                 as_json: bool = False) -> int:
    """Check, run in MuJoCo, write the run directory; print progress to ``stream`` (none when
    ``quiet``) and the result to ``stdout`` (as JSON with ``as_json``). Exit code: 0 GOAL (and
    conformant), 1 anything else (refused, GIVEUP, violation)."""
    import json

    from planner.verification import verify
    from proofs import check
    from proofs.report import report_json

    report = check(job.mission)  # also with --unverified: check.json shows what is refuted
    checked = verify(job.mission, report=report)
    verification = verify(job.mission, report=report, unverified=job.unverified)
    if not verification.allowed:
        stream.write(f"aprim run: refused: {verification.reason} (run with --unverified to "
                     f"run it anyway)\n")
        return 1
    ex = Executor(job.mission, verification=verification, step_limit=job.step_limit)

    def say(line: str) -> None:
        if quiet:
            return
        stream.write(line + "\n")
        stream.flush()

    say(f"{job.mission.name}: {checked.reason}"
        + ("" if verification.verified else " (running UNVERIFIED)")
        + f"; world {job.world.name}, seed {job.seed}"
        + (f", replaying {job.replay}" if job.replay else ""))
    run = run_in_sim(job.mission, job.world, seed=job.seed, faults=job.faults,
                     pattern=job.pattern, executor=ex, out=job.out,
                     check=report_json(report), progress=say)
    r = run.result
    if as_json:
        stdout.write(json.dumps({
            "status": run.status, "executor_status": r.status.value, "reason": r.reason,
            "steps": r.steps, "sim_seconds": run.sim_seconds, "delivered": run.delivered,
            "conformance": {"ok": run.conformance.ok, "summary": run.conformance.summary()},
            "seed": job.seed, "world": job.world.name, "verified": verification.verified,
            "replay": job.replay, "out": str(job.out),
            "report": None if run.report is None else str(run.report)}, indent=2) + "\n")
        return 0 if run.status == "goal" else 1
    stdout.write(f"{run.status}: {r.reason} ({r.steps} steps, {run.sim_seconds:.1f} s "
                 f"simulated); book on the desk: {run.delivered}; {run.conformance.summary()}\n")
    if run.report is not None:
        stdout.write(f"report: {run.report}\n")
    return 0 if run.status == "goal" else 1
