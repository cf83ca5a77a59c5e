"""Record a run's frames and write them as a video or an animated GIF.

``.mp4`` (H.264) and ``.webm`` (VP9) are encoded by the ffmpeg that the ``imageio-ffmpeg``
wheel ships, so every browser plays them; ``.avi`` (MJPG) and ``.gif`` by OpenCV. Every file is
written to a temporary sibling and renamed into place.

    rec = FrameRecorder(robot.model, "overview", 640, 480)
    for _ in range(100):
        robot.step(0.1)
        rec.capture(robot.data)
    rec.save(Path("run.mp4"), fps=10)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import mujoco
import numpy as np
import numpy.typing as npt

from sim.rendering import CameraRenderer
from spec.atomic_file import atomic_path

__all__ = ["FrameRecorder", "write_frames"]

Frame = npt.NDArray[np.uint8]
_CODECS = {".avi": "MJPG"}
#: ffmpeg settings per suffix: a keyframe every ``_GOP`` frames so that a report can seek to any
#: step quickly; ``yuv420p`` (what browsers decode) needs even frame sizes.
_GOP = 10
_FFMPEG: dict[str, tuple[str, list[str]]] = {
    ".mp4": ("libx264", ["-preset", "veryfast", "-crf", "28", "-movflags", "+faststart",
                         "-g", str(_GOP)]),
    ".webm": ("libvpx-vp9", ["-deadline", "realtime", "-cpu-used", "8", "-b:v", "0",
                             "-crf", "40", "-g", str(_GOP)]),
}


def _ffmpeg(frames: Sequence[Frame], path: Path, fps: float) -> None:
    import imageio_ffmpeg

    h, w = frames[0].shape[:2]
    codec, params = _FFMPEG[path.suffix.lower()]
    writer = imageio_ffmpeg.write_frames(str(path), (w, h), fps=fps, codec=codec,
                                         pix_fmt_out="yuv420p", output_params=params,
                                         macro_block_size=2, ffmpeg_log_level="error")
    writer.send(None)
    try:
        for f in frames:
            writer.send(np.ascontiguousarray(f))
    finally:
        writer.close()


def write_frames(frames: Sequence[Frame], path: Path, fps: float) -> Path:
    """Write RGB frames to ``path`` atomically; the suffix picks the format (.mp4, .webm,
    .avi or .gif). Frames for .mp4/.webm must have even sizes.

    Raises:
        ValueError: no frames, frames of different sizes, or an unknown suffix.
        OSError: the encoder could not write the file.
    """
    if not frames:
        raise ValueError("no frames to write")
    h, w = frames[0].shape[:2]
    if any(f.shape[:2] != (h, w) for f in frames):
        raise ValueError("all frames must have the same size")
    suffix = path.suffix.lower()
    if suffix not in (*_CODECS, *_FFMPEG, ".gif"):
        raise ValueError(f"unknown video format {suffix!r}; use .mp4, .webm, .avi or .gif")
    if suffix in _FFMPEG and (h % 2 or w % 2):
        raise ValueError(f"{suffix} needs even frame sizes, got {w}x{h}")
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        _write(frames, tmp, suffix, fps, (w, h))
    return path


def _write(frames: Sequence[Frame], path: Path, suffix: str, fps: float,
           size: tuple[int, int]) -> None:
    if suffix in _FFMPEG:
        try:
            _ffmpeg(frames, path, fps)
        except (RuntimeError, OSError) as e:
            raise OSError(f"ffmpeg could not write {path}: {e}") from e
        return
    if suffix == ".gif":
        anim = cv2.Animation()
        anim.frames = [cv2.cvtColor(f, cv2.COLOR_RGB2BGR) for f in frames]
        anim.durations = [max(1, round(1000.0 / fps))] * len(frames)
        if not cv2.imwriteanimation(str(path), anim):
            raise OSError(f"OpenCV could not write {path}")
        return
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*_CODECS[suffix]), fps, size)
    if not writer.isOpened():
        raise OSError(f"OpenCV could not open {path} for writing")
    try:
        for f in frames:
            writer.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
    finally:
        writer.release()


class FrameRecorder:
    """Collects frames from one camera of a model (a world camera or a robot camera)."""

    def __init__(self, model: mujoco.MjModel, camera: str, width: int = 640, height: int = 480,
                 quality: bool = False) -> None:
        self._renderer = CameraRenderer(model, width, height, quality=quality)
        self._camera = camera
        self.frames: list[Frame] = []

    def capture(self, data: mujoco.MjData) -> None:
        self.frames.append(self._renderer.render(data, self._camera))

    def save(self, path: Path, fps: float = 10.0) -> Path:
        return write_frames(self.frames, path, fps)

    def close(self) -> None:
        self._renderer.close()
