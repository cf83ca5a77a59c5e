"""``aprim recheck DIR [MISSION]``: re-check a ``check --out`` directory's certificates with
fresh solvers (z3 and cvc5), against the mission they must be about
(:mod:`proofs.evidence.certificate_files`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from aprim.cli_support import Subparsers, positive_float
from spec.errors import Location, SpecError

__all__ = ["add_recheck"]


def _cmd_recheck(args: argparse.Namespace) -> int:
    from proofs.evidence.certificate_files import MANIFEST, recheck_dir
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    out = Path(args.dir)
    if not out.is_dir():
        raise SpecError(Location(str(out)), "", "not a directory (expected 'aprim check --out DIR')")
    mission_arg = args.mission
    if mission_arg is None:  # the mission the manifest says it was written for
        try:
            mission_arg = json.loads((out / MANIFEST).read_text()).get("source")
        except (OSError, ValueError, AttributeError):
            mission_arg = None
        if not mission_arg:
            raise SpecError(Location(str(out / MANIFEST)), "source",
                            "no mission recorded here: name it (aprim recheck DIR MISSION)")
    mission = load_mission(resolve_mission_path(mission_arg))
    solvers = ("z3", "cvc5") if args.solver == "both" else (args.solver,)
    result = recheck_dir(out, mission, solvers=solvers, timeout=args.timeout)
    for t in result.tallies:
        if t.skipped:
            print(f"  SKIPPED {t.solver}: {t.skipped}")
        else:
            print(f"  {t.solver}: {t.unsat} of {result.checks} stand-alone checks unsat "
                  f"({result.standalone} scripts)")
    for p in result.problems:
        print(f"  REJECTED {p}")
    print(f"  {result.standalone} stand-alone problems (the mission's own transition "
          f"relation), {result.scripts - result.standalone} engine scripts")
    for name in result.engine_only:
        print(f"  NOT STAND-ALONE {name}: rests on the engine's own scripts; they were solved, "
              "but nothing ties them to this mission, so they are not counted as re-checked")
    verdict = "ACCEPTED" if result.accepted else "REJECTED"
    print(f"{verdict}: {result.scripts} certificate scripts of {mission.name} in {out} "
          f"({result.seconds:.2f} s)")
    return result.exit_code()


def add_recheck(sub: Subparsers) -> None:
    p = sub.add_parser("recheck", help="re-check the certificates of a 'check --out' directory",
                       description="Re-check every certificate script that 'aprim check --out "
                       "DIR' wrote, with fresh z3 and cvc5 solvers, against MISSION (default: "
                       "the mission file the directory names). Exit 0 when every script is "
                       "unsat; 1 when a certificate is empty, a script is missing or changed, "
                       "the certificates are another mission's, or a solver does not say unsat.")
    p.add_argument("dir", metavar="DIR", help="a directory written by 'aprim check --out'")
    p.add_argument("mission", nargs="?", metavar="MISSION",
                   help="mission file or bundled name the certificates must be about")
    p.add_argument("--solver", choices=("both", "z3", "cvc5"), default="both",
                   help="which solver re-checks the scripts (default: both)")
    p.add_argument("--timeout", type=positive_float, default=60.0, metavar="S",
                   help="seconds per script and solver (default 60)")
    p.set_defaults(func=_cmd_recheck)
