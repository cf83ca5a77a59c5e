"""``aprim replay`` of a MuJoCo trace: run the trace's world, seed and fault plan again in
MuJoCo and report the first step that differs (rows, outcomes, abstract state, monitor,
simulated time), as the abstract replay does.

What it cannot replay it says in one located line (exit 2): a world that is not the shipped
one it names nor the file it was read from, a mission file that changed, a header without a
fault plan. The mission runs with its own binding (the one beside it, or the default). A composition root like :mod:`aprim.sim_run`: the planner never imports ``sim``.
"""

from __future__ import annotations

from pathlib import Path

from planner.replay import ReplayResult, compare_to_trace, mission_of_trace
from planner.trace import read_trace
from spec.errors import Location, SpecError

__all__ = ["replay_sim"]


def replay_sim(trace_path: str | Path) -> ReplayResult:
    """Re-run a ``backend: sim`` trace in MuJoCo and compare it step by step."""
    from aprim.sim_run import run_in_sim
    from backends.binding import load_binding
    from backends.bound import bind, find_binding
    from planner.executor import Executor
    from planner.verification import Verification
    from sim.fault_file import check_against_world, sim_faults_from_json
    from sim.injection import ForcedPattern
    from sim.world_loader import load_world, resolve_world_path

    trace = read_trace(trace_path)
    h = trace.header
    head = Location(trace.path, 1, 1)
    if h["backend"] != "sim":
        raise SpecError(head, "header.backend", f"not a MuJoCo trace ({h['backend']!r})")
    mission = mission_of_trace(trace)
    plan = h["fault_plan"]
    if not isinstance(plan, dict) or not isinstance(plan.get("world"), str):
        raise SpecError(head, "header.fault_plan", "the trace records no world: cannot replay it")
    ref: str = plan["world_file"] if isinstance(plan.get("world_file"), str) else plan["world"]
    if not Path(ref).exists() and resolve_world_path(ref) == Path(ref):
        raise SpecError(head, "header.fault_plan.world", f"cannot replay: world {ref!r} is "
                        "neither a shipped world nor a file here")
    world = load_world(resolve_world_path(ref))
    if world.name != plan["world"]:
        raise SpecError(head, "header.fault_plan.world", f"the trace ran world "
                        f"{plan['world']!r}; {ref} is now world {world.name!r}")
    bound = bind(mission, world, load_binding(find_binding(mission, None)))  # its own binding
    faults = sim_faults_from_json(plan, head)
    check_against_world(faults, world)
    pattern = None
    if isinstance(plan.get("pattern"), dict):
        p = plan["pattern"]
        pattern = ForcedPattern(tuple(p.get("outcomes", ())), p.get("loop_start"))
    verification = Verification(True, h["verified"], "replay of a recorded run")
    ex = Executor(mission, verification=verification, step_limit=h["step_limit"])
    run = run_in_sim(mission, world, binding=bound, seed=h["seed"], faults=faults,
                     pattern=pattern, executor=ex)
    return compare_to_trace(trace, mission, run.result, None)
