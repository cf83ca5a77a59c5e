"""``aprim run --backend sim``'s command-line side: read and check the inputs, print the result.

The run itself is :func:`backends.mujoco_run.run_in_sim` (re-exported here for callers of the
old name); this module only parses arguments into a :class:`SimJob` (every input loaded and
checked, the binding included, nothing written) and formats what the run returns.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from backends.bound import BoundMission
from backends.mujoco_run import SimRun, run_in_sim, sim_backend
from sim.fault_file import SimFaults
from sim.injection import ForcedPattern
from sim.world import World
from spec.model import Mission

if TYPE_CHECKING:
    from aprim.output_dir import OutputTarget

__all__ = ["SimJob", "SimRun", "prepare_sim_run", "run_in_sim", "sim_backend", "sim_run_main"]


# ------------------------------------------------------------------ the command line's side


@dataclass(frozen=True, slots=True)
class SimJob:
    """``aprim run --backend sim``'s inputs, every one loaded and checked (nothing written)."""

    mission: Mission
    world: World
    bound: BoundMission
    faults: SimFaults
    pattern: ForcedPattern | None
    replay: str | None
    seed: int
    unverified: bool
    step_limit: int | None
    out: Path
    target: OutputTarget | None = None   # the claimed --out (see aprim.output_dir)


def prepare_sim_run(mission: str | None, *, world: str | None, seed: int, faults: str | None,
                    replay: str | None, unverified: bool, step_limit: int | None,
                    out: Path, binding: str | None = None, force: bool = False) -> SimJob:
    """Load and check every input; raises :class:`spec.errors.SpecError` (located) on bad ones."""
    from aprim.output_dir import claim_output_dir
    from backends.binding import load_binding
    from backends.bound import bind, find_binding
    from planner.counterexample import load_counterexample
    from sim.fault_file import check_against_world, load_sim_faults
    from sim.world_loader import load_world, resolve_world_path
    from spec.bundled import resolve_mission_path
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
    b = load_binding(find_binding(m, binding))
    w = load_world(resolve_world_path(world or b.world_arg() or "office"))
    bound = bind(m, w, b)
    f = load_sim_faults(faults) if faults else SimFaults()
    check_against_world(f, w)
    target = claim_output_dir(out, force=force)  # never a user's directory; nothing written
    return SimJob(m, w, bound, f, pattern, replay, seed, unverified, step_limit, out, target)


def sim_run_main(job: SimJob, *, stream: Any, stdout: Any, quiet: bool = False,
                 as_json: bool = False) -> int:
    """Check, run in MuJoCo, write the run directory; print progress to ``stream`` (none when
    ``quiet``) and the result to ``stdout`` (as JSON with ``as_json``). Exit code: 0 GOAL (and
    conformant), 1 anything else (refused, GIVEUP, violation)."""
    import json

    from aprim.output_dir import claim_output_dir, staged_output
    from planner.executor import Executor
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
    target = job.target or claim_output_dir(job.out)
    with staged_output(target) as tmp:   # an interrupted run leaves no half-written directory
        run = run_in_sim(job.mission, job.world, binding=job.bound, seed=job.seed,
                         faults=job.faults, pattern=job.pattern, executor=ex, out=tmp,
                         check=report_json(report), progress=say)
    if run.report is not None:
        run = replace(run, report=job.out / run.report.relative_to(tmp))
    r = run.result
    if as_json:
        stdout.write(json.dumps({
            "status": run.status, "executor_status": r.status.value, "reason": r.reason,
            "steps": r.steps, "sim_seconds": run.sim_seconds, "delivered": run.delivered,
            "self_contacts": run.self_contacts,
            "conformance": {"ok": run.conformance.ok, "summary": run.conformance.summary()},
            "seed": job.seed, "world": job.world.name, "verified": verification.verified,
            "replay": job.replay, "out": str(job.out),
            "report": None if run.report is None else str(run.report)}, indent=2) + "\n")
        return 0 if run.status == "goal" else 1
    text = job.bound.done_text
    done = f"done in the world ({text}): {run.delivered}; " if text else ""
    stdout.write(f"{run.status}: {r.reason} ({r.steps} steps, {run.sim_seconds:.1f} s "
                 f"simulated); {done}{run.conformance.summary()}\n")
    stdout.write(f"self-collisions (MuJoCo arm–robot contacts): {run.self_contacts} "
                 "physics steps\n")
    if run.report is not None:
        stdout.write(f"report: {run.report}\n")
    return 0 if run.status == "goal" else 1
