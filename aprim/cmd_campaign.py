"""``aprim campaign``: many seeded runs with injected failures, on the abstract or the sim backend.

The work is in :mod:`planner.campaign` (abstract) and :mod:`aprim.sim_campaign` (MuJoCo);
this module checks which flags go with which backend and prints or writes the results.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from aprim.cli_support import (
    EXIT_OK,
    EXIT_REFUTED,
    Subparsers,
    int_at_least,
    keep_list,
    positive_int,
    progress_bar,
    seed,
    workers_count,
    write_atomic_bytes,
)
from aprim.output_dir import claim_output_file
from spec.errors import Location, SpecError

__all__ = ["add_campaign"]


def _cmd_campaign(args: argparse.Namespace) -> int:
    from planner.campaign import replay_schedule, run_campaign
    from planner.fault_plans import load_fault_plan
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    if args.backend == "sim":
        return _campaign_sim(args)
    if args.world or args.run_index is not None or args.keep_faults is not None:
        raise SpecError(Location("<arguments>"), "--world/--run-index/--keep-faults",
                        "only with --backend sim")
    if args.rates_out:
        raise SpecError(Location("<arguments>"), "--rates-out", "only with --backend sim (the "
                        "abstract backend's outcome rates are those of its fault plan)")
    mission = load_mission(resolve_mission_path(args.mission))
    plan = load_fault_plan(args.faults, mission) if args.faults else None
    # file arguments are checked before any run, not after the whole campaign
    if args.junit:
        claim_output_file(args.junit, flag="--junit")
    if args.trace:
        claim_output_file(args.trace, flag="--trace")
    if args.replay_schedule is not None:
        run = replay_schedule(mission, args.replay_schedule, args.seed, unverified=args.unverified,
                              step_limit=args.step_limit, trace_path=args.trace)
        r = run.result
        print(f"run seed {r.seed}: {r.status.value} after {r.steps} steps: {r.reason}")
        if r.violation is not None:
            print(f"violation: {r.violation}")
        if args.trace:
            print(f"trace written to {args.trace}")
        return EXIT_OK if r.ok else EXIT_REFUTED
    result = run_campaign(mission, args.runs, seed=args.seed,
                          workers=min(args.workers, args.runs),
                          backend=args.backend, engine=args.engine, fault_plan=plan,
                          unverified=args.unverified, step_limit=args.step_limit,
                          progress=progress_bar(args.runs))
    if args.junit:
        write_atomic_bytes(Path(args.junit), result.to_junit().encode(), flag="--junit")
    if args.json:
        print(result.to_json())
    else:
        print(result.summary_text())
    return result.exit_code()


def _campaign_sim(args: argparse.Namespace) -> int:
    from aprim.sim_campaign import replay_run, run_sim_campaign
    from backends.binding import load_binding
    from backends.bound import bind, find_binding
    from planner.verification import verify
    from sim.world_loader import load_world, resolve_world_path
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    for flag, given in (("--faults", args.faults), ("--replay-schedule", args.replay_schedule),
                        ("--junit", args.junit), ("--trace", args.trace)):
        if given:
            raise SpecError(Location("<arguments>"), flag, "not with --backend sim (its faults "
                            "are drawn from the seed, see docs/mission.md)")
    mission = load_mission(resolve_mission_path(args.mission))
    binding = load_binding(find_binding(mission, args.binding))
    world = load_world(resolve_world_path(args.world or binding.world_arg() or "office"))
    bind(mission, world, binding)  # every binding error now, located, before any run
    if args.rates_out:
        claim_output_file(args.rates_out, flag="--rates-out")
    v = verify(mission, unverified=args.unverified)
    if not v.allowed:
        print(f"campaign refused: {v.reason}")
        return v.exit_code
    if args.run_index is not None:
        r = replay_run(mission, world, args.seed, args.run_index, args.keep_faults, v,
                       args.step_limit, binding)
        print(f"run {r.index} (seed {r.seed}, world {r.world}): {r.status}: {r.reason}")
        kept = r.kept if r.kept is not None else range(len(r.faults))  # () is "none"
        print(f"faults kept: {[r.faults[k] for k in kept]}")
        return 0 if r.clean else 1
    hint = (f"aprim campaign {mission.source} --backend sim --seed {args.seed}"
            + (f" --world {args.world}" if args.world else "")
            + (f" --step-limit {args.step_limit}" if args.step_limit else "")
            + (" --unverified" if args.unverified else ""))
    result = run_sim_campaign(mission, world, args.runs, args.seed, verification=v,
                              workers=args.workers, engine=args.engine,
                              step_limit=args.step_limit, progress=progress_bar(args.runs),
                              replay_hint=hint, binding=binding)
    if args.rates_out:
        text = result.rates.rates_yaml(mission.name, f"measured by: {hint} --runs {args.runs}")
        write_atomic_bytes(Path(args.rates_out), text.encode(), flag="--rates-out")
    if args.json:
        print(result.to_json())
    else:
        print(result.summary_text())
        if args.rates_out:
            print(f"measured outcome rates written to {args.rates_out} "
                  f"(aprim analyze {mission.source} --rates {args.rates_out})")
    return result.exit_code()


def add_campaign(sub: Subparsers) -> None:
    p = sub.add_parser("campaign", help="run many missions with injected failures",
                       description="Run N seeded missions with random failures on the abstract "
                       "backend; report outcomes, GOAL rate with its 95% interval, edge coverage "
                       "and shrunk violations.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--runs", type=positive_int, default=1000)
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--workers", type=workers_count, default=1,
                   help="worker processes (at most 64, and never more than the runs)")
    p.add_argument("--backend", choices=("abstract", "sim"), default="abstract",
                   help="abstract (default): contract-faithful primitives; sim: MuJoCo runs "
                   "with random worlds and faults drawn from the seed")
    p.add_argument("--world", metavar="WORLD",
                   help="sim: base world (default: the binding's world, else office)")
    p.add_argument("--binding", metavar="FILE",
                   help="sim: the binding (default: MISSION.binding.yaml beside the mission)")
    p.add_argument("--run-index", type=int_at_least(0, "not negative"), metavar="I",
                   help="sim: run only campaign run I (with --seed: the campaign's seed)")
    p.add_argument("--keep-faults", type=keep_list, metavar="I,J",
                   help="sim, with --run-index: keep only these of the run's drawn faults")
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local processes, or a Ray cluster (pip install 'aprim[ray]')")
    p.add_argument("--faults", metavar="PLAN", help="fault plan file (default: 30%% Fail each)")
    p.add_argument("--unverified", action="store_true",
                   help="run even if the mission does not prove (marks every trace)")
    p.add_argument("--step-limit", type=positive_int, metavar="N")
    p.add_argument("--replay-schedule", metavar="OUTCOMES",
                   help="run once with this outcome schedule, e.g. ok,fail,ok (with --seed)")
    p.add_argument("--trace", metavar="FILE", help="with --replay-schedule: write the trace here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--junit", metavar="FILE", help="also write a JUnit XML report")
    p.add_argument("--rates-out", metavar="FILE",
                   help="sim: write the measured outcome rates and durations as a rates file "
                   "for 'aprim analyze --rates'")
    p.set_defaults(func=_cmd_campaign)
