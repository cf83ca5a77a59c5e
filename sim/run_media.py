"""The pictures of a simulated mission run: map, hand-camera frames, recording.

:func:`write_run_media` writes, into a run directory, what :mod:`planner.run_report` links:

- ``map.png`` — the RGVG the robot planned on (with the obstacles it saw added, orange), every
  MOVE_TO leg's planned path (red) and the path the base really drove (green, true pose);
- ``hand_<step>_<shelf>.png`` — for every SEARCH run the rectified hand-camera frame with the
  best detection, its box drawn (green when found, red when rejected) with the score;
- ``run.gif`` — the overview camera, one frame every ``record_every`` simulated seconds
  (played at ``fps``), or none when the run was not recorded.

Returns the captions and relative paths (:class:`RunMedia`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from backends.mujoco_mission import SearchLook, SimMission
from primitives.navigation.map_picture import render_map_png
from sim.recording import write_frames

__all__ = ["RunMedia", "write_run_media"]


@dataclass(frozen=True, slots=True)
class RunMedia:
    pictures: tuple[tuple[str, str], ...]
    frames: tuple[tuple[str, str], ...]
    video: str | None


def _hand_frame(look: SearchLook, path: Path) -> bool:
    if look.image is None:
        return False
    img = np.ascontiguousarray(look.image).copy()
    colour = (40, 170, 40) if look.found else (40, 40, 220)
    if look.box is not None:
        x, y, w, h = look.box
        cv2.rectangle(img, (x, y), (x + w, y + h), colour, 3)
        cv2.putText(img, f"{look.score:.2f}", (x, max(y - 8, 18)), cv2.FONT_HERSHEY_SIMPLEX,
                    0.8, colour, 2, cv2.LINE_AA)
    small = cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA)
    return bool(cv2.imwrite(str(path), small))


def write_run_media(sm: SimMission, out_dir: Path, *, fps: float = 10.0) -> RunMedia:
    """Write the run's pictures into ``out_dir`` (see the module docstring)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    legs = [r for _, r in sm.move_reports]
    paths = [r.path for r in legs if r.path is not None and r.path.ok]
    render_map_png(sm.move.rgvg, None, sm.io.poses, list(sm.move.seen), out_dir / "map.png",
                   extra_paths=paths)
    pictures = [("map: RGVG (blue), planned paths (red), driven path (green, true pose), "
                 f"obstacles seen (orange: {len(sm.move.seen)})", "map.png")]
    frames = []
    for look in sm.looks:
        name = f"hand_{look.step:02d}_{look.shelf}.png"
        if _hand_frame(look, out_dir / name):
            verdict = "found" if look.found else "no match"
            frames.append((f"SEARCH on {look.shelf} (primitive run {look.step}): {verdict} "
                           f"(best score {look.score:.2f})", name))
    video = None
    if sm.io.frames:
        write_frames([f for _, f in sm.io.frames], out_dir / "run.gif", fps)
        video = "run.gif"
    return RunMedia(tuple(pictures), tuple(frames), video)
