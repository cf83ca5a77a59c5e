"""``aprim repair``: search the smallest set of table edits after which every obligation proves."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aprim.cli_support import Subparsers, int_at_least, positive_float, positive_int
from spec.errors import Location, SpecError

if TYPE_CHECKING:
    from repair import RepairResult

__all__ = ["add_repair", "repair_json", "repair_text"]


def _costs(text: str) -> Any:
    from repair import parse_costs

    try:
        return parse_costs(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def repair_text(result: RepairResult) -> str:
    """The human report: edits with what each closes, minimality, diff, the check of the result."""
    from proofs.report import report_text

    lines: list[str] = []
    orig = result.original
    lines.append(f"mission {orig.mission.name}: {sum(1 for v in orig.failed())} obligation(s) "
                 f"not proved: {', '.join(v.obligation for v in orig.failed()) or 'none'}")
    if result.status.value == "nothing":
        lines.append("nothing to repair: every obligation already PROVED")
        return "\n".join(lines)
    if not result.edits:
        lines.append(f"NO REPAIR: {result.reason}")
        lines.append(f"({result.checks} checks, {result.seconds:.2f} s)")
        return "\n".join(lines)
    if result.contracts_edited:
        lines.append("WARNING: this repair WEAKENS A CONTRACT (a pre) — it changes what you "
                     "stated the robot needs, not only the table; review it before use")
    lines.append(f"REPAIR: {len(result.edits)} edit(s), total cost {result.cost}:")
    for reason in result.reasons:
        closes = "; ".join(reason.closes) or "needed alongside the others"
        lines.append(f"  row {reason.edit.row}: {reason.edit.describe()} — closes {closes}")
    lines.append(f"minimal: {result.minimality}")
    for i, alt in enumerate(result.alternatives, 1):
        lines.append(f"alternative {i} (same cost): "
                     + "; ".join(f"row {e.row}: {e.describe()}" for e in alt))
    lines.append(f"({result.checks} checks, {result.seconds:.2f} s)")
    lines.append("")
    lines.append(result.diff.rstrip("\n"))
    lines.append("")
    lines.append("check of the repaired file (from scratch, certificates re-checked):")
    assert result.report is not None
    lines.append(report_text(result.report))
    return "\n".join(lines)


def repair_json(result: RepairResult) -> dict[str, Any]:
    from proofs.report import report_json

    return {
        "status": result.status.value,
        "cost": result.cost,
        "edits": [{"row": r.edit.row, "kind": r.edit.kind.value, "field": r.edit.field,
                   "value": r.edit.value, "was": r.edit.was, "cost": r.edit.cost,
                   "describe": r.edit.describe(), "closes": list(r.closes)}
                  for r in result.reasons],
        "alternatives": [[{"row": e.row, "field": e.field, "value": e.value,
                           "describe": e.describe()} for e in alt]
                         for alt in result.alternatives],
        "minimality": result.minimality,
        "reason": result.reason,
        "contracts_edited": result.contracts_edited,
        "checks": result.checks,
        "seconds": round(result.seconds, 4),
        "diff": result.diff,
        "repaired_yaml": result.text,
        "report": None if result.report is None else report_json(result.report),
    }


def _cmd_repair(args: argparse.Namespace) -> int:
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    path = resolve_mission_path(args.mission)
    out = Path(args.out) if args.out is not None else None
    if out is not None:
        if out.is_dir():
            raise SpecError(Location(str(out)), "--out", "is a directory; give a file name")
        if out.exists() and out.resolve() == Path(path).resolve():
            raise SpecError(Location(str(out)), "--out",
                            "is the mission file itself; write the repair elsewhere")
    mission = load_mission(path)
    from repair import Costs, repair

    result = repair(mission, costs=args.costs or Costs(), max_edits=args.max_edits, budget=args.budget,
                    contracts=args.contracts, all_alternatives=args.all,
                    targets=args.targets, timeout=args.timeout)
    if out is not None and result.text is not None and result.edits:
        from aprim.cli_support import write_atomic_bytes

        write_atomic_bytes(out, result.text.encode("utf-8"))
    if args.json:
        print(json.dumps(repair_json(result), indent=2))
    else:
        print(repair_text(result))
        if out is not None and result.edits:
            print(f"wrote the repaired mission to {out}")
    if result.contracts_edited:
        sys.stderr.write("aprim repair: WARNING: the repair weakens a precondition "
                         "(--contracts)\n")
    return result.exit_code()


def add_repair(sub: Subparsers) -> None:
    p = sub.add_parser(
        "repair", help="propose the cheapest table edits after which every obligation proves",
        description="Search a minimum-cost set of edits to the transition table (budgets, "
        "exhausted successors, redirected or missing successors, decision counters, paths to "
        "GIVEUP) after which every obligation is PROVED; print each edit with the "
        "counterexample it closes, the proof that nothing cheaper works, a unified diff and "
        "the check of the repaired file. Exit 0 repaired (or nothing to do), 1 no repair "
        "within --max-edits, 2 bad input, 3 a check stayed unknown.")
    p.add_argument("mission", help="mission file, or the name of a bundled mission")
    p.add_argument("--out", metavar="FILE", help="write the repaired YAML here (atomically)")
    p.add_argument("--max-edits", type=int_at_least(0, "must not be negative"), default=10,
                   metavar="N", help="at most N edits (default 10)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--all", action="store_true", help="also list repairs of the same cost")
    p.add_argument("--contracts", action="store_true",
                   help="allow weakening a row's pre (a contract edit; reported loudly)")
    p.add_argument("--costs", type=_costs, default=None, metavar="KIND=N,...",
                   help="edit costs: retries, exhausted, redirect, successor, giveup, counter, "
                   "weaken-pre (defaults 1,1,2,2,1,2,3)")
    p.add_argument("--budget", type=positive_int, default=3, metavar="N",
                   help="the retries a budget edit sets and a counter's start (default 3)")
    p.add_argument("--targets", choices=("recovery", "all"), default="recovery",
                   help="successor targets: GIVEUP and rows without a pre (default), or all rows")
    p.add_argument("--timeout", type=positive_float, metavar="S", help="seconds per obligation")
    p.set_defaults(func=_cmd_repair, costs=None)
