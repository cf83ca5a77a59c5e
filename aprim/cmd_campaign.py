"""``aprim campaign``: many seeded runs with injected failures, on the abstract or the sim backend.

The work is in :mod:`backends.abstract_campaign` and :mod:`backends.mujoco_campaign` (MuJoCo);
this module checks which flags go with which backend and prints or writes the results.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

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
from aprim.output_dir import claim_output_dir, claim_output_file, staged_output
from spec.errors import Location, SpecError

if TYPE_CHECKING:
    from campaigns.world_summary import WorldCampaignResult
    from sim.campaign_faults import CampaignFaultRanges
    from spec.model import Mission

__all__ = ["add_campaign"]


@contextmanager
def _staged_out(args: argparse.Namespace) -> Iterator[Path | None]:
    """``--out DIR``: claimed before any run starts (a user's directory is refused unless
    ``--force``; a file is refused), written into a temporary sibling, published at the end."""
    if args.out is None:
        yield None
        return
    target = claim_output_dir(args.out, force=args.force)
    with staged_output(target) as tmp:
        yield tmp


def _shown(path: Path, staged: Path, given: str) -> Path:
    """``path`` inside the staged directory, as the user will find it under ``--out``."""
    return Path(given) / path.relative_to(staged)


def _cmd_campaign(args: argparse.Namespace) -> int:
    from backends.abstract_campaign import replay_schedule
    from campaigns.fault_plans import load_fault_plan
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
    if args.reports:
        raise SpecError(Location("<arguments>"), "--reports", "only with --backend sim (an "
                        "abstract run has no recording; its table and edges are in campaign.html)")
    with _staged_out(args) as out:
        return _abstract_campaign(args, mission, plan, out)


def _abstract_campaign(args: argparse.Namespace, mission: Mission, plan: Any,
                       out: Path | None) -> int:
    from backends.abstract_campaign import run_campaign

    result = run_campaign(mission, args.runs, seed=args.seed,
                          workers=min(args.workers, args.runs),
                          backend=args.backend, engine=args.engine, fault_plan=plan,
                          unverified=args.unverified, step_limit=args.step_limit,
                          progress=progress_bar(args.runs, "campaign", args.quiet, args.verbose))
    if out is not None:
        from reports.campaign_report import abstract_edge_counts, write_campaign_report

        summary = result.to_dict()
        summary["predicted_goal_rate"] = _markov_goal(mission, plan)
        write_atomic_bytes(out / "campaign.json", (json.dumps(summary, indent=2) + "\n").encode())
        page = write_campaign_report(out, summary, mission, abstract_edge_counts(summary))
        if not args.quiet:
            print(f"campaign report: {_shown(page, out, args.out)}", file=sys.stderr)
    if args.junit:
        write_atomic_bytes(Path(args.junit), result.to_junit().encode(), flag="--junit")
    if args.json:
        print(result.to_json())
    else:
        print(result.summary_text())
    return result.exit_code()


def _campaign_sim(args: argparse.Namespace) -> int:
    from backends.binding import load_binding
    from backends.bound import bind, find_binding
    from backends.mujoco_campaign import default_ranges
    from planner.verification import verify
    from sim.campaign_ranges_file import load_campaign_ranges
    from sim.world_loader import load_world, resolve_world_path
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    for flag, given in (("--replay-schedule", args.replay_schedule),
                        ("--junit", args.junit), ("--trace", args.trace)):
        if given:
            raise SpecError(Location("<arguments>"), flag, "not with --backend sim (its faults "
                            "are drawn from the seed, see docs/mission.md)")
    mission = load_mission(resolve_mission_path(args.mission))
    binding = load_binding(find_binding(mission, args.binding))
    world = load_world(resolve_world_path(args.world or binding.world_arg() or "office"))
    bind(mission, world, binding)  # every binding error now, located, before any run
    # --faults: the ranges the runs' faults are drawn from; omitted fields as without it
    ranges = (load_campaign_ranges(args.faults, default_ranges(binding)) if args.faults
              else None)
    if args.rates_out:
        claim_output_file(args.rates_out, flag="--rates-out")
    v = verify(mission, unverified=args.unverified)
    if not v.allowed:
        print(f"campaign refused: {v.reason}")
        return v.exit_code
    with _staged_out(args) as out:
        return _sim_campaign(args, mission, world, binding, v, out, ranges)


def _sim_campaign(args: argparse.Namespace, mission: Mission, world: Any, binding: Any,
                  v: Any, out: Path | None, ranges: CampaignFaultRanges | None) -> int:
    from backends.mujoco_campaign import replay_run, run_sim_campaign

    if args.run_index is not None:
        r = replay_run(mission, world, args.seed, args.run_index, args.keep_faults, v,
                       args.step_limit, binding, out=out, ranges=ranges)
        kept = [r.faults[k] for k in (r.kept if r.kept is not None else range(len(r.faults)))]
        if args.json:
            print(json.dumps({"run": r.index, "seed": r.seed, "world": r.world,
                              "status": r.status, "reason": r.reason, "clean": r.clean,
                              "steps": r.steps, "sim_seconds": r.sim_seconds,
                              "faults_kept": kept, "fault_ranges_file": args.faults,
                              "out": args.out}, indent=2))
        else:
            print(f"run {r.index} (seed {r.seed}, world {r.world}): {r.status}: {r.reason} "
                  f"({r.steps} steps, {r.sim_seconds:.1f} s simulated)")
            print(f"faults kept ({len(kept)} of {len(r.faults)}):"
                  + ("" if kept else " none"))
            for k, item in zip(r.kept if r.kept is not None else range(len(r.faults)), kept):
                print(f"  {k}: " + ", ".join(
                    f"{key} {val:.4g}" if isinstance(val, float) else f"{key} {val}"
                    for key, val in item.items() if val is not None))
            if out is not None:
                print(f"report: {Path(args.out) / 'report.html'}")
        return 0 if r.clean else 1
    # everything a replay needs to draw the same world and faults (the binding decides the
    # horizon, --faults the ranges)
    hint = (f"aprim campaign {shlex.quote(str(mission.source))} --backend sim --seed {args.seed}"
            + (f" --world {shlex.quote(args.world)}" if args.world else "")
            + (f" --binding {shlex.quote(args.binding)}" if args.binding else "")
            + (f" --faults {shlex.quote(args.faults)}" if args.faults else "")
            + (f" --step-limit {args.step_limit}" if args.step_limit else "")
            + (" --unverified" if args.unverified else ""))
    result = run_sim_campaign(mission, world, args.runs, args.seed, verification=v,
                              workers=args.workers, engine=args.engine,
                              step_limit=args.step_limit,
                              progress=progress_bar(args.runs, "sim campaign", args.quiet,
                                                    args.verbose),
                              replay_hint=hint, binding=binding, out=out, reports=args.reports,
                              ranges=ranges, ranges_file=args.faults)
    if out is not None:
        _write_sim_pages(out, result, mission, args.reports, args.quiet, args.out)
    if args.rates_out:
        text = result.rates.rates_yaml(mission.name, f"measured by: {hint} --runs {args.runs}")
        write_atomic_bytes(Path(args.rates_out), text.encode(), flag="--rates-out")
    if args.json:
        print(result.to_json())
    else:
        print(result.summary_text())
        if args.rates_out:
            print(f"measured outcome rates written to {args.rates_out} "
                  f"(aprim analyze {shlex.quote(str(mission.source))} "
                  f"--rates {shlex.quote(args.rates_out)})")
    return result.exit_code()


def _markov_goal(mission: Mission, plan: object) -> float | None:
    """P(GOAL) of the absorbing Markov chain under the campaign's fault plan (30 % Fail by
    default), or None when the plan is not a set of rates or the chain is too large."""
    from proofs.analysis.markov import analyze
    from spec.rates import Rates

    plan = plan if plan is not None else Rates.failure(0.3)
    if not isinstance(plan, Rates):
        return None
    try:  # one Rates: the plan is what the analysis reads (its rows and durations are empty)
        return float(analyze(mission, plan).p_goal)
    except Exception:  # the prediction is an extra: a chain too large leaves it out
        return None


def _write_sim_pages(out: Path, result: WorldCampaignResult, mission: Mission,
                     reports: bool, quiet: bool, given: str) -> None:
    from reports.campaign_report import CampaignRunLink, trace_counts, write_campaign_report

    links = []
    for r in result.runs:
        rel = f"runs/run-{r.index:04d}"
        if (out / rel / "trace.jsonl").is_file():
            report = f"{rel}/report.html" if reports and (out / rel / "report.html").is_file() \
                else None
            links.append(CampaignRunLink(r.index, f"{rel}/trace.jsonl", report))
    summary = result.to_dict()
    write_atomic_bytes(out / "campaign.json", (json.dumps(summary, indent=2) + "\n").encode())
    page = write_campaign_report(out, summary, mission, trace_counts(out, links), links)
    if not quiet:
        print(f"campaign report: {_shown(page, out, given)} ({len(links)} run traces under "
              f"{Path(given) / 'runs'})",
              file=sys.stderr)


def add_campaign(sub: Subparsers) -> None:
    p = sub.add_parser("campaign", help="run many missions with injected failures",
                       description="Run N seeded missions with random failures, on the "
                       "abstract backend (contract-faithful primitives, a fault plan) or in "
                       "MuJoCo (--backend sim: random worlds and faults drawn from the seed); "
                       "report outcomes, the GOAL rate with its 95% interval, edge coverage and "
                       "shrunk violations with the command that replays each.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--runs", type=positive_int, default=1000,
                   help="number of runs (default: 1000)")
    p.add_argument("--seed", type=seed, default=0,
                   help="campaign seed: every run's seed, world and faults follow from it "
                   "(default: 0)")
    p.add_argument("--workers", type=workers_count, default=1,
                   help="worker processes (default: 1; at most 64, and never more than the runs)")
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
    p.add_argument("--faults", metavar="FILE",
                   help="abstract: a fault plan (kind: schedule, rates or random-schedules; "
                   "default: 30%% Fail each); sim: the fault ranges every run's faults are "
                   "drawn from (kind: sim-campaign, e.g. examples/campaigns/fidelity.yaml; "
                   "default: the built-in ranges, docs/mission.md); a --run-index replay "
                   "needs the campaign's file")
    p.add_argument("--unverified", action="store_true",
                   help="run even if the mission does not prove (marks every trace)")
    p.add_argument("--step-limit", type=positive_int, metavar="N",
                   help="stop each run after N primitive runs (default: the model's bound)")
    p.add_argument("--replay-schedule", metavar="OUTCOMES",
                   help="run once with this outcome schedule, e.g. ok,fail,ok (with --seed)")
    p.add_argument("--trace", metavar="FILE", help="with --replay-schedule: write the trace here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--junit", metavar="FILE", help="also write a JUnit XML report")
    p.add_argument("--out", metavar="DIR",
                   help="write campaign.json and campaign.html (outcomes, GOAL rate beside the "
                   "Markov prediction, edge coverage on the table, shrunk violations) into DIR; "
                   "sim: also every run's trace under DIR/runs/; with --run-index: that run's "
                   "whole run directory (trace, video, report.html)")
    p.add_argument("--reports", action="store_true",
                   help="sim, with --out: keep every run's recording and report.html too "
                   "(slower: each run renders its video)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory aprim did not make (its files stay)")
    p.add_argument("--rates-out", metavar="FILE",
                   help="sim: write the measured outcome rates and durations as a rates file "
                   "for 'aprim analyze --rates'")
    p.set_defaults(func=_cmd_campaign)
