"""One run on the abstract backend, with its trace: what ``aprim run --backend abstract``,
``aprim campaign --replay-schedule`` and ``aprim replay`` call; and :func:`replay`, the re-run
of a recorded abstract trace (the same seed and fault plan make the same choices, so a faithful
implementation reproduces every step)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from backends.abstract_backend import BackendFactory
from campaigns.chunk_runs import WorldFactory
from campaigns.fault_plans import FaultPlan, Rates, fault_plan_from_json, fault_plan_to_json
from planner.compiled import CompiledMission
from planner.executor import Executor, RunResult
from planner.replay import ReplayResult, compare_to_trace, mission_of_trace
from planner.trace import TraceHeader, read_trace, write_trace
from planner.verification import Checker, Verification
from proofs.verdict import CheckReport
from spec.errors import Location, SpecError
from spec.model import Mission, Outcome

__all__ = ["AbstractRun", "replay", "run_abstract"]


@dataclass(frozen=True, slots=True)
class AbstractRun:
    result: RunResult
    choices: tuple[Outcome, ...]   # the fault plan's outcome at each choice point
    fault_plan: FaultPlan


def run_abstract(mission: Mission | CompiledMission, *, seed: int = 0,
                 fault_plan: FaultPlan | None = None, unverified: bool = False,
                 checker: Checker | None = None, report: CheckReport | None = None,
                 verification: Verification | None = None, step_limit: int | None = None,
                 trace_path: str | Path | None = None,
                 backend: WorldFactory | None = None,
                 executor: Executor | None = None) -> AbstractRun:
    """Run once on the abstract backend (default plan: the mission's rates, else 30% Fail).

    With ``trace_path`` the trace is written atomically (also for a refused run, so the
    refusal is on record). Raises :class:`spec.errors.SpecError` only for bad input.
    """
    plan = fault_plan if fault_plan is not None else Rates.failure(0.3)
    ex = executor or Executor(mission, verification=verification, checker=checker,
                              report=report, unverified=unverified, step_limit=step_limit)
    factory = backend or BackendFactory()
    world = factory(ex.compiled, plan, seed)
    result = ex.run(world, seed=seed, record=trace_path is not None)
    choices = tuple(world.choices)
    if trace_path is not None:
        header = TraceHeader.for_run(
            ex.mission, result, fault_plan=fault_plan_to_json(plan), backend="abstract",
            unverified=not ex.verification.verified, verification=ex.verification.reason,
            step_limit=ex.step_limit)
        write_trace(trace_path, header, ex.mission, result, choices)
    return AbstractRun(result, choices, plan)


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
