"""``aprim run`` and ``aprim replay``: execute one mission (MuJoCo or abstract), re-run a trace.

The sim path is in :mod:`aprim.sim_run`, the abstract one in :mod:`backends.abstract_run`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from aprim.cli_support import EXIT_OK, EXIT_REFUTED, Subparsers, positive_int, seed
from aprim.output_dir import claim_output_dir, staged_output
from spec.errors import Location, SpecError

__all__ = ["add_replay", "add_run"]


def _cmd_replay(args: argparse.Namespace) -> int:
    from backends.abstract_run import replay
    from planner.trace import read_trace

    if read_trace(args.trace).header["backend"] == "sim":  # re-run it in MuJoCo
        from aprim.sim_replay import replay_sim

        result = replay_sim(args.trace)
    else:
        result = replay(args.trace)
    if args.json:
        print(json.dumps({"status": result.status.value, "steps": result.steps,
                          "run_status": result.run_status.value, "step": result.step,
                          "field": result.field or None, "recorded": result.recorded,
                          "replayed": result.replayed,
                          "location": None if result.location is None else str(result.location)},
                         indent=2, default=str))
    else:
        print(result.summary_text())
    return result.exit_code()


def add_replay(sub: Subparsers) -> None:
    p = sub.add_parser("replay", help="re-run a recorded trace and report the first divergence",
                       description="Re-run a trace written by 'aprim run' (abstract or MuJoCo: "
                       "the same mission, world, seed and fault plan), compare it step by step and "
                       "report the first step that differs (exit 0: identical, 1: diverged).")
    p.add_argument("trace", help="a JSON-lines trace written by a run (abstract or MuJoCo)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_cmd_replay)


def _cmd_run(args: argparse.Namespace) -> int:
    if args.backend == "abstract":
        return _run_abstract(args)
    return _run_sim(args)


def _run_abstract(args: argparse.Namespace) -> int:
    from backends.abstract_run import run_abstract
    from campaigns.fault_plans import load_fault_plan
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    if args.replay or args.world:
        raise SpecError(Location("<arguments>"), "--replay" if args.replay else "--world",
                        "only with --backend sim")
    mission = load_mission(resolve_mission_path(args.mission or "book_fetch"))
    plan = load_fault_plan(args.faults, mission) if args.faults else None
    target = claim_output_dir(args.out, force=args.force)
    with staged_output(target) as tmp:
        run = run_abstract(mission, seed=args.seed, fault_plan=plan, unverified=args.unverified,
                           step_limit=args.step_limit, trace_path=tmp / "trace.jsonl")
    trace = Path(args.out) / "trace.jsonl"
    r = run.result
    if args.json:
        print(json.dumps({"status": r.status.value, "reason": r.reason, "steps": r.steps,
                          "seed": r.seed, "verified": r.verified, "trace": str(trace),
                          "records": [{"step": rec.index, "row": rec.row,
                                       "primitive": rec.primitive, "param": rec.param,
                                       "outcome": rec.outcome.value, "next": rec.next_row}
                                      for rec in r.records]}, indent=2))
        return EXIT_OK if r.status.value == "goal" else EXIT_REFUTED
    for rec in r.records:
        label = f"{rec.primitive}({rec.param})" if rec.param else rec.primitive
        nxt = "" if rec.next_row is None else f" -> row {rec.next_row}"
        print(f"  step {rec.index:3d}  row {rec.row:3d} {label:<24} {rec.outcome.value}{nxt}")
    print(f"{r.status.value}: {r.reason} ({r.steps} steps, seed {r.seed}); trace: {trace}")
    return EXIT_OK if r.status.value == "goal" else EXIT_REFUTED


def _run_sim(args: argparse.Namespace) -> int:
    from aprim.sim_run import prepare_sim_run, sim_run_main

    job = prepare_sim_run(args.mission, world=args.world, seed=args.seed, faults=args.faults,
                          replay=args.replay, unverified=args.unverified,
                          step_limit=args.step_limit, out=Path(args.out),
                          binding=args.binding, force=args.force)
    return sim_run_main(job, stream=sys.stderr, stdout=sys.stdout, quiet=args.quiet,
                        as_json=args.json)


def add_run(sub: Subparsers) -> None:
    p = sub.add_parser("run", help="check, plan and execute a mission (in MuJoCo by default)",
                       description="Check the mission, then run it with the decision program. "
                       "--backend sim (default) executes every primitive in MuJoCo and writes "
                       "OUT/trace.jsonl, check.json, map.png, hand-camera frames, run.mp4 and "
                       "report.html; --backend abstract runs contract-faithful primitives under "
                       "a planner fault plan and writes the trace.")
    p.add_argument("mission", nargs="?", default=None,
                   help="mission file or bundled name (default: book_fetch, or the "
                   "counterexample's mission with --replay)")
    p.add_argument("--backend", choices=("sim", "abstract"), default="sim",
                   help="sim (default): every primitive in MuJoCo; abstract: contract-faithful "
                   "primitives under a planner fault plan (fast, no physics)")
    p.add_argument("--world", metavar="WORLD",
                   help="world file or shipped world name (sim; default: office)")
    p.add_argument("--seed", type=seed, default=0,
                   help="seed of every random choice of the run (default: 0)")
    p.add_argument("--faults", metavar="PLAN",
                   help="fault plan: sim-faults YAML for sim (docs/mission.md), a planner plan "
                   "for abstract (default: nominal robot / 30%% Fail each)")
    p.add_argument("--replay", metavar="CEX",
                   help="sim: force the outcome pattern of a counterexample file written by "
                   "'aprim check --out' (use with --unverified for a refuted mission)")
    p.add_argument("--binding", metavar="FILE",
                   help="sim: the binding (primitive implementations, world predicates; "
                   "docs/spec-format.md) — default: MISSION.binding.yaml beside the mission")
    p.add_argument("--unverified", action="store_true",
                   help="run even if the mission does not prove (the trace and report say so)")
    p.add_argument("--step-limit", type=positive_int, metavar="N",
                   help="stop after N primitive runs (default: the proved bound of the model)")
    p.add_argument("--out", metavar="DIR", default="runs/latest",
                   help="run directory to write (default: runs/latest)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory aprim did not make (its files stay)")
    p.add_argument("--json", action="store_true",
                   help="print the result as JSON on stdout (progress stays on stderr)")
    p.set_defaults(func=_cmd_run)
