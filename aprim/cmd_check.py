"""``aprim check``: prove a mission's obligations and print (or write) the report."""

from __future__ import annotations

import argparse
import json
import sys

from aprim.cli_support import Subparsers, positive_float
from aprim.output_dir import claim_output_dir, staged_output

__all__ = ["add_check"]


def _cmd_check(args: argparse.Namespace) -> int:
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    mission = load_mission(resolve_mission_path(args.mission))
    target = None if args.out is None else claim_output_dir(args.out, force=args.force)
    from proofs import check, to_smtlib
    from proofs.report import report_json, report_text, write_out_dir

    report = check(mission, engine=args.engine, timeout=args.timeout)
    if target is not None:
        with staged_output(target) as tmp:
            write_out_dir(report, tmp, to_smtlib(mission))
    if args.json:
        print(json.dumps(report_json(report), indent=2))
    else:
        print(report_text(report, color=sys.stdout.isatty()))
        if args.out is not None:
            print(f"wrote certificates, SMT-LIB2 obligations and counterexamples to {args.out}")
    return report.exit_code()


def add_check(sub: Subparsers) -> None:
    p = sub.add_parser("check", help="prove a mission's obligations with z3 (or the explicit engine)",
                       description="Check a mission file: well-formed, GOAL reachable, no stuck "
                       "row, termination, goal condition, invariants.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--engine", choices=("z3", "explicit"), default="z3")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--out", metavar="DIR", help="write certificates, SMT-LIB2 and counterexamples")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory aprim did not make (its files stay)")
    p.add_argument("--timeout", type=positive_float, metavar="S",
                   help="seconds for the whole check; past it the obligations not yet "
                   "decided are UNKNOWN (exit 3)")
    p.set_defaults(func=_cmd_check)
