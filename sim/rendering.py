"""Headless rendering of a model's cameras (``MUJOCO_GL=egl`` works on the CPU through Mesa).

Sensor cameras render with shadows and reflections off: that is what makes a 320×240 frame
take a few milliseconds instead of ~50. Snapshots for people (``quality=True``) keep them on.
Debug geometry (sites, rangefinder rays) is hidden either way.
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

__all__ = ["CameraRenderer"]


class CameraRenderer:
    """Renders named cameras of one model at one image size; create once, reuse every frame."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int,
                 quality: bool = False) -> None:
        self._renderer = mujoco.Renderer(model, height, width)
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 1 if quality else 0
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 1 if quality else 0
        self._option = mujoco.MjvOption()
        self._option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0
        self._option.sitegroup[:] = 0
        self.width, self.height = width, height

    def render(self, data: mujoco.MjData,
               camera: str | int | mujoco.MjvCamera) -> npt.NDArray[np.uint8]:
        """An RGB frame (H×W×3 uint8) from ``camera`` (a model camera's name or id, or a free
        :class:`mujoco.MjvCamera`) for the current state of ``data``."""
        self._renderer.update_scene(data, camera, self._option)
        # update_scene rebuilds the scene but keeps its flags; make sure of it anyway.
        return np.asarray(self._renderer.render(), dtype=np.uint8).copy()

    def close(self) -> None:
        self._renderer.close()
