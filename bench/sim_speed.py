"""Simulation speed of the default office, with ratios against baselines measured in this run.

Prints, for the office (robot + 3 shelves x 12 books), physics steps per second and simulated
seconds per wall-clock second through ``MujocoRobot.step`` (odometry and faults included),
with book sleeping on and off and without books at all (same drive, same arm motion); and hand-camera frames per second at
320x240 with the sensor settings (no shadows, no reflections) against the same camera rendered
with them on. Targets (issue 4, 2-core machine): >= 20x real time with sleeping, >= 100 FPS.

    MUJOCO_GL=egl python bench/sim_speed.py [--seconds 10]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.rendering import CameraRenderer
from sim.world_loader import DEFAULT_WORLD, load_world


def physics(robot: MujocoRobot, seconds: float) -> tuple[float, float]:
    """Drive a slow square while waving the arm; return (steps/s, sim s per wall s)."""
    control = 0.02
    n = int(seconds / control)
    h = robot.model.opt.timestep
    t0 = time.perf_counter()
    for k in range(n):
        phase = (k * control) % 8.0
        robot.set_base_twist(0.3 if phase < 4 else -0.3, 0.0, 0.2 if phase < 4 else -0.2)
        robot.set_arm_targets([0.2, 0.3 * math.sin(0.5 * k * control), -1.2, 2.0, 0.4, 0.0])
        robot.step(control)
    wall = time.perf_counter() - t0
    steps = n * round(control / h)
    return steps / wall, steps * h / wall


def camera_fps(robot: MujocoRobot, frames: int, quality: bool) -> float:
    renderer = CameraRenderer(robot.model, 320, 240, quality=quality)
    renderer.render(robot.data, "hand_cam")
    t0 = time.perf_counter()
    for _ in range(frames):
        renderer.render(robot.data, "hand_cam")
    fps = frames / (time.perf_counter() - t0)
    renderer.close()
    return fps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per case")
    ap.add_argument("--frames", type=int, default=200, help="camera frames per case")
    args = ap.parse_args()
    world = load_world(DEFAULT_WORLD)
    rows = []
    for label, sleep, books in (("office, books sleeping", True, True),
                                ("office, sleeping off", False, True),
                                ("same room without books", True, False)):
        robot = MujocoRobot(world, seed=0, faults=WorldFaults(), sleep=sleep, books=books)
        rows.append((label, *physics(robot, args.seconds)))
    print(f"Physics ({args.seconds:g} simulated s per case, timestep 2 ms)")
    print(f"  {'case':36s} {'steps/s':>10s} {'x real time':>12s}")
    for label, sps, rt in rows:
        print(f"  {label:36s} {sps:10.0f} {rt:12.1f}")
    sleep_rt, awake_rt, empty_rt = rows[0][2], rows[1][2], rows[2][2]
    print(f"  ratio sleeping / sleeping off:    {sleep_rt / awake_rt:.2f}x")
    print(f"  ratio sleeping / without books:   {sleep_rt / empty_rt:.2f}x")

    robot = MujocoRobot(world, seed=0, faults=WorldFaults.ideal())
    fast = camera_fps(robot, args.frames, quality=False)
    slow = camera_fps(robot, max(20, args.frames // 5), quality=True)
    print("Hand camera 320x240")
    print(f"  sensor settings (no shadows/reflections): {fast:7.0f} FPS")
    print(f"  shadows and reflections on (baseline):    {slow:7.0f} FPS")
    print(f"  ratio: {fast / slow:.1f}x")
    ok_rt, ok_fps = sleep_rt >= 20.0, fast >= 100.0
    print(f"Targets: >=20x real time with sleeping: {'met' if ok_rt else 'MISSED'}; "
          f">=100 FPS hand camera: {'met' if ok_fps else 'MISSED'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
