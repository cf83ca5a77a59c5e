"""Pick MuJoCo's rendering backend when the user did not: ``aprim run`` from a plain shell.

MuJoCo renders through GLFW (needs a display) unless ``MUJOCO_GL`` says ``egl`` or ``osmesa``.
The Makefile sets ``MUJOCO_GL=egl``; a user's own shell usually sets nothing, and without a
display that died in a ``mujoco.FatalError`` traceback. Rule: a ``MUJOCO_GL`` the user set is
kept; with a display (``DISPLAY`` / ``WAYLAND_DISPLAY``) nothing is set; otherwise ``egl`` if
libEGL is installed, else ``osmesa`` if libOSMesa is, else nothing (and a render error then
says in one line what to set, see :func:`render_hint`).
"""

from __future__ import annotations

import ctypes.util
from collections.abc import Callable, MutableMapping

__all__ = ["choose_gl_backend", "render_hint"]


def choose_gl_backend(environ: MutableMapping[str, str],
                      find: Callable[[str], str | None] = ctypes.util.find_library
                      ) -> str | None:
    """Set ``MUJOCO_GL`` in ``environ`` when it is unset and there is no display; return the
    backend chosen (None: left as it was)."""
    if environ.get("MUJOCO_GL") or environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    for backend, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if find(lib):
            environ["MUJOCO_GL"] = backend
            environ.setdefault("PYOPENGL_PLATFORM", backend)
            return backend
    return None


def render_hint(exc: BaseException) -> str:
    """One line for a MuJoCo rendering failure."""
    first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return (f"aprim: error: MuJoCo could not open a renderer ({first}); without a display set "
            "MUJOCO_GL=egl (or osmesa) and install libEGL (or libOSMesa)")
