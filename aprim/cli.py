"""The ``aprim`` command line. Thin: it parses arguments and calls the parts that do the work.

Exit codes: 0 success (all proved), 1 something refuted / a run that did not reach its goal,
2 bad input or usage (one line on stderr, never a traceback), 3 something stayed unknown.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from aprim import cmd_campaign, cmd_check, cmd_run
from aprim.cli_support import (
    EXIT_OK,
    EXIT_REFUTED,
    EXIT_UNKNOWN,
    EXIT_USAGE,
    Parser,
    Subparsers,
    write_atomic_bytes,
)
from spec.errors import Location, MissionError, SpecError

__all__ = ["EXIT_OK", "EXIT_REFUTED", "EXIT_UNKNOWN", "EXIT_USAGE", "build_parser", "main"]

# ------------------------------------------------------------------ export / analyze


def _cmd_export(args: argparse.Namespace) -> int:
    from proofs import check
    from proofs.export import export
    from proofs.verdict import Status
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    mission = load_mission(resolve_mission_path(args.mission))
    cex = None
    if args.highlight is not None:
        report = check(mission)
        refuted = [v for v in report.verdicts if v.status is Status.REFUTED and v.traces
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


def _add_export(sub: Subparsers) -> None:
    p = sub.add_parser("export", help="export a mission for SPIN, PRISM/Storm, SMT solvers, Graphviz",
                       description="Write the mission as Promela (SPIN), PRISM (DTMC with rates, "
                       "MDP without), SMT-LIB2 obligations, Graphviz DOT or a PNG/SVG picture.")
    p.add_argument("mission", nargs="?", default="book_fetch")
    p.add_argument("--to", required=True,
                   choices=("promela", "prism", "mdp", "smtlib", "dot", "png", "svg"))
    p.add_argument("--out", metavar="FILE", help="write here (default: stdout for text formats)")
    p.add_argument("--highlight", nargs="?", const="", metavar="OBLIGATION",
                   help="draw a counterexample of a refuted obligation (dot/png/svg)")
    p.set_defaults(func=_cmd_export)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from proofs.markov import analyze
    from proofs.rates import load_rates
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    mission = load_mission(resolve_mission_path(args.mission))
    rates = load_rates(args.rates) if args.rates else None
    result = analyze(mission, rates)
    print(result.to_json() if args.json else result.summary_text())
    return EXIT_OK


def _add_analyze(sub: Subparsers) -> None:
    p = sub.add_parser("analyze", help="probability of GOAL, expected runs and time, worst case",
                       description="Exact absorbing-Markov-chain analysis of the mission under "
                       "per-primitive outcome rates, and the longest run the budgets allow.")
    p.add_argument("mission", nargs="?", default="book_fetch")
    p.add_argument("--rates", metavar="FILE",
                   help="rates file (default: the mission's own rates), e.g. spec/missions/rates/book_fetch.yaml")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_analyze)


# ------------------------------------------------------------------ view


def _cmd_view(args: argparse.Namespace) -> int:
    from sim.view import open_viewer, write_snapshots
    from sim.world_loader import load_world, resolve_world_path

    path = resolve_world_path(args.world)
    load_world(path)  # a bad world file is reported before any output is made
    if args.out is None:
        open_viewer(path)
        return EXIT_OK
    for written in write_snapshots(path, Path(args.out)):
        print(written)
    return EXIT_OK


def _add_view(sub: Subparsers) -> None:
    p = sub.add_parser("view", help="write PNG snapshots of a world (or open the MuJoCo viewer)",
                       description="Render a world: overview, top-down map, hand and base camera.")
    p.add_argument("world", nargs="?", default="office",
                   help="world file, or the name of a shipped world (default: office)")
    p.add_argument("--out", metavar="DIR",
                   help="write overview.png, topdown.png, hand_camera.png, base_camera.png here; "
                   "without it, open MuJoCo's passive viewer (needs a display)")
    p.set_defaults(func=_cmd_view)


# ------------------------------------------------------------------ plan-path


def _cmd_plan_path(args: argparse.Namespace) -> int:
    from primitives.navigation.move_params import footprint_radius
    from primitives.navigation.place_names import resolve_place
    from primitives.navigation.plan_picture import plan_path_picture
    from sim.known_map import known_map
    from sim.robot_model import DESCRIPTION
    from sim.world_loader import load_world, resolve_world_path

    world_map = known_map(load_world(resolve_world_path(args.world)))
    start = resolve_place(world_map, args.start, "--from")
    goal = resolve_place(world_map, args.goal, "--to")
    radius = footprint_radius(DESCRIPTION)
    result = plan_path_picture(world_map, start, goal, Path(args.out), robot_radius=radius)
    print(f"{result.status.value}: {result.reason or 'path found'}")
    if result.ok:
        print(f"  {len(result.waypoints)} waypoints, length {result.length:.2f} m, "
              f"min clearance {result.min_clearance:.3f} m (robot radius {radius:.3f} m)")
    print(f"picture: {args.out}")
    return EXIT_OK if result.ok else EXIT_REFUTED


def _add_plan_path(sub: Subparsers) -> None:
    p = sub.add_parser("plan-path", help="plan MOVE_TO's path on the RGVG and draw it",
                       description="Plan on the Reduced Generalized Voronoi Graph of the map the "
                       "robot is given and write a top-down picture: map, GVG, RGVG, path.")
    p.add_argument("world", nargs="?", default="office")
    p.add_argument("--from", dest="start", default="start", metavar="PLACE",
                   help="start, goal, a shelf name, or x,y[,yaw] (default: start)")
    p.add_argument("--to", dest="goal", default="goal", metavar="PLACE",
                   help="start, goal, a shelf name, or x,y[,yaw] (default: goal)")
    p.add_argument("--out", default="map.png", metavar="PNG")
    p.set_defaults(func=_cmd_plan_path)


# ------------------------------------------------------------------ main

_COMMANDS: tuple[Callable[[Subparsers], None], ...] = (
    cmd_check.add_check,
    cmd_run.add_run,
    cmd_campaign.add_campaign,
    cmd_run.add_replay,
    _add_view,
    _add_plan_path,
    _add_export,
    _add_analyze,
)


def build_parser() -> Parser:
    parser = Parser(prog="aprim", description="Verified action-primitive missions.")
    from aprim import __version__

    parser.add_argument("--version", action="version", version=f"aprim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for add in _COMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = int(args.func(args))
        return code
    except SpecError as exc:
        sys.stderr.write(exc.one_line() + "\n")
        return EXIT_USAGE
    except MissionError as exc:
        sys.stderr.write(f"aprim: error: {exc}\n")
        return EXIT_USAGE
    except BrokenPipeError:
        # the reader (e.g. `| head`) went away: stop quietly, as Unix tools do
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        sys.stderr.write(f"aprim: error: {where}{exc.strerror or exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("aprim: interrupted\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
