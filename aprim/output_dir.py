"""Every ``--out DIR``: never delete or replace what aprim did not write, never half-written.

A command that writes a directory first *claims* it (:func:`claim_output_dir`, nothing is
written, every problem is a located :class:`SpecError`), then writes into a temporary sibling
(:func:`staged_output`) that is renamed into place only when everything is written. An
interrupted or failed command leaves the target as it was (the sibling is removed).

The directories aprim writes carry a manifest, ``.aprim-output.json``, listing the files it
wrote. Only such a directory, holding nothing but what its manifest lists, is replaced whole;
an empty directory is filled; any other existing directory is refused unless ``--force``, and
with ``--force`` aprim's files are moved into it one by one, leaving every other file alone
(and no manifest is written, so a later run will not treat the user's directory as its own).
Modes follow the umask, as they would for ``mkdir`` and ``cp``.

Example::

    target = claim_output_dir("out/cert", force=False)
    with staged_output(target) as tmp:
        (tmp / "report.json").write_text("{}")
    # out/cert now holds report.json and .aprim-output.json
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import secrets
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import cast

from spec.atomic_file import atomic_path, current_umask
from spec.errors import Location, SpecError

__all__ = ["MANIFEST", "OutputFile", "OutputMode", "OutputTarget", "claim_output_dir",
           "claim_output_file", "current_umask", "is_aprim_output", "staged_file",
           "staged_output"]

MANIFEST = ".aprim-output.json"
_MANIFEST_FORMAT = "aprim-output/1"
_ARGS = Location("<arguments>")


class OutputMode(str, Enum):
    NEW = "new"          # nothing there: rename the staged directory into place
    EMPTY = "empty"      # an empty directory: move the staged files in
    OURS = "ours"        # an aprim output directory: replace it whole
    MERGE = "merge"      # --force on a directory of someone else's: add our files, keep theirs


@dataclass(frozen=True, slots=True)
class OutputTarget:
    path: Path           # where the output ends up (a symlink's target, resolved)
    given: str           # as the user wrote it, for messages
    mode: OutputMode
    force: bool
    flag: str


def _manifest_files(path: Path) -> set[str] | None:
    """The files listed by ``path``'s manifest, or None when it is not an aprim directory."""
    try:
        with (path / MANIFEST).open("rb") as fh:
            raw = fh.read(4 * 1024 * 1024 + 1)
        doc = json.loads(raw.decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(doc, dict) or doc.get("format") != _MANIFEST_FORMAT:
        return None
    files = doc.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return set(files)


def _tree(path: Path) -> set[str]:
    """Every file and directory under ``path``, as relative POSIX paths (the manifest's own
    name excluded)."""
    out: set[str] = set()
    for root, dirs, files in os.walk(path):
        rel = Path(root).relative_to(path)
        for name in [*dirs, *files]:
            out.add((rel / name).as_posix())
    out.discard(MANIFEST)
    return out


def is_aprim_output(path: Path) -> bool:
    """True when ``path`` is a directory aprim wrote and holds nothing its manifest omits."""
    listed = _manifest_files(path)
    return listed is not None and _tree(path) <= listed


def _mode_of(path: Path, force: bool, given: str, flag: str) -> OutputMode:
    if not path.exists():
        return OutputMode.NEW
    if not path.is_dir():
        raise SpecError(_ARGS, flag, f"{given} exists and is not a directory")
    try:
        empty = next(path.iterdir(), None) is None
    except OSError as exc:
        raise SpecError(_ARGS, flag, f"{given}: cannot list: {exc.strerror or exc}") from None
    if empty:
        return OutputMode.EMPTY
    if is_aprim_output(path):
        return OutputMode.OURS
    if force:
        return OutputMode.MERGE
    older = _older_output(path)
    if older is not None:
        raise SpecError(_ARGS, flag, f"{given} looks like the output of an older aprim ({older} "
                        f"but no {MANIFEST}); aprim replaces only directories it marked as its "
                        "own: move or remove it, or choose another directory")
    raise SpecError(_ARGS, flag, f"{given} holds files aprim did not write; choose another "
                    "directory, or pass --force to add aprim's files to it (others are kept)")


#: files every aprim output directory has held, before the manifest existed
_OLDER_MARKERS = ("run.json", "report.json", "campaign.json", "trace.jsonl")


def _older_output(path: Path) -> str | None:
    """The file that makes ``path`` look like an older aprim's output (written before the
    manifest), or None. Only a message depends on it: without a manifest nothing is replaced,
    since a user's directory may look the same."""
    if (path / MANIFEST).exists():
        return None
    for name in _OLDER_MARKERS:
        if (path / name).is_file():
            return name
    return None


def claim_output_dir(out: str | os.PathLike[str], *, force: bool = False,
                     flag: str = "--out") -> OutputTarget:
    """Check that ``out`` may be written; nothing is written. Raises a located SpecError."""
    given = os.fspath(out)
    if not given.strip():
        raise SpecError(_ARGS, flag, "an empty path")
    path = Path(given)
    if path.is_symlink():
        if not path.exists():
            raise SpecError(_ARGS, flag, f"{given} is a dangling symbolic link")
    path = path.resolve()
    if path.parent == path:
        raise SpecError(_ARGS, flag, f"{given} is the file system's root")
    parent = path.parent
    while not parent.exists() and parent.parent != parent:
        parent = parent.parent
    if not parent.is_dir():
        raise SpecError(_ARGS, flag, f"{parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK) and not path.is_dir():
        raise SpecError(_ARGS, flag, f"{parent} is not writable")
    return OutputTarget(path, given, _mode_of(path, force, given, flag), force, flag)


def _write_manifest(tmp: Path) -> None:
    files = sorted(_tree(tmp))
    doc = {"format": _MANIFEST_FORMAT, "files": files}
    (tmp / MANIFEST).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")


class _AppearedMeanwhile(Exception):
    """A path that was free when checked is taken when aprim's file is moved there."""

    def __init__(self, path: Path) -> None:
        super().__init__(str(path))
        self.path = path


def _libc_renameat2() -> Callable[[int, bytes, int, bytes, int], int] | None:
    try:
        f = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):  # not Linux/glibc: no such call
        return None
    f.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    f.restype = ctypes.c_int
    return cast(Callable[[int, bytes, int, bytes, int], int], f)


_RENAMEAT2 = _libc_renameat2()
_AT_FDCWD, _RENAME_NOREPLACE = -100, 1


def _rename_no_replace(src: Path, dst: Path) -> None:
    """Rename the directory ``src`` to ``dst`` only if nothing is at ``dst``, in one step.

    ``os.rename`` of a directory silently replaces an *empty* directory at ``dst`` (one a
    user may have made in the same instant). ``renameat2(RENAME_NOREPLACE)`` refuses any
    existing name (:class:`FileExistsError`). Where the call or the filesystem lacks it
    (not Linux, an old kernel, some network filesystems), ``os.rename`` is the fallback: it
    still never replaces a file or a directory that holds anything.
    """
    if _RENAMEAT2 is not None:
        if _RENAMEAT2(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst),
                      _RENAME_NOREPLACE) == 0:
            return
        err = ctypes.get_errno()
        if err not in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP):
            raise OSError(err, os.strerror(err), str(dst))
    os.rename(src, dst)


def _move_no_clobber(entry: Path, target: Path) -> None:
    """Move the file ``entry`` to ``target`` only if nothing is there, in one step.

    A hard link is made where nothing is (the kernel refuses an existing name: no window
    between the check and the move), then the staged name is dropped. On a filesystem
    without hard links, an empty file is created there exclusively (refused just the same if
    the name is taken) and aprim's file renamed onto that placeholder, which is its own.
    """
    try:
        os.link(entry, target, follow_symlinks=False)
    except FileExistsError:
        raise _AppearedMeanwhile(target) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK,
                             errno.ENOSYS):
            raise
        try:
            os.close(os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        except FileExistsError:
            raise _AppearedMeanwhile(target) from None
        os.replace(entry, target)
        return
    entry.unlink()


#: a step of :func:`_merge_into`: where, and for a moved file where from and its identity
#: (device, inode); a made directory has no source
_Step = tuple[Path, Path | None, tuple[int, int] | None]


def _merge_into(src: Path, dst: Path, done: list[_Step]) -> None:
    """Move every entry of ``src`` into ``dst``, never replacing anything there.

    ``done`` records each step so that :func:`_undo` can take them back if a name is found
    taken.
    """
    for entry in sorted(src.iterdir()):
        target = dst / entry.name
        if entry.is_dir() and not entry.is_symlink():
            if not (target.is_dir() and not target.is_symlink()):
                if target.exists() or target.is_symlink():
                    raise SpecError(_ARGS, "--out", f"{target} is in the way (not a directory)")
                try:
                    target.mkdir()
                    done.append((target, None, None))
                except FileExistsError:
                    if not target.is_dir() or target.is_symlink():
                        raise _AppearedMeanwhile(target) from None
            _merge_into(entry, target, done)
            continue
        if target.is_dir() and not target.is_symlink():
            raise SpecError(_ARGS, "--out", f"{target} is a directory, aprim writes a file there")
        st = entry.lstat()
        _move_no_clobber(entry, target)
        done.append((target, entry, (st.st_dev, st.st_ino)))


def _undo(done: list[_Step]) -> None:
    """Take back the moves of :func:`_merge_into`, latest first (best effort): a file only
    while it is still the one aprim moved there (same device and inode), a directory only
    while it is empty (``rmdir``), so nothing a user put there meanwhile is taken."""
    for where, source, identity in reversed(done):
        try:
            if source is None:
                where.rmdir()
                continue
            st = where.lstat()
            if (st.st_dev, st.st_ino) != identity:
                continue
            source.parent.mkdir(parents=True, exist_ok=True)
            os.rename(where, source)
        except OSError:
            pass


def _merge_all(tmp: Path, target: OutputTarget) -> None:
    """Move the staged files into the existing directory; all of them or none."""
    done: list[_Step] = []
    try:
        _merge_into(tmp, target.path, done)
    except BaseException as exc:
        _undo(done)
        if isinstance(exc, _AppearedMeanwhile):
            raise SpecError(_ARGS, target.flag, f"{exc.path} appeared while aprim wrote "
                            f"{target.given} and aprim did not write it; nothing was written "
                            "(choose another directory)") from None
        raise
    shutil.rmtree(tmp, ignore_errors=True)


def _first_clash(src: Path, dst: Path) -> Path | None:
    """The first path under ``dst`` that moving ``src`` in would replace (a file or link that
    is already there), or None."""
    for entry in sorted(src.iterdir()):
        there = dst / entry.name
        if entry.is_dir() and not entry.is_symlink() and there.is_dir() \
                and not there.is_symlink():
            clash = _first_clash(entry, there)
            if clash is not None:
                return clash
        elif there.exists() or there.is_symlink():
            return there
    return None


def _publish(tmp: Path, target: OutputTarget) -> None:
    path = target.path
    for _attempt in range(8):  # another aprim may be publishing to the same place
        mode = _mode_of(path, target.force, target.given, target.flag)
        if mode is OutputMode.NEW:
            _write_manifest(tmp)
            try:
                _rename_no_replace(tmp, path)
                return
            except OSError as exc:
                # taken meanwhile (a directory with files, or a file): look again, refuse it
                if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.EISDIR,
                                     errno.ENOTDIR):
                    raise
                continue
        if mode is OutputMode.EMPTY:
            _write_manifest(tmp)
            _merge_all(tmp, target)
            return
        if mode is OutputMode.MERGE:
            (tmp / MANIFEST).unlink(missing_ok=True)
            clash = _first_clash(tmp, path)  # --force adds files; it never replaces a user's
            if clash is not None:
                older = _older_output(path)
                if older is not None:
                    raise SpecError(_ARGS, target.flag, f"{clash} is already there and aprim "
                                    f"cannot tell it wrote it ({target.given} looks like the "
                                    f"output of an older aprim, with no {MANIFEST}); nothing "
                                    "was written: move or remove it, or choose another "
                                    "directory")
                raise SpecError(_ARGS, target.flag, f"{clash} is already there and aprim did "
                                "not write it; nothing was written (choose another directory)")
            _merge_all(tmp, target)
            return
        # ours: set the old one aside under a fresh name, put ours in place, remove the old
        _write_manifest(tmp)
        backup = path.with_name(f".{path.name}.old-{secrets.token_hex(6)}")
        try:
            os.rename(path, backup)
        except FileNotFoundError:
            continue
        try:
            _rename_no_replace(tmp, path)
        except OSError:
            try:
                _rename_no_replace(backup, path)
            except OSError:  # a directory of the user's took the name meanwhile: keep both
                print(f"aprim: its previous output {target.given} is kept as {backup}",
                      file=sys.stderr)
            continue
        if is_aprim_output(backup):  # still only ours: a file added meanwhile is kept
            shutil.rmtree(backup, ignore_errors=True)
        else:
            print(f"aprim: {backup} holds files added while aprim wrote {target.given}; "
                  "it was kept", file=sys.stderr)
        return
    raise SpecError(_ARGS, target.flag, f"{target.given} kept changing while aprim wrote it")


@contextmanager
def staged_output(target: OutputTarget) -> Iterator[Path]:
    """Yield a temporary sibling of ``target.path`` to write into; publish it on success.

    On any exception (KeyboardInterrupt included) the sibling is removed and the target is
    left as it was.
    """
    target.path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.path.name}.", suffix=".partial",
                                dir=target.path.parent))
    try:
        os.chmod(tmp, 0o777 & ~current_umask())
        yield tmp
        _publish(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


# ------------------------------------------------------------------ single files (--out FILE)


@dataclass(frozen=True, slots=True)
class OutputFile:
    path: Path           # the file to write (a symlink's target, resolved)
    given: str
    flag: str


def claim_output_file(out: str | os.PathLike[str], *, flag: str = "--out",
                      suffix: str | None = None) -> OutputFile:
    """Check that the file ``out`` may be written (nothing is written); a located SpecError
    when it is a directory, has the wrong suffix, or its folder cannot be made or written."""
    given = os.fspath(out)
    if not given.strip():
        raise SpecError(_ARGS, flag, "an empty path")
    if suffix is not None and not given.lower().endswith(suffix):
        raise SpecError(_ARGS, flag, f"{given}: the file name must end in {suffix}")
    path = Path(given)
    if path.is_symlink() and not path.exists():
        raise SpecError(_ARGS, flag, f"{given} is a dangling symbolic link")
    path = path.resolve()
    if path.is_dir():
        raise SpecError(_ARGS, flag, f"{given} is a directory; give a file name")
    if path.exists() and not path.is_file():
        raise SpecError(_ARGS, flag, f"{given} is not a regular file")
    parent = path.parent
    while not parent.exists() and parent.parent != parent:
        parent = parent.parent
    if not parent.is_dir():
        raise SpecError(_ARGS, flag, f"{parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise SpecError(_ARGS, flag, f"{parent} is not writable")
    return OutputFile(path, given, flag)


@contextmanager
def staged_file(target: OutputFile) -> Iterator[Path]:
    """Yield a temporary sibling path (same suffix) to write; rename it onto the target on
    success, remove it on any exception (:func:`spec.atomic_file.atomic_path`). The file's mode
    follows the umask."""
    target.path.parent.mkdir(parents=True, exist_ok=True)

    def failed(exc: OSError) -> SpecError:  # name the user's file, never the temporary one
        return SpecError(_ARGS, target.flag, f"{target.given}: cannot write: "
                         f"{exc.strerror or exc}")

    with atomic_path(target.path, rename_error=failed) as tmp:
        yield tmp
