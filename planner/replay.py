"""``aprim replay TRACE``: the comparison of a re-run with its recorded trace.

The mission is read from the file the header names (its SHA-256 must match); a backend re-runs
it (the abstract one: :func:`backends.abstract_run.replay`; MuJoCo: :mod:`aprim.sim_replay`) and
:func:`compare_to_trace` reports the first divergence. Wall-clock times are not compared.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any

from planner.executor import RunResult, RunStatus
from planner.trace import TraceFile, end_json, file_sha256, step_json
from spec.errors import Location, SpecError
from spec.loader import load_mission
from spec.model import Mission, Outcome

__all__ = ["ReplayResult", "ReplayStatus", "compare_to_trace", "mission_of_trace"]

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
