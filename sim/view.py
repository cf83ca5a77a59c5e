"""``aprim view``: PNG snapshots of a world (overview, annotated top-down map, robot cameras),
or MuJoCo's passive viewer when a display is available.

For the snapshots the robot is placed at the stand pose of the shelf that holds the target,
looking at the target's spine with its hand camera, so one picture shows the world, the robot
at work and what SEARCH sees.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from sim.arm_pose import face_book, look_at_book
from sim.faults import WorldFaults
from sim.known_map import known_map
from sim.mujoco_robot import MujocoRobot
from sim.rendering import CameraRenderer
from sim.world import World
from sim.world_loader import load_world
from spec.errors import MissionError

__all__ = ["open_viewer", "pose_for_snapshots", "write_snapshots"]

Image = npt.NDArray[np.uint8]


def pose_for_snapshots(robot: MujocoRobot) -> None:
    """Put the robot in front of the target's shelf (or the first shelf), looking at a book."""
    world = robot.world
    name = world.target_shelf()
    shelf = world.shelf(name) if name else world.shelves[0]
    book = world.target if name else shelf.rows[0][0]
    face_book(robot, book, shelf.stand_distance + 0.01)
    look_at_book(robot, book, 0.35)


def _topdown_overlay(img: Image, world: World) -> Image:
    """Draw the known map's poses on the orthographic top-down render."""
    r = world.room
    h, w = img.shape[:2]
    span = max(r.xmax - r.xmin, r.ymax - r.ymin) * 1.05
    scale = h / span  # pixels per metre (orthographic fovy is the view height in metres)
    cx, cy = (r.xmin + r.xmax) / 2, (r.ymin + r.ymax) / 2

    def px(x: float, y: float) -> tuple[int, int]:
        return round(w / 2 + (x - cx) * scale), round(h / 2 - (y - cy) * scale)

    out = img.copy()
    wm = known_map(world)

    def pose(p_x: float, p_y: float, yaw: float, colour: tuple[int, int, int], label: str) -> None:
        c = px(p_x, p_y)
        tip = px(p_x + 0.35 * math.cos(yaw), p_y + 0.35 * math.sin(yaw))
        cv2.circle(out, c, 7, colour, -1, cv2.LINE_AA)
        cv2.arrowedLine(out, c, tip, colour, 2, cv2.LINE_AA, tipLength=0.3)
        cv2.putText(out, label, (c[0] + 9, c[1] - 9), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                    (20, 20, 20), 1, cv2.LINE_AA)

    pose(wm.start.x, wm.start.y, wm.start.yaw, (40, 170, 60), "start")
    pose(wm.goal.x, wm.goal.y, wm.goal.yaw, (40, 90, 200), "goal")
    for i, shelf in enumerate(wm.shelves):
        st = shelf.stand
        pose(st.x, st.y, st.yaw, (220, 160, 20), f"{i + 1}: {shelf.name}")
    for lm in wm.landmarks:
        cv2.drawMarker(out, px(lm.x, lm.y), (160, 40, 160), cv2.MARKER_DIAMOND, 14, 2)
    for o in world.obstacles:
        if o.hidden:
            c, s = math.cos(o.yaw), math.sin(o.yaw)
            pts = [px(o.x + c * dx * o.half_x - s * dy * o.half_y,
                      o.y + s * dx * o.half_x + c * dy * o.half_y)
                   for dx, dy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
            cv2.polylines(out, [np.array(pts, np.int32)], True, (210, 40, 40), 2, cv2.LINE_AA)
            cv2.putText(out, f"hidden: {o.name}", (pts[0][0] + 4, pts[0][1]),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.45, (210, 40, 40), 1, cv2.LINE_AA)
    return out


def _save(path: Path, img: Image) -> Path:
    if not cv2.imwrite(str(path), cv2.cvtColor(img, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {path}")
    return path


def write_snapshots(world_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write ``overview.png``, ``topdown.png``, ``hand_camera.png`` and ``base_camera.png`` of
    the world in ``world_path`` into ``out_dir`` (created if needed); return their paths.

    Raises:
        SpecError: the world file is bad (located).
        OSError: a file could not be written.
    """
    world = load_world(world_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = MujocoRobot(world, seed=0, faults=WorldFaults.ideal())
    try:
        pose_for_snapshots(robot)
        m = robot.model
        sensor_samples = int(m.vis.quality.offsamples)
        m.vis.quality.offsamples = 4  # read when a rendering context is made
        m.vis.quality.numquads = 4
        nice = CameraRenderer(m, 1280, 960, quality=True)
        m.vis.quality.offsamples = sensor_samples
        paths = [_save(out / "overview.png", nice.render(robot.data, "overview"))]
        top = nice.render(robot.data, "topdown")
        paths.append(_save(out / "topdown.png", _topdown_overlay(top, world)))
        nice.close()
        for cam in ("hand", "base"):
            frame = robot.camera_image(cam)
            if frame is None:  # an ideal plan has no dropouts
                raise RuntimeError(f"{cam} camera delivered no frame")
            big = np.asarray(cv2.resize(frame.pixels, (640, 480),
                                        interpolation=cv2.INTER_NEAREST), dtype=np.uint8)
            paths.append(_save(out / f"{cam}_camera.png", big))
        return paths
    finally:
        robot.close()


def open_viewer(world_path: str | Path) -> None:
    """Open MuJoCo's passive viewer on the world (needs a display); returns when it closes.

    Raises:
        MissionError: no display is available.
    """
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise MissionError("no display for the viewer: write snapshots with --out DIR instead")
    import mujoco.viewer

    robot = MujocoRobot(load_world(world_path), seed=0)
    with mujoco.viewer.launch_passive(robot.model, robot.data) as viewer:
        while viewer.is_running():
            t0 = time.monotonic()
            robot.step(0.02)
            viewer.sync()
            time.sleep(max(0.0, 0.02 - (time.monotonic() - t0)))

