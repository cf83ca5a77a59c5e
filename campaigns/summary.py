"""What a fault-injection campaign reports: the summary, shrunk failures, the GOAL interval.

The campaigns themselves are the backends' (:mod:`backends.abstract_campaign` runs thousands
of abstract runs; :mod:`backends.mujoco_campaign` MuJoCo ones). A shrunk failure carries the
command that replays it::

    aprim campaign spec/missions/book_fetch.yaml --replay-schedule "ok,fail" --seed 1234

(with ``--replay-schedule``, ``--seed`` is the seed of the one run to replay).
"""

from __future__ import annotations

import json
import math
import shlex
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape, quoteattr

from campaigns.fault_plans import render_schedule
from planner.compiled import Edge
from planner.executor import RunStatus
from spec.model import Mission, Outcome

__all__ = [
    "CampaignResult",
    "ShrunkFailure",
    "replay_command",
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
