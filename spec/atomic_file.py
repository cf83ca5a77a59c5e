"""Files written whole or not at all: a temporary sibling, fsync, rename.

The one atomic writer (git's lock files, SQLite's commit): every single file aprim writes —
a trace, a report page, a video, a ``--out FILE`` — goes through :func:`atomic_path`. It
lives in ``spec/`` because every layer may import ``spec`` and this module imports nothing.

``atomic_path(target)`` yields a temporary sibling (same folder, so the rename is atomic; same
suffix, so a writer that picks its format by suffix still works). When the block ends
normally the file gets the mode a plain ``open()`` would give it (the umask; ``mkstemp``
makes 0600), is synced to disk and renamed onto ``target``; on any exception
(``KeyboardInterrupt`` included) it is removed and ``target`` is left as it was.

Example::

    with atomic_path("out/run.mp4") as tmp:
        encode_video(frames, tmp)
    write_text_atomic("out/trace.jsonl", text)
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "current_umask", "write_bytes_atomic", "write_text_atomic"]


def current_umask() -> int:
    """The process umask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _sync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(target: str | os.PathLike[str], *,
                rename_error: Callable[[OSError], BaseException] | None = None
                ) -> Iterator[Path]:
    """Yield a temporary sibling of ``target`` to write; rename it onto ``target`` when the
    block ends normally, remove it otherwise. The folder must exist.

    ``rename_error`` turns an :class:`OSError` of the final rename into the exception to raise
    (e.g. a located error naming the user's path rather than the temporary file).
    """
    path = Path(target)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _sync(tmp)
        os.chmod(tmp, 0o666 & ~current_umask())
        try:
            os.replace(tmp, path)
        except OSError as exc:
            if rename_error is None:
                raise
            raise rename_error(exc) from None
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes_atomic(target: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``target`` atomically (:func:`atomic_path`)."""
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)


def write_text_atomic(target: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``target`` atomically (:func:`atomic_path`)."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
