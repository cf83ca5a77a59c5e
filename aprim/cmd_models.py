"""``aprim export`` and ``aprim analyze``: the mission as a model for other tools, and its
Markov-chain analysis (:mod:`proofs.export`, :mod:`proofs.analysis.markov`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aprim.cli_support import EXIT_OK, Subparsers, write_atomic_bytes
from aprim.output_dir import claim_output_file
from spec.errors import Location, SpecError

__all__ = ["add_analyze", "add_export"]


def _cmd_export(args: argparse.Namespace) -> int:
    from proofs import check
    from proofs.export import export
    from proofs.verdict import VerdictStatus
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    mission = load_mission(resolve_mission_path(args.mission))
    cex = None
    if args.highlight is not None and args.to not in ("dot", "png", "svg"):
        raise SpecError(Location("<arguments>"), "--highlight", f"draws a counterexample on a "
                        f"picture (--to dot, png or svg), not --to {args.to}")
    if args.out is not None:
        claim_output_file(args.out)  # a directory or an unwritable folder: before any work
    if args.highlight is not None:
        report = check(mission)
        refuted = [v for v in report.verdicts if v.status is VerdictStatus.REFUTED and v.traces
                   and args.highlight in ("", v.obligation)]
        if not refuted:
            raise SpecError(Location("--highlight"), "",
                            f"no refuted obligation {args.highlight or ''} with a trace to draw")
        cex = refuted[0].traces[0]
    if args.to in ("png", "svg") and args.out is None:
        raise SpecError(Location("--out"), "", f"--to {args.to} needs --out FILE")
    data = export(mission, args.to, cex)
    if args.out is None:
        sys.stdout.write(data if isinstance(data, str) else data.decode())
        return EXIT_OK
    write_atomic_bytes(Path(args.out), data if isinstance(data, bytes) else data.encode())
    print(f"wrote {args.to} to {args.out}")
    return EXIT_OK


def add_export(sub: Subparsers) -> None:
    p = sub.add_parser("export", help="export a mission for SPIN, PRISM/Storm, SMT solvers, Graphviz",
                       description="Write the mission as Promela (SPIN), PRISM (DTMC with rates, "
                       "MDP without), SMT-LIB2 obligations, Graphviz DOT or a PNG/SVG picture.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--to", required=True,
                   choices=("promela", "prism", "mdp", "smtlib", "dot", "png", "svg"),
                   help="format: promela (SPIN), prism (DTMC), mdp (PRISM MDP), smtlib, dot, "
                   "png or svg (a picture of the table)")
    p.add_argument("--out", metavar="FILE", help="write here (default: stdout for text formats)")
    p.add_argument("--highlight", nargs="?", const="", metavar="OBLIGATION",
                   help="draw a counterexample of a refuted obligation (dot/png/svg)")
    p.set_defaults(func=_cmd_export)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from proofs.analysis.markov import analyze
    from proofs.analysis.rates import load_rates
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    mission = load_mission(resolve_mission_path(args.mission))
    rates = load_rates(args.rates) if args.rates else None
    result = analyze(mission, rates)
    print(result.to_json() if args.json else result.summary_text())
    return EXIT_OK


def add_analyze(sub: Subparsers) -> None:
    p = sub.add_parser("analyze", help="probability of GOAL, expected runs and time, worst case",
                       description="Exact absorbing-Markov-chain analysis of the mission under "
                       "per-primitive outcome rates, and the longest run the budgets allow.")
    p.add_argument("mission", nargs="?", default="book_fetch",
                   help="mission file, or the name of a bundled mission (default: book_fetch)")
    p.add_argument("--rates", metavar="FILE",
                   help="rates file (default: the mission's own rates), e.g. "
                   "spec/missions/rates/book_fetch.yaml, or the rates a sim campaign measured "
                   "(aprim campaign --backend sim --rates-out FILE)")
    p.add_argument("--json", action="store_true", help="print the analysis as JSON")
    p.set_defaults(func=_cmd_analyze)
