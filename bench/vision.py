"""Vision bench: detection with and without the appearance gap, matching speed, the SEARCH loop.

Detection: ``-n`` rendered 640×480 hand-camera views (``sim.vision_bench_views``, default 200)
**with the appearance gap** (issue 16: the template a photo of the spine, sensor noise,
exposure, motion blur, calibration error; ``sim.appearance``) and the same seed's views
without it, both matched with the configuration SEARCH uses; precision and recall of both
are printed side by side, with the targets 0.99 / 0.95 checked on the gap figures (exit 1
if missed). Sensor model: the cost of a hand-camera frame with the gap vs without, in the
same run.

Matching speed: on the first ``--speed-n`` gap views, the range-predicted 5-scale band (ours)
vs a baseline told nothing about the range — a wide scale pyramid (0.5x..2x in 5 % steps,
29 scales) over the full frame; the ratio is printed. ``--synthetic`` adds the 320×240
OpenCV-drawn fixtures of the unit tests for comparison.

SEARCH loop: the SEARCH primitive on each shelf of the office world from a stop 4 cm / 4°
off; frames per second of its looks (render the hand camera, rectify, match — timed inside
the primitive), and per shelf the sweep's frames, simulated and wall seconds (the wall time
includes the physics of the arm moves). Also the generator's render + match rate (it also
poses the robot, changes the lights and redraws views whose spines the frame cuts).
``--search-loop MODULE:FUNCTION`` swaps in another ``(n, seed) -> Iterable[LabelledView]``.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "unit")]

from primitives.vision.benchmark import LabelledView, run_detection_benchmark
from primitives.vision.detection import HAND_CAMERA_CONFIG, Matcher

WIDE = tuple(round(0.5 * 1.05 ** k, 4) for k in range(29))  # 0.5 .. ~1.98


def _ours(template, size):  # type: ignore[no-untyped-def]
    return Matcher(template, size, HAND_CAMERA_CONFIG)


class _Wide:
    def __init__(self, template, size):  # type: ignore[no-untyped-def]
        self._m = Matcher(template, size, HAND_CAMERA_CONFIG)

    def match(self, image, range_m, cam):  # type: ignore[no-untyped-def]
        return self._m.match(image, range_m, cam, scales=WIDE)


def _loop_fps(make: Callable[[int, int], Iterable[LabelledView]], n: int, seed: int) -> float:
    t0 = time.perf_counter()
    count = 0
    for v in make(n, seed):
        Matcher(v.template, v.spine_size_m, HAND_CAMERA_CONFIG).match(v.image, v.range_m,
                                                                      v.camera)
        count += 1
    return count / (time.perf_counter() - t0)


def _search_primitive() -> None:
    from primitives.base import Call
    from primitives.perception.search import Search
    from primitives.world_map import Pose2D
    from sim import MujocoRobot, WorldFaults, known_map, target_entry
    from sim.arm_pose import place_base

    robot = MujocoRobot(seed=1, faults=WorldFaults())
    entry = target_entry(robot.world, robot.faults.appearance, 1)
    looks: list[float] = []
    for shelf in known_map(robot.world, robot.faults.appearance, 1).shelves:
        st = shelf.stand
        place_base(robot, Pose2D(st.x + 0.04, st.y - 0.04, st.yaw + math.radians(4.0)))
        robot.reset_odometry(st)
        s = Search(robot, shelf, entry.image, (entry.thickness, entry.height))
        t0 = time.perf_counter()
        res = s.run(Call(row=2, primitive="SEARCH", param="TARGET"))
        wall = time.perf_counter() - t0
        looks += s.look_seconds
        print(f"  SEARCH {shelf.name}: {res.outcome.value:4s} {len(s.detections)} frames, "
              f"{res.sim_time:.1f} s simulated, {wall:.2f} s wall ({res.message})")
    print(f"SEARCH loop inside the primitive (render + rectify + match, {len(looks)} frames): "
          f"{len(looks) / sum(looks):6.1f} fps, {1e3 * sum(looks) / len(looks):.1f} ms a frame")
    robot.close()


def _frame_cost(frames: int = 20) -> None:
    """Hand-camera frame delivery (render + sensor model) with the gap vs without."""
    from sim import MujocoRobot, WorldFaults
    from sim.appearance import AppearanceGap

    costs = []
    for gap in (AppearanceGap(), AppearanceGap.none()):
        robot = MujocoRobot(seed=1, faults=WorldFaults(appearance=gap))
        robot.camera_image("hand")  # the renderer is made on first use
        t0 = time.perf_counter()
        for _ in range(frames):
            robot.camera_image("hand")
        costs.append((time.perf_counter() - t0) / frames)
        robot.close()
    print(f"hand-camera frame, render + sensor model: {1e3 * costs[0]:.1f} ms with the gap, "
          f"{1e3 * costs[1]:.1f} ms without (baseline, same run): {costs[0] / costs[1]:.2f}x")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--speed-n", type=int, default=40)
    ap.add_argument("--search-loop", default=None, metavar="MODULE:FUNCTION")
    ap.add_argument("--synthetic", action="store_true")
    ap.add_argument("--no-search", action="store_true", help="skip the SEARCH-loop part")
    args = ap.parse_args()
    from sim.appearance import AppearanceGap
    from sim.vision_bench_views import ViewConfig, generate_views

    views = list(generate_views(args.n, args.seed))
    ideal = list(generate_views(args.n, args.seed, ViewConfig(appearance=AppearanceGap.none())))
    ours = run_detection_benchmark(views, _ours)
    base = run_detection_benchmark(ideal, _ours)
    print(f"views: {args.n} rendered 640x480 (sim.vision_bench_views, seed {args.seed})")
    print(f"with the appearance gap:    {ours.summary()}")
    print(f"without it (earlier views): {base.summary()}")
    for o in ours.failures():
        print("  gap failure:", o.index, o.outcome, " ".join(o.tags), o.detection.reason.value,
              round(o.detection.score, 3))
    met = ours.precision >= 0.99 and ours.recall >= 0.95
    print(f"targets (gap): precision >= 0.99 and recall >= 0.95: {'met' if met else 'MISSED'}")
    sub = views[:args.speed_n]
    fast = run_detection_benchmark(sub, _ours)
    wide = run_detection_benchmark(sub, _Wide)
    print(f"matching alone on {len(sub)} gap views, predicted-scale band (5 scales): "
          f"{1 / fast.mean_frame_s:6.1f} fps  {fast.summary()}")
    print(f"matching alone, wide pyramid baseline ({len(WIDE)} sc.): {1 / wide.mean_frame_s:6.1f}"
          f" fps  {wide.summary()}")
    print(f"speed-up of matching alone: {wide.mean_frame_s / fast.mean_frame_s:.2f}x")
    _frame_cost()
    if args.synthetic:
        from vision_fixtures import generate_views as synthetic

        syn = run_detection_benchmark(list(synthetic(args.n, args.seed)), Matcher)
        print(f"synthetic 320x240 fixtures (default config): {1 / syn.mean_frame_s:6.1f} fps  "
              f"{syn.summary()}")
    make: Callable[[int, int], Iterable[LabelledView]] = generate_views
    if args.search_loop:
        mod, fn = args.search_loop.split(":")
        make = getattr(importlib.import_module(mod), fn)
    if not args.no_search:
        fps = _loop_fps(make, args.speed_n, args.seed + 1)
        print(f"render + match over generated views ({make.__module__}.{make.__name__}; "
              f"includes posing, lighting and redraws): {fps:6.1f} fps")
        _search_primitive()
    return 0 if met else 1


if __name__ == "__main__":
    raise SystemExit(main())
