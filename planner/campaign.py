"""Fault-injection campaigns: thousands of abstract runs, a summary, shrunk failures.

``run_campaign(mission, runs, seed, ...)`` is what ``aprim campaign`` calls. It verifies the
mission once (refusing an unproved one unless ``unverified``), runs the seeds on the chosen
engine, merges the chunks, and shrinks the first failing run of every failure signature to a
minimal fault schedule with a command that replays it::

    aprim campaign spec/missions/book_fetch.yaml --replay-schedule "ok,fail" --seed 1234

(with ``--replay-schedule``, ``--seed`` is the seed of the one run to replay).
"""

from __future__ import annotations

import json
import math
import shlex
import time
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape, quoteattr

from planner.abstract_backend import BackendFactory
from planner.abstract_run import AbstractRun, run_abstract
from planner.campaign_runs import CampaignSpec, FailedRun, make_executor, merge_chunks
from planner.compiled import CompiledMission, Edge, table_edges
from planner.engines import Progress, chunk_ranges, run_chunks_checked
from planner.executor import Executor, RunStatus, default_step_limit
from planner.fault_plans import (
    FaultPlan,
    Rates,
    Schedule,
    fault_plan_to_json,
    parse_schedule,
    render_schedule,
)
from planner.shrink import Shrunk, shrink_schedule
from planner.verification import Checker, Verification, verify
from proofs.verdict import CheckReport
from spec.model import Mission, Outcome

__all__ = [
    "CampaignResult",
    "ShrunkFailure",
    "replay_command",
    "replay_schedule",
    "run_campaign",
    "wilson",
]


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval (95% by default) for a binomial proportion."""
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def replay_command(mission: Mission, schedule: tuple[Outcome, ...], seed: int,
                   unverified: bool, step_limit: int | None = None) -> str:
    """The command that re-runs one campaign run. An empty schedule (the run ended before
    any outcome was chosen) is written ``ok``: no choice is ever read from it."""
    parts = ["aprim", "campaign", mission.source, "--replay-schedule",
             render_schedule(schedule) or "ok", "--seed", str(seed)]
    if step_limit is not None:
        parts += ["--step-limit", str(step_limit)]
    if unverified:
        parts.append("--unverified")
    return " ".join(shlex.quote(p) for p in parts)


@dataclass(frozen=True, slots=True)
class ShrunkFailure:
    status: str
    check: str
    row: int
    count: int               # runs of the campaign that failed this way
    first_run: int
    reason: str
    schedule: tuple[Outcome, ...]
    steps: int
    original_steps: int
    seed: int
    command: str

    def to_json(self) -> dict[str, Any]:
        return {"status": self.status, "check": self.check, "row": self.row,
                "count": self.count, "first_run": self.first_run, "reason": self.reason,
                "schedule": render_schedule(self.schedule), "steps": self.steps,
                "original_steps": self.original_steps, "seed": self.seed,
                "command": self.command}


@dataclass(frozen=True, slots=True)
class CampaignResult:
    mission: str
    mission_file: str
    runs: int
    seed: int
    workers: int
    engine: str
    fault_plan: dict[str, Any]
    verified: bool
    verification: str
    refused: bool
    statuses: tuple[tuple[str, int], ...]
    edges: tuple[tuple[Edge, int], ...]      # every table edge with the runs that took it
    total_steps: int
    longest: tuple[int, int, int]            # steps, run index, seed
    failures: tuple[ShrunkFailure, ...]
    seconds: float
    step_limit: int
    exit_code_refused: int = 1
    requested: int = 0      # runs asked for (``runs`` counts those that finished)
    lost: int = 0           # runs whose worker died twice: never counted, exit code 1
    partial: bool = False   # interrupted (Ctrl-C): the counts are of the runs that finished
    rerun: int = 0          # runs re-run (and counted once) because their worker died

    # ------------------------------------------------------------ derived

    def count(self, status: RunStatus) -> int:
        return dict(self.statuses).get(status.value, 0)

    @property
    def goal_rate(self) -> float:
        return self.count(RunStatus.GOAL) / self.runs if self.runs else 0.0

    @property
    def goal_interval(self) -> tuple[float, float]:
        return wilson(self.count(RunStatus.GOAL), self.runs)

    @property
    def uncovered(self) -> tuple[Edge, ...]:
        return tuple(e for e, n in self.edges if n == 0)

    @property
    def violations(self) -> int:
        return self.runs - self.count(RunStatus.GOAL) - self.count(RunStatus.GIVEUP)

    @property
    def property_violations(self) -> dict[str, int]:
        """Runs stopped by each temporal obligation (``property:<name>``, ``giveup``)."""
        out: dict[str, int] = {}
        for f in self.failures:
            if f.check.startswith("property:") or f.check == "giveup":
                out[f.check] = out.get(f.check, 0) + f.count
        return out

    @property
    def runs_per_second(self) -> float:
        return self.runs / self.seconds if self.seconds > 0 else 0.0

    def exit_code(self) -> int:
        """0: every run ended in GOAL or GIVEUP; 1: some did not (or the mission is unproved)."""
        if self.refused:
            return self.exit_code_refused
        if self.partial:
            return 130
        return 0 if self.violations == 0 and self.lost == 0 else 1

    # ------------------------------------------------------------ outputs

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.goal_interval
        return {
            "mission": self.mission, "mission_file": self.mission_file, "runs": self.runs,
            "seed": self.seed, "workers": self.workers, "engine": self.engine,
            "fault_plan": self.fault_plan, "verified": self.verified,
            "verification": self.verification, "refused": self.refused,
            "step_limit": self.step_limit,
            "outcomes": {s.value: self.count(s) for s in RunStatus if s is not RunStatus.REFUSED},
            "goal_rate": self.goal_rate, "goal_rate_95": [lo, hi],
            "edges": [{"row": e.row, "kind": e.kind, "target": e.target, "runs": n}
                      for e, n in self.edges],
            "uncovered_edges": [str(e) for e in self.uncovered],
            "mean_steps": self.total_steps / self.runs if self.runs else 0.0,
            "longest_run": {"steps": self.longest[0], "run": self.longest[1],
                            "seed": self.longest[2]},
            "failures": [f.to_json() for f in self.failures],
            "property_violations": self.property_violations,
            "seconds": self.seconds, "runs_per_second": self.runs_per_second,
            "requested": self.requested or self.runs, "lost": self.lost, "partial": self.partial,
            "rerun": self.rerun,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def to_junit(self) -> str:
        """A JUnit XML report: one test case per property, one per shrunk failure."""
        cases: list[str] = []
        name = quoteattr(f"aprim campaign {self.mission}")

        def case(title: str, failure: str | None = None, out: str = "") -> None:
            body = ""
            if failure is not None:
                body += f"<failure message={quoteattr(failure)}>{escape(failure)}</failure>"
            if out:
                body += f"<system-out>{escape(out)}</system-out>"
            cases.append(f'  <testcase classname={name} name={quoteattr(title)}>{body}'
                         f'</testcase>')

        if self.refused:
            case("mission is verified", self.verification)
        else:
            case("every run ends in GOAL or GIVEUP",
                 None if self.violations == 0 else
                 f"{self.violations} of {self.runs} runs did not", self.summary_text())
            for f in self.failures:
                case(f"{f.status} {f.check} row {f.row}".strip(),
                     f"{f.count} runs: {f.reason}; minimal schedule "
                     f"'{render_schedule(f.schedule)}' ({f.steps} steps); replay: {f.command}")
            for check, count in self.property_violations.items():
                case(f"temporal obligation {check}",
                     f"{count} of {self.runs} runs violated it")
            case("edge coverage", None,
                 "uncovered: " + (", ".join(str(e) for e in self.uncovered) or "none"))
        failures = sum(1 for c in cases if "<failure" in c)
        return ("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
                f"<testsuite name={name} tests=\"{len(cases)}\" failures=\"{failures}\" "
                f"time=\"{self.seconds:.3f}\">\n" + "\n".join(cases) + "\n</testsuite>\n")

    def summary_text(self) -> str:
        if self.refused:
            return f"campaign refused: {self.verification}"
        lo, hi = self.goal_interval
        lines = [
            f"campaign {self.mission}: {self.runs} runs, seed {self.seed}, "
            f"{self.workers} worker(s), engine {self.engine}, "
            f"{'verified' if self.verified else 'UNVERIFIED'}",
            "outcomes: " + ", ".join(f"{s.value} {self.count(s)}" for s in RunStatus
                                     if s is not RunStatus.REFUSED),
            f"GOAL rate {self.goal_rate:.4f} (95% CI {lo:.4f}..{hi:.4f})",
            f"edges covered {len(self.edges) - len(self.uncovered)}/{len(self.edges)}"
            + (f"; never taken: {', '.join(str(e) for e in self.uncovered)}"
               if self.uncovered else ""),
            f"longest run {self.longest[0]} steps (run {self.longest[1]}, seed "
            f"{self.longest[2]}); mean {self.total_steps / max(self.runs, 1):.2f} steps",
            f"{self.runs_per_second:.0f} runs/s ({self.seconds:.2f} s)",
        ]
        if self.partial:
            lines.insert(0, f"PARTIAL (interrupted): {self.runs} of {self.requested} runs "
                         "finished; the figures below are of those runs only")
        if self.rerun:
            lines.append(f"a worker process died: {self.rerun} runs were run again in a new "
                         "one (each counted once)")
        if self.lost:
            lines.append(f"LOST {self.lost} of {self.requested} runs: their worker process "
                         "died twice; they are not counted above")
        for f in self.failures:
            where = f"at row {f.row}" if f.row >= 0 else "over the whole run"
            lines.append(f"FAILED {f.count}x {f.status} {f.check} {where}: {f.reason}")
            lines.append(f"  shrunk from {f.original_steps} to {f.steps} steps, schedule "
                         f"'{render_schedule(f.schedule)}'; replay with:")
            lines.append(f"  {f.command}")
        return "\n".join(lines)


def run_campaign(mission: Mission, runs: int, seed: int = 0, workers: int = 1,
                 backend: str | BackendFactory = "abstract", engine: str = "local", *,
                 fault_plan: FaultPlan | None = None, unverified: bool = False,
                 checker: Checker | None = None, report: CheckReport | None = None,
                 verification: Verification | None = None, step_limit: int | None = None,
                 progress: Progress | None = None, shrink: bool = True) -> CampaignResult:
    """Run ``runs`` abstract runs of ``mission`` and summarise them.

    ``fault_plan`` defaults to 30% Fail for every primitive. ``backend`` is ``"abstract"`` or
    a :class:`~planner.abstract_backend.BackendFactory` (e.g. with planted bugs).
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
