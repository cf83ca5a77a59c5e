"""``aprim replay TRACE``: re-run a recorded run and report the first divergence.

The mission is read from the file the header names (its SHA-256 must match), the fault plan
and seed from the header; the abstract backend then makes the same choices, so a faithful
implementation reproduces every step. Wall-clock times are not compared.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

from planner.abstract_backend import BackendFactory
from planner.executor import Executor, RunResult, RunStatus
from planner.fault_plans import fault_plan_from_json
from planner.trace import TraceFile, end_json, file_sha256, read_trace, step_json
from planner.verification import Verification
from spec.errors import Location, SpecError
from spec.loader import load_mission
from spec.model import Mission, Outcome

__all__ = ["ReplayResult", "ReplayStatus", "compare_to_trace", "mission_of_trace", "replay"]

_COMPARED = ("row", "primitive", "param", "outcome", "exhausted", "next", "before", "after",
             "spent_before", "spent_after", "monitor", "sim_time")


class ReplayStatus(str, Enum):
    IDENTICAL = "identical"
    DIVERGED = "diverged"


@dataclass(frozen=True, slots=True)
class ReplayResult:
    status: ReplayStatus
    steps: int
    run_status: RunStatus
    step: int | None = None        # first diverging step (None: the end record diverged)
    field: str = ""
    recorded: Any = None
    replayed: Any = None
    location: Location | None = None

    def summary_text(self) -> str:
        if self.status is ReplayStatus.IDENTICAL:
            return f"replay identical: {self.steps} steps, {self.run_status.value}"
        where = f"step {self.step}" if self.step is not None else "end of run"
        return (f"{self.location}: replay diverged at {where}, field '{self.field}': "
                f"recorded {self.recorded!r}, replayed {self.replayed!r}")

    def exit_code(self) -> int:
        return 0 if self.status is ReplayStatus.IDENTICAL else 1


def mission_of_trace(trace: TraceFile) -> Mission:
    """The mission the trace's header names, checked against its recorded SHA-256."""
    h = trace.header
    head = Location(trace.path, 1, 1)
    digest = file_sha256(h["mission_file"])
    if digest is None:
        raise SpecError(head, "header.mission_file",
                        f"cannot read the mission file {h['mission_file']!r}")
    if h["mission_sha256"] is not None and digest != h["mission_sha256"]:
        raise SpecError(head, "header.mission_sha256",
                        f"{h['mission_file']} changed since the trace was recorded")
    return load_mission(h["mission_file"])


def replay(trace_path: str | Path, *, mission: Mission | None = None,
           backend: BackendFactory | None = None) -> ReplayResult:
    """Re-run the trace at ``trace_path`` on the abstract backend and compare.

    Raises :class:`SpecError` for a bad trace (truncated, edited, wrong format), a mission
    file that changed since, or a backend the replay does not support (a MuJoCo trace is
    replayed by :func:`aprim.sim_replay.replay_sim`, which ``aprim replay`` calls for it).
    """
    trace = read_trace(trace_path)
    h = trace.header
    head = Location(trace.path, 1, 1)
    if h["backend"] != "abstract":
        raise SpecError(head, "header.backend",
                        f"replay runs the abstract backend; this trace is from {h['backend']!r}")
    if mission is None:
        mission = mission_of_trace(trace)
    if mission.name != h["mission"]:
        raise SpecError(head, "header.mission",
                        f"trace is of mission {h['mission']!r}, not {mission.name!r}")
    if h["fault_plan"] is None:
        raise SpecError(head, "header.fault_plan", "the trace records no fault plan")
    plan = fault_plan_from_json(h["fault_plan"], head, "header.fault_plan")
    verification = Verification(True, h["verified"], "replay of a recorded run")
    ex = Executor(mission, verification=verification, step_limit=h["step_limit"])
    world = (backend or BackendFactory())(ex.compiled, plan, h["seed"])
    result = ex.run(world, seed=h["seed"], record=True)
    return compare_to_trace(trace, mission, result, tuple(world.choices))


def compare_to_trace(trace: TraceFile, mission: Mission, result: RunResult,
                     choices: tuple[Outcome, ...] | None) -> ReplayResult:
    """The first difference between the recorded trace and a re-run (wall times aside)."""
    for k, recorded in enumerate(trace.steps):
        if k >= len(result.records):
            return ReplayResult(ReplayStatus.DIVERGED, len(result.records), result.status, k,
                                "record", "a step", "the run ended", trace.loc(k))
        replayed = step_json(mission, result.records[k], result.seed)
        for name in _COMPARED:
            if recorded[name] != replayed[name]:
                return ReplayResult(ReplayStatus.DIVERGED, len(result.records), result.status,
                                    k, name, recorded[name], replayed[name], trace.loc(k))
    if len(result.records) > len(trace.steps):
        k = len(trace.steps)
        return ReplayResult(ReplayStatus.DIVERGED, len(result.records), result.status, k,
                            "record", "end of run", "another step",
                            Location(trace.path, trace.lines[-1], 1))
    end = end_json(result, choices)
    for name in ("status", "reason", "violation", "choices"):
        if trace.end[name] != end[name]:
            return ReplayResult(ReplayStatus.DIVERGED, len(result.records), result.status,
                                None, f"end.{name}", trace.end[name], end[name],
                                Location(trace.path, trace.lines[-1], 1))
    return ReplayResult(ReplayStatus.IDENTICAL, len(result.records), result.status)
