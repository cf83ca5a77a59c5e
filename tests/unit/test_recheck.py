"""``aprim recheck``: certificates that stand on their own, tied to their mission (issue #20).

Planted tampering with controls: the real directory is accepted by z3 and cvc5; an empty
certificate, a removed script, another mission's certificates and an edited invariant (with
its manifest hash updated, so that only the solvers can tell) are each rejected.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from proofs import check
from proofs.certificate_files import MANIFEST, mission_digest, recheck_dir
from proofs.crosscheck import cvc5_available
from proofs.report import write_out_dir
from proofs.smtlib_export import obligation_scripts
from spec.loader import load_mission, load_mission_text
from spec.model import Mission

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "spec" / "missions" / "book_fetch.yaml"
#: the "pre broken by restore" bug: APPROACH's Fail restores a state SEARCH cannot start in
BUGGY_TEXT = BOOK.read_text().replace("post: located, ok: 3, fail: 10",
                                      "post: located and at == goal, ok: 3, fail: 10")


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[Mission, Path]:
    mission = load_mission(BOOK)
    out = tmp_path_factory.mktemp("recheck") / "out"
    write_out_dir(check(mission), out, obligation_scripts(mission))
    return mission, out


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "copy"
    shutil.copytree(src, dst)
    return dst


def _z3(text: str) -> str:
    import z3

    solver = z3.Solver(ctx=z3.Context())
    solver.from_string(text)
    return str(solver.check())


def _manifest(out: Path) -> dict:  # type: ignore[type-arg]
    return json.loads((out / MANIFEST).read_text())


def test_the_real_certificates_are_accepted_by_z3_and_cvc5(written: tuple[Mission, Path]
                                                           ) -> None:
    mission, out = written
    got = recheck_dir(out, mission)
    assert got.accepted, got.problems
    assert got.scripts >= 10
    by_solver = {t.solver: t for t in got.tallies}
    assert by_solver["z3"].unsat == got.scripts
    if cvc5_available():
        assert by_solver["cvc5"].unsat == got.scripts
    else:
        assert by_solver["cvc5"].skipped


def test_an_empty_certificate_is_rejected(written: tuple[Mission, Path], tmp_path: Path
                                          ) -> None:
    mission, out = written
    out = _copy(out, tmp_path)
    m = _manifest(out)
    for f in m["obligations"]["no-stuck"]["scripts"]:
        (out / f["file"]).unlink()
    m["obligations"]["no-stuck"]["scripts"] = []
    (out / MANIFEST).write_text(json.dumps(m))
    got = recheck_dir(out, mission, solvers=("z3",))
    assert not got.accepted
    assert any("no-stuck: the certificate is empty" in p for p in got.problems), got.problems


def test_a_removed_script_is_rejected(written: tuple[Mission, Path], tmp_path: Path) -> None:
    mission, out = written
    out = _copy(out, tmp_path)
    (out / "certificate-termination-0.smt2").unlink()
    got = recheck_dir(out, mission, solvers=("z3",))
    assert not got.accepted
    assert got.problems == ("termination: script certificate-termination-0.smt2 is missing",)


def test_another_missions_certificates_are_rejected(written: tuple[Mission, Path]) -> None:
    """The certificates of book_fetch, re-checked against a buggy variant whose no-stuck is
    REFUTED: every script is still unsat (they do not mention the bug), so only the digest
    can tell — and it does."""
    _, out = written
    buggy = load_mission_text(BUGGY_TEXT, "buggy.yaml")
    assert any(v.obligation == "no-stuck" and v.status.value == "refuted"
               for v in check(buggy).verdicts)
    got = recheck_dir(out, buggy, solvers=("z3",))
    assert not got.accepted
    assert mission_digest(buggy) in got.problems[0] and "not for" in got.problems[0]


def test_an_edited_invariant_is_rejected_by_the_solvers(written: tuple[Mission, Path],
                                                        tmp_path: Path) -> None:
    mission, out = written
    out = _copy(out, tmp_path)
    file = out / "certificate-invariant_hand_empty_or_holding_book-0.smt2"
    text = file.read_text()
    wide = "(or (= |shelves_left'| 0) (= |shelves_left'| 1))"
    assert wide in text
    # shrink the invariant at one place: the first such edit z3 finds sat (not every place
    # matters: some sit in disjuncts that are unsat for other reasons)
    edited = ""
    start = 0
    while (at := text.find(wide, start)) >= 0:
        trial = text[:at] + "(= |shelves_left'| 0)" + text[at + len(wide):]
        if _z3(trial) == "sat":
            edited = trial
            break
        start = at + 1
    assert edited, "no single edit of the invariant breaks it"
    file.write_text(edited)
    m = _manifest(out)  # cover the tracks: the hash check alone must not be what catches it
    import hashlib

    for item in m["obligations"]["invariant:hand_empty_or_holding_book"]["scripts"]:
        if item["file"] == file.name:
            item["sha256"] = hashlib.sha256(edited.encode()).hexdigest()
    (out / MANIFEST).write_text(json.dumps(m))
    got = recheck_dir(out, mission)
    assert not got.accepted
    assert any(p.startswith(f"z3: {file.name} answered sat") for p in got.problems), got.problems
    if cvc5_available():
        assert any(p.startswith(f"cvc5: {file.name} answered sat") for p in got.problems)


def test_cli_recheck(written: tuple[Mission, Path], tmp_path: Path) -> None:
    _, out = written
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "aprim", "recheck", *args],
                              capture_output=True, text=True, env=env, timeout=300)

    good = run(str(out), "--solver", "z3")
    assert good.returncode == 0 and "ACCEPTED" in good.stdout, good.stdout + good.stderr
    (tmp_path / "buggy.yaml").write_text(BUGGY_TEXT)
    bad = run(str(out), str(tmp_path / "buggy.yaml"), "--solver", "z3")
    assert bad.returncode == 1 and "REJECTED" in bad.stdout
    missing = run(str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and "Traceback" not in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1
