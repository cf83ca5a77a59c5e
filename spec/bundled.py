"""The missions shipped with aprim, findable by name (``book_fetch``) as well as by path."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["bundled_missions", "is_bare_name", "resolve_mission_path"]


def bundled_missions() -> dict[str, Path]:
    """Name → path of every mission in ``spec/missions``."""
    root = resources.files("spec") / "missions"
    return {
        Path(str(p)).stem: Path(str(p))
        for p in root.iterdir()
        if str(p).endswith(".yaml") and not str(p).endswith(".binding.yaml")
    }


def resolve_mission_path(arg: str) -> Path:
    """The bundled mission ``arg`` names, else ``arg`` as a path.

    A bare bundled name (``book_fetch``: no folder, no suffix) always means the bundled
    mission, even when the working directory holds a file of that name (write
    ``./book_fetch`` for the file), so a stray file cannot silently replace it. A path that
    does not exist is returned unchanged, so that loading it reports the missing file by name.
    """
    path = Path(arg)
    bundled = bundled_missions()
    if arg in bundled and is_bare_name(arg):
        return bundled[arg]
    if path.exists():
        return path
    return bundled.get(arg, path)


def is_bare_name(arg: str) -> bool:
    """True for ``book_fetch``, false for ``./book_fetch``, ``dir/x`` and ``x.yaml``."""
    return "/" not in arg and "\\" not in arg and "." not in arg
