"""The run recording, timed (issue 17): what the follow camera, the banner and the H.264
encoding cost, and how big the video is.

    MUJOCO_GL=egl python bench/recording.py [--frames N]

The robot drives a curve for N recording instants (0.4 s apart). Baseline in the same run: the
old recording, the overview camera alone, written as the old GIF. Printed: render seconds per
instant for both, encode seconds and bytes for the MP4 (follow + overview + banner) and for the
GIF of the overview alone, and their ratios.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sim.faults import WorldFaults  # noqa: E402
from sim.mujoco_robot import MujocoRobot  # noqa: E402
from sim.recording import write_frames  # noqa: E402
from sim.rendering import CameraRenderer  # noqa: E402
from sim.run_media import compose_frame  # noqa: E402
from sim.run_recording import RecordingRobot  # noqa: E402
from sim.world_loader import DEFAULT_WORLD, load_world  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=120, help="recording instants (0.4 s apart)")
    args = ap.parse_args()
    world = load_world(DEFAULT_WORLD)
    robot = MujocoRobot(world, seed=0, faults=WorldFaults.ideal())
    rec = RecordingRobot(robot, every=0.4)  # the recording a run makes
    old = CameraRenderer(robot.model, 400, 300)
    old_frames, old_render = [], 0.0
    robot.set_base_twist(0.3, 0.0, 0.25)
    for _ in range(args.frames - 1):
        rec.step(0.4)
        t0 = time.perf_counter()
        old_frames.append(old.render(robot.data, "overview"))
        old_render += time.perf_counter() - t0
    new_render = rec.render_seconds
    n = len(rec.frames)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        composed = [compose_frame(f, f"step {k}   row 1 MOVE_TO(TARGET_POS)   t = {f.time:5.1f} s")
                    for k, f in enumerate(rec.frames)]
        banner = time.perf_counter() - t0
        t0 = time.perf_counter()
        mp4 = write_frames(composed, Path(tmp) / "run.mp4", 10.0)
        mp4_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        gif = write_frames(old_frames, Path(tmp) / "run.gif", 10.0)
        gif_s = time.perf_counter() - t0
        mp4_b, gif_b = mp4.stat().st_size, gif.stat().st_size
    rec.close()
    old.close()
    robot.close()
    print(f"Recording, {n} instants ({n * 0.4:.0f} s simulated)")
    print(f"  render follow + overview: {1000 * new_render / n:6.1f} ms per instant")
    print(f"  render overview alone (baseline): {1000 * old_render / max(len(old_frames), 1):6.1f}"
          f" ms per instant; ratio {new_render / n / (old_render / max(len(old_frames), 1)):.2f}x")
    print(f"  banner + side by side: {1000 * banner / n:6.2f} ms per frame")
    print(f"  MP4 (H.264, 800x328): {mp4_s:6.2f} s, {mp4_b / 1e6:6.2f} MB "
          f"({mp4_b / n / 1e3:.1f} kB per frame)")
    print(f"  GIF (overview 400x300, baseline): {gif_s:6.2f} s, {gif_b / 1e6:6.2f} MB "
          f"({gif_b / len(old_frames) / 1e3:.1f} kB per frame)")
    print(f"  size ratio GIF / MP4 per frame: {(gif_b / len(old_frames)) / (mp4_b / n):.1f}x; "
          f"encode ratio MP4 / GIF: {mp4_s / gif_s:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
