"""The missions shipped with aprim, findable by name (``book_fetch``) as well as by path."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["bundled_missions", "resolve_mission_path"]


def bundled_missions() -> dict[str, Path]:
    """Name → path of every mission in ``spec/missions``."""
    root = resources.files("spec") / "missions"
    return {
        Path(str(p)).stem: Path(str(p))
        for p in root.iterdir()
        if str(p).endswith(".yaml") and not str(p).endswith(".binding.yaml")
    }


def resolve_mission_path(arg: str) -> Path:
    """``arg`` as a path if it exists, else the bundled mission of that name, else ``arg``.

    A path that does not exist is returned unchanged, so that loading it reports the missing
    file with its name.
    """
    path = Path(arg)
    if path.exists():
        return path
    return bundled_missions().get(arg, path)
