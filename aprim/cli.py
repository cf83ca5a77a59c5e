"""The ``aprim`` command line. Thin: it parses arguments and calls the parts that do the work.

Exit codes: 0 success (all proved), 1 something refuted / a run that did not reach its goal,
2 bad input or usage (one line on stderr, never a traceback), 3 something stayed unknown.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from aprim import cmd_campaign, cmd_check, cmd_models, cmd_run
from aprim.cli_support import (
    EXIT_OK,
    EXIT_REFUTED,
    EXIT_UNKNOWN,
    EXIT_USAGE,
    Parser,
    Subparsers,
)
from spec.errors import MissionError, SpecError

__all__ = ["EXIT_OK", "EXIT_REFUTED", "EXIT_UNKNOWN", "EXIT_USAGE", "build_parser", "main"]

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
    cmd_models.add_export,
    cmd_models.add_analyze,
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
