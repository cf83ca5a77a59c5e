"""The pictures of a simulated mission run: map, hand-camera frames, recording.

:func:`write_run_media` writes, into a run directory, what :mod:`reports.run_report` links:

- ``map.png`` — the RGVG the robot planned on (with the obstacles it saw added, orange), every
  MOVE_TO leg's planned path (red) and the path the base really drove (green, true pose, with
  arrows for its direction), labelled: start, goal, shelves, landmarks, the order in which the
  MOVE_TO legs ended (1, 2, …), a 1 m scale bar, north and a legend;
- ``template.png`` — the catalogue image SEARCH matched against, and ``hand_<step>_<shelf>.png``
  — for every SEARCH run the rectified hand-camera frame with the best detection, its box
  drawn (green when found, red when rejected) with the score;
- ``run.mp4`` — H.264: the follow camera (the robot always in view) beside the fixed overview,
  one frame every ``record_every`` simulated seconds played at ``fps``, with the step, row,
  primitive and simulated time printed on every frame; or none when the run was not recorded.

Returns the captions and relative paths, and the timing the report's scrubber needs (which
video time shows which simulated time, where each step starts, the robot's path in map
pixels): :class:`RunMedia`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from backends.mujoco_mission import SearchLook, SimMission, StepMeasure
from primitives.navigation.map_picture import draw_map
from primitives.world_map import Pose2D, WorldMap
from sim.recording import write_frames
from sim.run_recording import RecordedFrame

__all__ = ["MAP_MARGIN_M", "MAP_PX_PER_M", "RunMedia", "StepMark", "compose_frame",
           "marks_from_measures", "write_run_media"]

#: The map picture's scale and margin (what :func:`primitives.navigation.map_picture.draw_map`
#: is given), so the report can put the robot on it.
MAP_PX_PER_M = 80.0
MAP_MARGIN_M = 0.3
_BANNER = 28
_FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True, slots=True)
class RunMedia:
    pictures: tuple[tuple[str, str], ...]
    frames: tuple[tuple[str, str], ...]
    video: str | None
    #: for the report's scrubber: ``fps``, ``frame_times`` (simulated time of each video frame),
    #: ``map`` (the map picture, its size and its transform from metres to pixels), ``poses``
    #: ([t, x, y, yaw] of the true base)
    timing: dict[str, Any]


@dataclass(frozen=True, slots=True)
class StepMark:
    """One executed step as the recording's banner names it: the trace's step index, its row,
    primitive and parameter, and when it started and ended (simulated seconds)."""

    index: int
    row: int
    label: str
    start: float
    end: float


def marks_from_measures(measures: Sequence[StepMeasure]) -> list[StepMark]:
    """Banner marks from the simulator's own measures (when no trace is at hand: numbered
    from 1, the executor's START being step 0)."""
    return [StepMark(m.index + 1, m.row, m.primitive + (f"({m.param})" if m.param else ""),
                     m.sim_start, m.sim_start + m.sim_seconds) for m in measures]


def _banner(marks: Sequence[StepMark], t: float) -> str:
    cur = None
    for m in marks:
        if m.start <= t + 1e-9 and (m.end > m.start or cur is None or cur.end <= t):
            cur = m
    where = "before the first step" if cur is None else (
        f"step {cur.index}   row {cur.row} {cur.label}")
    return f"{where}   t = {t:5.1f} s"


def compose_frame(frame: RecordedFrame, banner: str) -> npt.NDArray[np.uint8]:
    """The follow view beside the overview, under a banner line (RGB, even size)."""
    body = np.hstack([frame.follow, frame.overview])
    h, w = body.shape[:2]
    for x, name in ((0, "follow camera"), (frame.follow.shape[1], "overview camera")):
        cv2.putText(body, name, (x + 6, h - 8), _FONT, 0.45, (255, 255, 255), 2, cv2.LINE_AA)
    top = np.full((_BANNER, w, 3), 250, np.uint8)
    cv2.putText(top, banner, (8, 20), _FONT, 0.55, (20, 20, 20), 1, cv2.LINE_AA)
    out = np.vstack([top, body])
    return out[: out.shape[0] // 2 * 2, : out.shape[1] // 2 * 2]


def _hand_frame(look: SearchLook, path: Path) -> bool:
    if look.image is None:
        return False
    img = np.ascontiguousarray(look.image).copy()
    colour = (40, 170, 40) if look.found else (40, 40, 220)
    if look.box is not None:
        x, y, w, h = look.box
        cv2.rectangle(img, (x, y), (x + w, y + h), colour, 3)
        cv2.putText(img, f"{look.score:.2f}", (x, max(y - 8, 18)), _FONT,
                    0.8, colour, 2, cv2.LINE_AA)
    small = cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA)
    return bool(cv2.imwrite(str(path), small))


class _MapPx:
    def __init__(self, wm: WorldMap) -> None:
        self.x0, self.y1, self.s = wm.xmin - MAP_MARGIN_M, wm.ymax + MAP_MARGIN_M, MAP_PX_PER_M

    def __call__(self, x: float, y: float) -> tuple[int, int]:
        return round((x - self.x0) * self.s), round((self.y1 - y) * self.s)


def _text(img: npt.NDArray[np.uint8], text: str, at: tuple[int, int],
          colour: tuple[int, int, int] = (20, 20, 20), scale: float = 0.5) -> None:
    cv2.putText(img, text, at, _FONT, scale, (255, 255, 255), 3, cv2.LINE_AA)
    cv2.putText(img, text, at, _FONT, scale, colour, 1, cv2.LINE_AA)


def _label_map(img: npt.NDArray[np.uint8], wm: WorldMap, poses: Sequence[Pose2D],
               legs: Sequence[Pose2D]) -> npt.NDArray[np.uint8]:
    """Places, visiting order, direction, scale bar, north and a legend on the map (BGR)."""
    px = _MapPx(wm)
    for p in poses[5::25]:  # an arrow every 2.5 s of driving shows the direction
        a = px(p.x, p.y)
        b = px(p.x + 0.25 * math.cos(p.yaw), p.y + 0.25 * math.sin(p.yaw))
        cv2.arrowedLine(img, a, b, (40, 120, 40), 2, cv2.LINE_AA, tipLength=0.5)
    places = [("start", wm.start, (40, 170, 60)), ("goal", wm.goal, (200, 90, 40))]
    places += [(s.name, s.stand, (20, 160, 220)) for s in wm.shelves]
    for name, p, colour in places:
        c = px(p.x, p.y)
        cv2.circle(img, c, 7, colour, -1, cv2.LINE_AA)
        _text(img, name, (c[0] + 9, c[1] - 9))
    for lm in wm.landmarks:
        c = px(lm.x, lm.y)
        _text(img, lm.name, (c[0] + 6, c[1] + 16), (160, 40, 160), 0.38)
    for k, p in enumerate(legs, 1):  # where each MOVE_TO leg ended, in order
        c = px(p.x, p.y)
        cv2.circle(img, (c[0] - 14, c[1] + 14), 10, (40, 40, 40), -1, cv2.LINE_AA)
        cv2.putText(img, str(k), (c[0] - 19 if k < 10 else c[0] - 24, c[1] + 19), _FONT, 0.45,
                    (255, 255, 255), 1, cv2.LINE_AA)
    h, w = img.shape[:2]
    strip = np.full((74, w, 3), 255, np.uint8)  # scale bar and legend under the map
    img = np.vstack([img, strip])
    cv2.arrowedLine(img, (w - 20, 46), (w - 20, 14), (0, 0, 0), 2, cv2.LINE_AA, tipLength=0.35)
    _text(img, "N", (w - 40, 30))
    x0, y0 = 12, h + 24
    cv2.rectangle(img, (x0, y0 - 6), (x0 + round(MAP_PX_PER_M), y0), (0, 0, 0), -1)
    _text(img, "1 m", (x0 + round(MAP_PX_PER_M) + 6, y0))
    legend = [((190, 90, 20), "RGVG"), ((40, 40, 220), "planned path"),
              ((40, 160, 40), "driven path (true pose), arrows: direction"),
              ((0, 140, 255), "obstacle seen"), ((160, 40, 160), "landmark"),
              ((40, 40, 40), "n: where MOVE_TO leg n ended")]
    col_w = (w - 150) // 2
    for k, (colour, name) in enumerate(legend):
        lx, ly = 150 + col_w * (k % 2), h + 22 + 21 * (k // 2)
        cv2.line(img, (lx, ly - 4), (lx + 22, ly - 4), colour, 3, cv2.LINE_AA)
        _text(img, name, (lx + 28, ly), scale=0.42)
    return img


def write_run_media(sm: SimMission, out_dir: Path, *, marks: Sequence[StepMark] | None = None,
                    fps: float = 10.0) -> RunMedia:
    """Write the run's pictures into ``out_dir`` (see the module docstring); ``marks`` name
    the steps on the video's banner (default: from the simulator's measures)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    legs = [r for _, r in sm.move_reports]
    paths = [r.path for r in legs if r.path is not None and r.path.ok]
    img = draw_map(sm.move.rgvg, None, sm.io.poses, list(sm.move.seen), MAP_PX_PER_M,
                   extra_paths=paths)
    img = _label_map(img, sm.world_map, sm.io.poses, [r.end for r in legs])
    if not cv2.imwrite(str(out_dir / "map.png"), img):
        raise OSError(f"could not write {out_dir / 'map.png'}")
    pictures = [("map: RGVG (blue), planned paths (red), driven path (green, true pose), "
                 f"obstacles seen (orange: {len(sm.move.seen)})", "map.png")]
    frames = []
    target = getattr(sm.world, "target", None)
    if sm.looks and target:
        from sim.known_map import catalogue_entry

        # what SEARCH matched against: with the appearance gap a photo, not the texture
        entry = catalogue_entry(sm.world, target, sm.robot.faults.appearance, sm.robot.seed)
        if cv2.imwrite(str(out_dir / "template.png"),
                       cv2.cvtColor(np.ascontiguousarray(entry.image), cv2.COLOR_RGB2BGR)):
            frames.append((f"the template: catalogue image of {target}", "template.png"))
    for look in sm.looks:
        name = f"hand_{look.step:02d}_{look.shelf}.png"
        if _hand_frame(look, out_dir / name):
            verdict = "found" if look.found else "no match"
            frames.append((f"SEARCH on {look.shelf} (step {look.step}): {verdict} "
                           f"(best score {look.score:.2f})", name))
    video = None
    marks = list(marks) if marks is not None else marks_from_measures(sm.measures)
    if sm.io.frames:
        composed = [compose_frame(f, _banner(marks, f.time)) for f in sm.io.frames]
        write_frames(composed, out_dir / "run.mp4", fps)
        video = "run.mp4"
    mp = _MapPx(sm.world_map)
    timing: dict[str, Any] = {
        "fps": fps,
        "frame_times": [round(f.time, 3) for f in sm.io.frames],
        "map": {"src": "map.png", "x0": mp.x0, "y1": mp.y1, "px_per_m": mp.s,
                "width": int(img.shape[1]), "height": int(img.shape[0])},
        "poses": [[round(k * 0.1, 2), round(p.x, 3), round(p.y, 3), round(p.yaw, 3)]
                  for k, p in enumerate(sm.io.poses)],
    }
    return RunMedia(tuple(pictures), tuple(frames), video, timing)
