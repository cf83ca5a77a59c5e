"""The abstract backend's campaign: thousands of seeded abstract runs, a summary, shrunk failures.

``run_campaign(mission, runs, seed, ...)`` is what ``aprim campaign`` calls. It verifies the
mission once (refusing an unproved one unless ``unverified``), runs the seeds on the chosen
engine (:mod:`campaigns.runners`), merges the chunks, and shrinks the first failing run of every
failure signature to a minimal fault schedule with a command that replays it
(:func:`campaigns.summary.replay_command`); :func:`replay_schedule` is that command.
"""

from __future__ import annotations

import time
from typing import Any

from backends.abstract_backend import BackendFactory
from backends.abstract_run import AbstractRun, run_abstract
from campaigns.chunk_runs import CampaignSpec, FailedRun, make_executor, merge_chunks
from campaigns.fault_plans import (
    FaultPlan,
    Rates,
    Schedule,
    fault_plan_to_json,
    parse_schedule,
)
from campaigns.runners import Progress, chunk_ranges, run_chunks_checked
from campaigns.shrink import Shrunk, shrink_schedule
from campaigns.summary import CampaignResult, ShrunkFailure, replay_command
from planner.compiled import CompiledMission, table_edges
from planner.executor import Executor, default_step_limit
from planner.verification import Checker, Verification, verify
from proofs.verdict import CheckReport
from spec.model import Mission, Outcome

__all__ = ["replay_schedule", "run_campaign"]


def run_campaign(mission: Mission, runs: int, seed: int = 0, workers: int = 1,
                 backend: str | BackendFactory = "abstract", engine: str = "local", *,
                 fault_plan: FaultPlan | None = None, unverified: bool = False,
                 checker: Checker | None = None, report: CheckReport | None = None,
                 verification: Verification | None = None, step_limit: int | None = None,
                 progress: Progress | None = None, shrink: bool = True) -> CampaignResult:
    """Run ``runs`` abstract runs of ``mission`` and summarise them.

    ``fault_plan`` defaults to 30% Fail for every primitive. ``backend`` is ``"abstract"`` or
    a :class:`~backends.abstract_backend.BackendFactory` (e.g. with planted bugs).
    """
    if isinstance(backend, str):
        if backend != "abstract":
            raise ValueError(f"campaigns run on the abstract backend, not {backend!r}")
        backend = BackendFactory()
    plan = fault_plan if fault_plan is not None else Rates.failure(0.3)
    v = verification or verify(mission, checker=checker, unverified=unverified, report=report)
    compiled = CompiledMission(mission)
    limit = step_limit if step_limit is not None else default_step_limit(compiled)
    common = dict(mission=mission.name, mission_file=mission.source, seed=seed,
                  workers=workers, engine=engine, fault_plan=fault_plan_to_json(plan),
                  verified=v.verified, verification=v.reason, step_limit=limit)
    all_edges = table_edges(mission)
    t0 = time.perf_counter()
    if not v.allowed:
        return CampaignResult(runs=0, refused=True, statuses=(), total_steps=0,
                              edges=tuple((e, 0) for e in all_edges), longest=(0, -1, 0),
                              failures=(), seconds=0.0, exit_code_refused=v.exit_code,
                              **common)  # type: ignore[arg-type]
    spec = CampaignSpec(mission, plan, seed, limit, v, backend)
    done = run_chunks_checked(spec, chunk_ranges(runs, workers), workers=workers,
                              engine=engine, progress=progress)
    merged = merge_chunks(done.chunks)
    lost = sum(b - a for a, b in done.lost)
    seconds = time.perf_counter() - t0
    edge_counts = dict.fromkeys(all_edges, 0)
    edge_counts.update(merged.edges)
    failures: list[ShrunkFailure] = []
    ex = make_executor(spec) if merged.failures else None
    for f in merged.failures:  # after a Ctrl-C: report, do not shrink
        failures.append(_shrunk(spec, ex, f, merged.signatures[f.signature],
                                shrink and not done.interrupted))
    return CampaignResult(runs=merged.runs, refused=False,
                          statuses=tuple(sorted(merged.statuses.items())),
                          edges=tuple(sorted(edge_counts.items())),
                          total_steps=merged.total_steps, longest=merged.longest,
                          failures=tuple(failures), seconds=seconds, requested=runs,
                          lost=0 if done.interrupted else lost, partial=done.interrupted,
                          rerun=done.rerun,
                          **common)  # type: ignore[arg-type]


def _shrunk(spec: CampaignSpec, ex: Executor | None, f: FailedRun, count: int,
            shrink: bool) -> ShrunkFailure:
    assert ex is not None

    def runner(schedule: Schedule) -> tuple[Any, tuple[Outcome, ...]]:
        run = run_abstract(ex.compiled, seed=f.seed, fault_plan=schedule, backend=spec.backend,
                           executor=ex)
        return run.result, run.choices

    original, _ = runner(Schedule(f.choices))
    if shrink:
        s: Shrunk = shrink_schedule(f.choices, original, runner)
        schedule, steps = s.schedule, s.steps
    else:
        schedule, steps = f.choices, original.steps
    status, check, row = f.signature
    return ShrunkFailure(status, check, row, count, f.index, f.reason, schedule, steps,
                         f.steps, f.seed,
                         replay_command(spec.mission, schedule, f.seed,
                                        not spec.verification.verified,
                                        None if spec.step_limit == default_step_limit(
                                            ex.compiled) else spec.step_limit))


def replay_schedule(mission: Mission, schedule: str | Schedule, seed: int, *,
                    unverified: bool = False, checker: Checker | None = None,
                    step_limit: int | None = None, trace_path: str | None = None,
                    backend: BackendFactory | None = None) -> AbstractRun:
    """``aprim campaign MISSION --replay-schedule "ok,fail" --seed S``: the one run a shrunk
    failure printed, optionally with its trace (then ``aprim replay TRACE`` works too).

    A bad schedule text is a :class:`spec.errors.SpecError` located in the argument.
    """
    plan = parse_schedule(schedule) if isinstance(schedule, str) else schedule
    return run_abstract(mission, seed=seed, fault_plan=plan, unverified=unverified,
                        checker=checker, step_limit=step_limit, trace_path=trace_path,
                        backend=backend)
