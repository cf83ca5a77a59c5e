"""Headless rendering of a model's cameras (``MUJOCO_GL=egl`` works on the CPU through Mesa).

Sensor cameras render with shadows and reflections off: that is what makes a 320×240 frame
take a few milliseconds instead of ~50. Snapshots for people (``quality=True``) keep them on.
Debug geometry (sites, rangefinder rays) is hidden either way.

Without shadows and reflections a geom wholly outside the camera's view frustum puts nothing
in the frame, but Mesa still pays for drawing it (about 40 % of a base-camera frame in the
office world, where most of the 141 geoms are behind or beside the camera). Sensor renderers
therefore leave out every geom whose bounding sphere lies wholly outside the frustum: the
frame is the same, pixel for pixel (``tests/sim/test_rendering_and_recording.py``).
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

__all__ = ["CameraRenderer"]

_CULLED_GROUP = 5  # a geom group the renderers' options hide; culled geoms sit there briefly


class CameraRenderer:
    """Renders named cameras of one model at one image size; create once, reuse every frame."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int,
                 quality: bool = False, cull: bool = True) -> None:
        self._renderer = mujoco.Renderer(model, height, width)
        self._model = model
        self.quality = quality
        self.cull = cull and not quality  # shadows and reflections see what the camera does not
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 1 if quality else 0
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 1 if quality else 0
        self._option = mujoco.MjvOption()
        self._option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0
        self._option.sitegroup[:] = 0
        self._option.geomgroup[_CULLED_GROUP] = 0
        self._rbound = np.where(model.geom_rbound > 0.0, model.geom_rbound, np.inf)
        self.width, self.height = width, height

    def render(self, data: mujoco.MjData,
               camera: str | int | mujoco.MjvCamera) -> npt.NDArray[np.uint8]:
        """An RGB frame (H×W×3 uint8) from ``camera`` (a model camera's name or id, or a free
        :class:`mujoco.MjvCamera`) for the current state of ``data``."""
        r = self._renderer
        r.update_scene(data, camera, self._option)
        if self.cull:
            out = self._outside_view(data)
            if out.any():  # the scene again, without the geoms the camera cannot see
                groups = self._model.geom_group
                saved = groups[out].copy()
                groups[out] = _CULLED_GROUP
                try:
                    r.update_scene(data, camera, self._option)
                finally:
                    groups[out] = saved
        # update_scene rebuilds the scene but keeps its flags; make sure of it anyway.
        return np.asarray(r.render(), dtype=np.uint8).copy()

    def _outside_view(self, data: mujoco.MjData) -> npt.NDArray[np.bool_]:
        """Model geoms whose bounding sphere is wholly outside the scene camera's frustum (the
        one ``mjr_render`` sets up: its vertical extent, the viewport's aspect); none for an
        orthographic or distorted camera. Planes (no bound) are always kept."""
        eyes = self._renderer.scene.camera  # mono: mjr_render draws from the eyes' average
        cam = mujoco.mjv_averageCamera(eyes[0], eyes[1])
        if cam.orthographic or np.any(np.asarray(cam.distortion) != 0.0):
            return np.zeros(self._model.ngeom, bool)
        fwd = np.asarray(cam.forward, np.float64)
        up = np.asarray(cam.up, np.float64)
        near = float(cam.frustum_near)
        top, bottom, centre = float(cam.frustum_top), float(cam.frustum_bottom), \
            float(cam.frustum_center)
        half = max(float(cam.frustum_width),
                   0.5 * self.width / self.height * (top - bottom))
        # Outward normals of the four side planes (through the eye) in camera axes (right, up,
        # forward), then in the world: a point is outside a plane by n·(p - eye).
        a, b, t, u = (centre + half) / near, (centre - half) / near, top / near, bottom / near
        normals = np.array([[1.0, 0.0, -a], [-1.0, 0.0, b], [0.0, 1.0, -t], [0.0, -1.0, u],
                            [0.0, 0.0, -1.0]])
        normals[:4] /= np.linalg.norm(normals[:4], axis=1, keepdims=True)
        world = normals @ np.stack([np.cross(fwd, up), up, fwd])
        dist = (data.geom_xpos - np.asarray(cam.pos, np.float64)) @ world.T
        dist[:, 4] += near  # the near plane lies ``near`` in front of the eye
        r = self._rbound * 1.01 + 1e-3  # a margin for float rounding: keep, when in doubt
        out: npt.NDArray[np.bool_] = np.asarray((dist > r[:, None]).any(axis=1))
        return out

    def close(self) -> None:
        self._renderer.close()
