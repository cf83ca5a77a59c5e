"""The obligations every engine decides, in report order, and where each points in the spec."""

from __future__ import annotations

from proofs.verdict import Certificate, Trace, Verdict, VerdictStatus
from spec.errors import Location
from spec.model import Mission, RowKind

__all__ = [
    "GOAL",
    "NO_STUCK",
    "REACHABLE",
    "TERMINATION",
    "WELL_FORMED",
    "invariant_name",
    "location_of",
    "obligation_names",
    "unknown",
    "verdict",
    "well_formed",
]

WELL_FORMED = "well-formed"
REACHABLE = "reachable"
NO_STUCK = "no-stuck"
TERMINATION = "termination"
GOAL = "goal"


def invariant_name(name: str) -> str:
    return f"invariant:{name}"


def obligation_names(mission: Mission) -> list[str]:
    """``well-formed, reachable, no-stuck, termination, goal, invariant:<name>...``."""
    return [WELL_FORMED, REACHABLE, NO_STUCK, TERMINATION, GOAL] + [
        invariant_name(i.name) for i in mission.invariants
    ]


def location_of(mission: Mission, obligation: str, trace: Trace | None = None) -> Location:
    """The spec location a verdict points back to (the offending row when there is a trace)."""
    if obligation == REACHABLE:
        return next(r.loc for r in mission.rows if r.kind is RowKind.GOAL)
    if obligation == GOAL and mission.goal is not None:
        return mission.goal.loc
    if obligation.startswith("invariant:"):
        name = obligation.split(":", 1)[1]
        for inv in mission.invariants:
            if inv.name == name:
                return inv.contract.loc
    if trace is not None and trace.steps:
        step = trace.steps[trace.loop_start] if trace.loop_start is not None else trace.steps[-1]
        row = mission.row(step.row)
        if obligation == NO_STUCK and row.pre is not None and trace.stuck \
                and trace.stuck.startswith("precondition"):
            return row.pre.loc
        return row.loc
    return mission.loc


def well_formed(mission: Mission, engine: str) -> Verdict:
    return Verdict(WELL_FORMED, VerdictStatus.PROVED,
                   f"{len(mission.rows)} rows and {len(mission.variables)} variables loaded",
                   mission.loc, engine)


def unknown(mission: Mission, obligation: str, engine: str, reason: str,
            seconds: float = 0.0) -> Verdict:
    return Verdict(obligation, VerdictStatus.UNKNOWN, reason, location_of(mission, obligation),
                   engine, seconds)


def verdict(mission: Mission, obligation: str, engine: str, status: VerdictStatus, message: str,
            seconds: float, traces: tuple[Trace, ...] = (),
            certificate: Certificate | None = None) -> Verdict:
    return Verdict(obligation, status, message,
                   location_of(mission, obligation, traces[0] if traces else None),
                   engine, seconds, traces, certificate)
