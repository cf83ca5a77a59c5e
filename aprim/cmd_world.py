"""``aprim view`` and ``aprim plan-path``: look at a world, and at MOVE_TO's path through it."""

from __future__ import annotations

import argparse
from pathlib import Path

from aprim.cli_support import EXIT_OK, EXIT_REFUTED, Subparsers
from aprim.output_dir import claim_output_dir, claim_output_file, staged_file, staged_output

__all__ = ["add_plan_path", "add_view"]


def _cmd_view(args: argparse.Namespace) -> int:
    from sim.view import open_viewer, write_snapshots
    from sim.world_loader import load_world, resolve_world_path

    path = resolve_world_path(args.world)
    load_world(path)  # a bad world file is reported before any output is made
    if args.out is None:
        open_viewer(path)
        return EXIT_OK
    target = claim_output_dir(args.out, force=args.force)
    with staged_output(target) as tmp:
        written = write_snapshots(path, tmp)
    for name in written:
        print(Path(args.out) / name.relative_to(tmp))
    return EXIT_OK


def add_view(sub: Subparsers) -> None:
    p = sub.add_parser("view", help="write PNG snapshots of a world (or open the MuJoCo viewer)",
                       description="Render a world: overview, top-down map, hand and base camera.")
    p.add_argument("world", nargs="?", default="office",
                   help="world file, or the name of a shipped world (default: office)")
    p.add_argument("--out", metavar="DIR",
                   help="write overview.png, topdown.png, hand_camera.png, base_camera.png here; "
                   "without it, open MuJoCo's passive viewer (needs a display)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory aprim did not make (its files stay)")
    p.set_defaults(func=_cmd_view)


def _cmd_plan_path(args: argparse.Namespace) -> int:
    from primitives.navigation.move_params import footprint_radius
    from primitives.navigation.place_names import resolve_place
    from primitives.navigation.plan_picture import plan_path_picture
    from sim.known_map import known_map
    from sim.robot_model import DESCRIPTION
    from sim.world_loader import load_world, resolve_world_path

    target = claim_output_file(args.out, suffix=".png")  # before any work, nothing written
    world_map = known_map(load_world(resolve_world_path(args.world)))
    start = resolve_place(world_map, args.start, "--from")
    goal = resolve_place(world_map, args.goal, "--to")
    radius = footprint_radius(DESCRIPTION)
    with staged_file(target) as tmp:
        result = plan_path_picture(world_map, start, goal, tmp, robot_radius=radius)
    print(f"{result.status.value}: {result.reason or 'path found'}")
    if result.ok:
        print(f"  {len(result.waypoints)} waypoints, length {result.length:.2f} m, "
              f"min clearance {result.min_clearance:.3f} m (robot radius {radius:.3f} m)")
    print(f"picture: {args.out}")
    return EXIT_OK if result.ok else EXIT_REFUTED


def add_plan_path(sub: Subparsers) -> None:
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
