"""``aprim check``: prove a mission's obligations and print (or write) the report."""

from __future__ import annotations

import argparse
import json
import sys
import time

from aprim.cli_support import EXIT_UNKNOWN, Subparsers, positive_float
from aprim.output_dir import claim_output_dir, staged_output

__all__ = ["add_check"]


def _cmd_check(args: argparse.Namespace) -> int:
    from spec.bundled import resolve_mission_path
    from spec.gc_pause import gc_paused
    from spec.loader import load_mission
    from spec.yaml_source import LoadTimedOut

    t0 = time.perf_counter()  # --timeout covers reading the mission as well as checking it
    deadline = None if args.timeout is None else t0 + args.timeout
    path = resolve_mission_path(args.mission)
    try:
        with gc_paused():  # a large table is ~10^6 long-lived acyclic objects (issue #20)
            mission = load_mission(path, deadline)
    except LoadTimedOut as exc:
        return _timed_out_loading(str(path), args, exc.line)
    target = None if args.out is None else claim_output_dir(args.out, force=args.force)
    from proofs import check, to_smtlib
    from proofs.report import report_json, report_text, write_out_dir

    left = None if deadline is None else max(0.001, deadline - time.perf_counter())
    report = check(mission, engine=args.engine, timeout=left)
    scripts: dict[str, str] = {}
    cut = False
    if target is not None:
        from proofs.export.smtlib import ExportTimedOut

        try:
            scripts = to_smtlib(mission, deadline)
        except ExportTimedOut:
            cut = True  # the report, certificates and traces are still written
            sys.stderr.write(f"aprim: warning: the --timeout of {args.timeout:g} s ran out "
                             "while writing the SMT-LIB2 obligation scripts; they are not in "
                             f"{args.out} (run without --timeout to have them)\n")
        with staged_output(target) as tmp:
            write_out_dir(report, tmp, scripts)
    if args.json:
        print(json.dumps(report_json(report), indent=2))
    else:
        print(report_text(report, color=sys.stdout.isatty()))
        if args.out is not None:
            what = "SMT-LIB2 obligations, " if scripts or not cut else ""
            print(f"wrote certificates, {what}witnesses and counterexamples to {args.out}")
    return report.exit_code()


def _timed_out_loading(path: str, args: argparse.Namespace, line: int) -> int:
    """The whole check's time ran out before the mission was read: every obligation is
    UNKNOWN (exit 3); nothing is written, since there is no report to write."""
    message = (f"the --timeout of {args.timeout:g} s ran out while reading the mission "
               f"(at line {line}); no obligation was decided")
    if args.json:
        print(json.dumps({"mission": None, "source": path, "engine": args.engine,
                          "seconds": round(float(args.timeout), 6), "all_proved": False,
                          "exit_code": EXIT_UNKNOWN, "verdicts": [], "warnings": [message]},
                         indent=2))
    else:
        print(f"{path}: UNKNOWN: {message}")
    if args.out is not None:
        print(f"nothing written to {args.out}")
    return EXIT_UNKNOWN


def add_check(sub: Subparsers) -> None:
    p = sub.add_parser("check", help="prove a mission's obligations with z3 (or the explicit engine)",
                       description="Check a mission file: well-formed, GOAL reachable, no stuck "
                       "row, termination, goal condition, invariants.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--engine", choices=("z3", "explicit"), default="z3",
                   help="z3 (default): Spacer/Horn clauses and BMC, with certificates; explicit: "
                   "enumerate the reachable states (the oracle; small missions only)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--out", metavar="DIR",
                   help="write certificates, SMT-LIB2, witnesses (traces of proved "
                   "obligations) and counterexamples (of refuted ones)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory aprim did not make (its files stay)")
    p.add_argument("--timeout", type=positive_float, metavar="S",
                   help="seconds for the whole check, reading the mission included; past it "
                   "the obligations not yet decided are UNKNOWN (exit 3)")
    p.set_defaults(func=_cmd_check)
