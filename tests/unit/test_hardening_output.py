"""Every ``--out``: a user's files are never deleted or replaced, output is never half-written.

Each test is a defect found by the hostile-input run of issue 15 (it failed before the fix):
``check --out DIR`` deleted the files in DIR; ``--out FILE`` renamed FILE away; ``--out LINK``
renamed the link; concurrent writers failed; ``--out .`` was a traceback; output files were
0600 whatever the umask. The CLI's ``main()`` is called in-process (fast); one test runs two
real processes at once.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from aprim.cli import main
from aprim.output_dir import (
    MANIFEST,
    OutputMode,
    claim_output_dir,
    is_aprim_output,
    staged_output,
)
from spec.errors import SpecError
from tests.unit.child_signals import sigint_default

ROOT = Path(__file__).resolve().parents[2]
TINY = str(Path(__file__).resolve().parent / "data" / "tiny.yaml")  # proves in milliseconds


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.chdir(tmp_path)
    yield tmp_path


def _check(*args: str) -> int:
    return main(["check", TINY, *args])


def test_check_out_on_a_users_directory_leaves_their_file(in_tmp: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    mine = in_tmp / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    mine.chmod(0o755)
    assert _check("--out", "mine") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "--force" in err
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    assert (mine / "notes.txt").read_text() == "my notes\n"
    assert stat.S_IMODE(mine.stat().st_mode) == 0o755
    # with --force aprim adds its files and keeps the user's; no manifest makes it "ours"
    assert _check("--out", "mine", "--force") == 0
    assert (mine / "notes.txt").read_text() == "my notes\n"
    assert (mine / "report.json").exists() and not (mine / MANIFEST).exists()
    assert _check("--out", "mine") == 2  # still the user's directory


def test_force_never_replaces_a_users_file_of_the_same_name(
        in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = in_tmp / "mine"
    mine.mkdir()
    (mine / "report.json").write_text("my own report\n")
    assert _check("--out", "mine", "--force") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "report.json" in err and "nothing was written" in err
    assert sorted(p.name for p in mine.iterdir()) == ["report.json"]
    assert (mine / "report.json").read_text() == "my own report\n"
    assert [p.name for p in in_tmp.iterdir()] == ["mine"]  # no staging sibling left behind


def test_check_out_replaces_only_its_own_directory(in_tmp: Path) -> None:
    assert _check("--out", "cert") == 0
    assert is_aprim_output(in_tmp / "cert")
    assert _check("--out", "cert") == 0  # ours: replaced whole
    (in_tmp / "cert" / "added-by-user.txt").write_text("keep me")
    assert _check("--out", "cert") == 2  # no longer only ours: refused
    assert (in_tmp / "cert" / "added-by-user.txt").read_text() == "keep me"
    assert [p.name for p in in_tmp.iterdir()] == ["cert"]  # no sibling left behind


def test_check_out_a_file_or_dot_is_refused_untouched(in_tmp: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    (in_tmp / "f").write_text("data")
    assert _check("--out", "f") == 2
    assert (in_tmp / "f").read_text() == "data"
    assert sorted(p.name for p in in_tmp.iterdir()) == ["f"]
    assert _check("--out", ".") == 2  # was ValueError (empty name): a user's directory
    assert _check("--out", "") == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.splitlines()) == 3
    assert sorted(p.name for p in in_tmp.iterdir()) == ["f"]


def test_check_out_a_symlink_writes_through_it(in_tmp: Path) -> None:
    assert _check("--out", "real") == 0
    (in_tmp / "link").symlink_to("real")
    assert _check("--out", "link") == 0
    assert (in_tmp / "link").is_symlink() and is_aprim_output(in_tmp / "real")
    assert sorted(p.name for p in in_tmp.iterdir()) == ["link", "real"]


def test_interrupted_output_leaves_nothing(tmp_path: Path) -> None:
    target = claim_output_dir(tmp_path / "run")
    with pytest.raises(KeyboardInterrupt), staged_output(target) as tmp:
        (tmp / "trace.jsonl").write_text("half")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []
    # and an existing run directory of ours stays as it was
    with staged_output(claim_output_dir(tmp_path / "run")) as tmp:
        (tmp / "run.json").write_text('{"status": "goal"}')
    with pytest.raises(KeyboardInterrupt), staged_output(claim_output_dir(tmp_path / "run")) as t:
        (t / "run.json").write_text("half")
        raise KeyboardInterrupt
    assert (tmp_path / "run" / "run.json").read_text() == '{"status": "goal"}'
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_two_writers_claiming_the_same_new_directory_both_succeed(tmp_path: Path) -> None:
    first = claim_output_dir(tmp_path / "shared")
    second = claim_output_dir(tmp_path / "shared")
    assert first.mode is second.mode is OutputMode.NEW
    with staged_output(first) as a, staged_output(second) as b:
        (a / "who").write_text("a")
        (b / "who").write_text("b")
    assert (tmp_path / "shared" / "who").read_text() == "a"  # the last to publish wins
    assert [p.name for p in tmp_path.iterdir()] == ["shared"]


def test_concurrent_check_out_processes(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "aprim", "check", TINY, "--out", "shared"]
    procs = [subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errs = [p.communicate(timeout=120)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert is_aprim_output(tmp_path / "shared")
    assert [p.name for p in tmp_path.iterdir()] == ["shared"]


def test_output_modes_follow_the_umask(in_tmp: Path) -> None:
    old = os.umask(0o022)
    try:
        assert main(["run", TINY, "--backend", "abstract", "--out", "a"]) == 0
        assert _check("--out", "c") == 0
        os.umask(0o077)
        assert main(["run", TINY, "--backend", "abstract", "--out", "b"]) == 0
    finally:
        os.umask(old)
    for path in [in_tmp / "a", in_tmp / "c"]:
        assert stat.S_IMODE(path.stat().st_mode) == 0o755
        for f in path.iterdir():
            assert stat.S_IMODE(f.stat().st_mode) == 0o644, f
    assert stat.S_IMODE((in_tmp / "b").stat().st_mode) == 0o700
    assert stat.S_IMODE((in_tmp / "b" / "trace.jsonl").stat().st_mode) == 0o600


def test_claim_errors_are_located_and_write_nothing(tmp_path: Path) -> None:
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    (tmp_path / "file").write_text("x")
    for bad in [tmp_path / "dangling", tmp_path / "file", tmp_path / "file" / "sub", "/"]:
        with pytest.raises(SpecError) as exc:
            claim_output_dir(bad)
        assert exc.value.one_line().startswith("<arguments>: --out: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling", "file"]


def test_manifest_lists_what_was_written(in_tmp: Path) -> None:
    assert _check("--out", "cert") == 0
    doc = json.loads((in_tmp / "cert" / MANIFEST).read_text())
    assert sorted(doc["files"]) == sorted(p.name for p in (in_tmp / "cert").iterdir()
                                          if p.name != MANIFEST)


@pytest.mark.slow
def test_sigint_during_a_mujoco_run_leaves_no_run_directory(tmp_path: Path) -> None:
    import signal
    import time

    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    p = subprocess.Popen([sys.executable, "-m", "aprim", "run", "--out", "sx"], cwd=tmp_path,
                         env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=sigint_default)
    deadline = time.monotonic() + 300
    while not any(tmp_path.glob(".sx.*.partial")) and time.monotonic() < deadline:
        time.sleep(0.2)  # the run has started writing into its staging directory
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # neither a half-written sx nor its staging sibling


def test_a_file_output_that_turns_into_a_directory_names_the_users_path(tmp_path: Path) -> None:
    from aprim.output_dir import claim_output_file, staged_file

    target = claim_output_file(tmp_path / "junit.xml", flag="--junit")
    (tmp_path / "junit.xml").mkdir()  # appears while the campaign runs
    (tmp_path / "junit.xml" / "keep").write_text("x")
    with pytest.raises(SpecError) as exc, staged_file(target) as tmp:
        tmp.write_text("<xml/>")
    line = exc.value.one_line()
    assert line.startswith(f"<arguments>: --junit: {tmp_path / 'junit.xml'}: cannot write")
    assert ".junit.xml." not in line  # not the temporary file's name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junit.xml"]


def _file_appears_after(monkeypatch: pytest.MonkeyPatch, name: str, where: Path,
                        step: str) -> None:
    """Make a user's file appear right after aprim's step ``step`` of publishing (the window
    between looking at the directory and moving files into it)."""
    import aprim.output_dir as output_dir
    real = getattr(output_dir, step)

    def then_the_file_appears(*args: object) -> object:
        result = real(*args)
        (where / name).write_text("written meanwhile\n")
        return result
    monkeypatch.setattr(output_dir, step, then_the_file_appears)


@pytest.mark.parametrize("force,step", [(True, "_first_clash"), (False, "_write_manifest")])
def test_a_users_file_that_appears_while_publishing_is_never_replaced(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        force: bool, step: str) -> None:
    mine = in_tmp / "mine"
    mine.mkdir()
    if force:
        (mine / "notes.txt").write_text("my notes\n")
    _file_appears_after(monkeypatch, "report.json", mine, step)
    assert _check("--out", "mine", *(["--force"] if force else [])) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "report.json appeared while" in err, err
    assert (mine / "report.json").read_text() == "written meanwhile\n"
    kept = ["notes.txt", "report.json"] if force else ["report.json"]
    assert sorted(p.name for p in mine.iterdir()) == kept  # none of aprim's files stayed
    assert [p.name for p in in_tmp.iterdir()] == ["mine"]  # no staging sibling left behind


def test_control_a_file_of_another_name_appearing_meanwhile_is_kept_beside_ours(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    mine = in_tmp / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    _file_appears_after(monkeypatch, "other.txt", mine, "_first_clash")
    assert _check("--out", "mine", "--force") == 0
    assert (mine / "other.txt").read_text() == "written meanwhile\n"
    assert (mine / "report.json").exists() and (mine / "notes.txt").exists()


def _no_hard_links(monkeypatch: pytest.MonkeyPatch) -> None:
    import errno

    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError(errno.EPERM, "hard links not supported here")
    monkeypatch.setattr(os, "link", refuse)


def test_without_hard_links_a_file_that_appears_is_still_never_replaced(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
        ) -> None:
    _no_hard_links(monkeypatch)
    mine = in_tmp / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    _file_appears_after(monkeypatch, "report.json", mine, "_first_clash")
    assert _check("--out", "mine", "--force") == 2
    assert "report.json appeared while" in capsys.readouterr().err
    assert (mine / "report.json").read_text() == "written meanwhile\n"
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt", "report.json"]


def test_control_without_hard_links_force_still_adds_aprims_files(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _no_hard_links(monkeypatch)
    mine = in_tmp / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    assert _check("--out", "mine", "--force") == 0
    assert (mine / "report.json").exists() and (mine / "notes.txt").read_text() == "my notes\n"


def _empty_directory_appears_after_the_look(monkeypatch: pytest.MonkeyPatch, where: Path
                                            ) -> list[int]:
    """A user makes an empty directory at ``where`` after aprim saw nothing there, just
    before it renames its staged directory into place;
    returns a list that then holds that directory's inode."""
    import aprim.output_dir as output_dir
    real = output_dir._write_manifest  # the last step before the staged directory's rename
    made: list[int] = []

    def then_it_appears(tmp: Path) -> None:
        real(tmp)
        if not made:
            where.mkdir()
            made.append(where.stat().st_ino)
    monkeypatch.setattr(output_dir, "_write_manifest", then_it_appears)
    return made


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="renameat2 is Linux's")
def test_an_empty_directory_made_while_publishing_is_filled_not_replaced(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import aprim.output_dir as output_dir
    assert output_dir._RENAMEAT2 is not None  # glibc has it: the no-replace path runs
    made = _empty_directory_appears_after_the_look(monkeypatch, in_tmp / "new")
    assert _check("--out", "new") == 0
    # the user's directory itself (same inode), now holding aprim's files
    assert made and (in_tmp / "new").stat().st_ino == made[0]
    assert (in_tmp / "new" / "report.json").exists()


def test_control_a_plain_rename_replaces_the_empty_directory(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without renameat2 (the fallback, os.rename) the user's empty directory is replaced by
    aprim's: the window the test above closes is real."""
    import aprim.output_dir as output_dir
    monkeypatch.setattr(output_dir, "_RENAMEAT2", None)
    made = _empty_directory_appears_after_the_look(monkeypatch, in_tmp / "new")
    assert _check("--out", "new") == 0
    assert (in_tmp / "new" / "report.json").exists()
    assert made and (in_tmp / "new").stat().st_ino != made[0]
