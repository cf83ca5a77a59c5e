"""The one atomic file writer (``spec.atomic_file``): whole or nothing, mode by umask, and no
second copy of the rename dance anywhere else."""

from __future__ import annotations

import ast
import os
from pathlib import Path

import pytest

from spec.atomic_file import atomic_path, write_bytes_atomic, write_text_atomic

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("aprim", "spec", "proofs", "planner", "primitives", "sim", "backends", "repair")


def test_a_written_file_replaces_the_old_one_and_follows_the_umask(tmp_path: Path) -> None:
    target = tmp_path / "run.mp4"
    target.write_bytes(b"old")
    old = os.umask(0o027)
    try:
        write_bytes_atomic(target, b"new")
    finally:
        os.umask(old)
    assert target.read_bytes() == b"new" and list(tmp_path.iterdir()) == [target]
    assert target.stat().st_mode & 0o777 == 0o640  # not mkstemp's 0600


def test_the_temporary_file_keeps_the_suffix_and_the_folder(tmp_path: Path) -> None:
    with atomic_path(tmp_path / "a.gif") as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".gif" and tmp.name.startswith(".a.gif.")
        tmp.write_bytes(b"GIF89a")
    assert (tmp_path / "a.gif").read_bytes() == b"GIF89a"


def test_an_interrupted_write_leaves_the_target_as_it_was(tmp_path: Path) -> None:
    target = tmp_path / "trace.jsonl"
    target.write_text("mine\n")
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    assert target.read_text() == "mine\n" and list(tmp_path.iterdir()) == [target]
    with pytest.raises(TypeError):
        write_text_atomic(target, 42)  # type: ignore[arg-type]
    assert target.read_text() == "mine\n" and list(tmp_path.iterdir()) == [target]


def test_a_failed_rename_is_the_callers_error_and_leaves_nothing(tmp_path: Path) -> None:
    (tmp_path / "d").mkdir()  # a directory where the file should go: the rename fails

    class Named(Exception):
        pass

    with pytest.raises(Named, match="d: cannot write"):
        with atomic_path(tmp_path / "d", rename_error=lambda e: Named(f"d: cannot write: "
                                                                       f"{e.strerror}")) as tmp:
            tmp.write_text("x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def _renames(path: Path) -> list[str]:
    calls = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Attribute) and node.attr in ("replace", "rename", "mkstemp") \
                and isinstance(node.value, ast.Name) and node.value.id in ("os", "tempfile"):
            calls.append(f"{node.value.id}.{node.attr}")
    return calls


def test_no_other_module_writes_files_atomically_on_its_own() -> None:
    # the directory publisher (aprim/output_dir.py, whole directories) and this module are
    # the only places that rename into place; a planted copy is caught (the control)
    found = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            calls = _renames(path)
            if calls:
                found[path.relative_to(ROOT).as_posix()] = calls
    assert set(found) == {"spec/atomic_file.py", "aprim/output_dir.py"}, found
    assert "tempfile.mkstemp" not in found["aprim/output_dir.py"]  # its files: atomic_path


def test_the_copy_check_catches_a_planted_copy(tmp_path: Path) -> None:
    planted = tmp_path / "planted.py"
    planted.write_text("import os\ndef w(a, b):\n    os.replace(a, b)\n")
    assert _renames(planted) == ["os.replace"]
