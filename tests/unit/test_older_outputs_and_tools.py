"""Issue 15's leftovers: run directories an older aprim wrote (before the manifest), and the
Graphviz tests on a machine without ``dot``."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from aprim.output_dir import MANIFEST, claim_output_dir, staged_output
from spec.errors import SpecError

ROOT = Path(__file__).resolve().parents[2]
OLD_TRACE = '{"format": "aprim-trace/1", "mission": "book_fetch", "digest": "ab"}\n'


def _older_run(path: Path) -> Path:
    """A run directory as aprim wrote it before it wrote manifests."""
    path.mkdir()
    (path / "trace.jsonl").write_text(OLD_TRACE)
    return path


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def test_an_older_run_directory_is_named_as_such_and_kept(tmp_path: Path) -> None:
    old = _older_run(tmp_path / "runs_a")
    r = _aprim("run", "--backend", "abstract", "--seed", "3", "--out", str(old), cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert lines[0].startswith(f"<arguments>: --out: {old} looks like the output of an older "
                               "aprim (trace.jsonl but no .aprim-output.json)")
    assert "move or remove it, or choose another directory" in lines[0]
    assert (old / "trace.jsonl").read_text() == OLD_TRACE and sorted(os.listdir(old)) == [
        "trace.jsonl"]
    assert sorted(os.listdir(tmp_path)) == ["runs_a"]  # no staging sibling left


def test_force_on_an_older_directory_adds_but_never_replaces(tmp_path: Path) -> None:
    old = _older_run(tmp_path / "out")
    target = claim_output_dir(old, force=True)
    with pytest.raises(SpecError, match="cannot tell it wrote it .* older aprim"):
        with staged_output(target) as tmp:
            (tmp / "trace.jsonl").write_text("new\n")
    assert (old / "trace.jsonl").read_text() == OLD_TRACE
    target = claim_output_dir(old, force=True)
    with staged_output(target) as tmp:  # a file of another name is added beside it
        (tmp / "report.html").write_text("<html></html>")
    assert sorted(os.listdir(old)) == ["report.html", "trace.jsonl"]
    assert (old / "trace.jsonl").read_text() == OLD_TRACE


def test_the_controls_a_users_directory_and_a_marked_one(tmp_path: Path) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(SpecError, match="holds files aprim did not write") as err:
        claim_output_dir(mine)
    assert "older aprim" not in str(err.value)
    ours = tmp_path / "ours"
    with staged_output(claim_output_dir(ours)) as tmp:
        (tmp / "trace.jsonl").write_text("first\n")
    assert (ours / MANIFEST).exists()
    with staged_output(claim_output_dir(ours)) as tmp:  # ours: replaced whole, no question
        (tmp / "trace.jsonl").write_text("second\n")
    assert (ours / "trace.jsonl").read_text() == "second\n"


@pytest.mark.slow  # a second pytest process: ~5 s idle, 15 s on a busy machine
def test_graphviz_tests_skip_with_a_reason_where_dot_is_missing(tmp_path: Path) -> None:
    # PATH without dot (the interpreter is named by its full path): the tests that need it
    # skip and say why, rather than fail; none of them hard-codes a PATH of its own
    env = {**os.environ, "PATH": str(tmp_path), "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    tests = ["tests/unit/test_cli_commands.py::test_export_dot_and_png",
             "tests/unit/test_export_formats.py::test_png_and_svg_pictures"]
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider",
                        *tests], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    skipped = [ln for ln in r.stdout.splitlines() if ln.startswith("SKIPPED")]
    assert skipped and all("dot" in ln and "not installed" in ln for ln in skipped), r.stdout
    assert len(skipped) == 2 and "2 skipped" in r.stdout
    for path in tests:
        source = (ROOT / path.split("::")[0]).read_text()
        assert '"PATH": "/usr/bin' not in source
