"""``aprim recheck``: certificates that stand on their own, tied to their mission (issue #20).

Planted tampering with controls: the real directory is accepted by z3 and cvc5; an empty
certificate, a removed script, another mission's certificates, an edited invariant (with its
manifest hash updated, so that only the solvers can tell), an edit outside the claim and a
claim that smuggles a command are each rejected; the real mission's claim around a buggy
variant's independently generated relation is refuted.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from proofs import check
from proofs.evidence.certificate_assembly import Assembler, read_claims
from proofs.evidence.certificate_files import MANIFEST, mission_digest, recheck_dir
from proofs.evidence.certificate_solvers import Job, run_batch
from proofs.export.crosscheck import cvc5_available
from proofs.export.smtlib import obligation_scripts
from proofs.report import write_out_dir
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


def _manifest(out: Path) -> dict:  # type: ignore[type-arg]
    return json.loads((out / MANIFEST).read_text())


def test_the_real_certificates_are_accepted_by_z3_and_cvc5(written: tuple[Mission, Path]
                                                           ) -> None:
    mission, out = written
    got = recheck_dir(out, mission)
    assert got.accepted, got.problems
    assert got.checks >= 10
    assert got.standalone == got.scripts == 13  # 4 state obligations, giveup, 8 properties
    by_solver = {t.solver: t for t in got.tallies}
    assert by_solver["z3"].unsat == got.checks
    if cvc5_available():
        assert by_solver["cvc5"].unsat == got.checks
    else:
        assert by_solver["cvc5"].skipped
    m = _manifest(out)["obligations"]
    for name in ("no-stuck", "termination", "goal", "invariant:hand_empty_or_holding_book"):
        assert m[name]["standalone"], (name, m[name]["gaps"])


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
    assert got.problems == ("no-stuck: the certificate is empty (no script to re-check)",)


def test_a_removed_script_is_rejected(written: tuple[Mission, Path], tmp_path: Path) -> None:
    mission, out = written
    out = _copy(out, tmp_path)
    (out / "certificate-termination.smt2").unlink()
    got = recheck_dir(out, mission, solvers=("z3",))
    assert not got.accepted
    assert got.problems == ("termination: script certificate-termination.smt2 is missing",)


def test_another_missions_certificates_are_rejected(written: tuple[Mission, Path]) -> None:
    """The certificates of book_fetch, re-checked against a buggy variant whose no-stuck is
    REFUTED: rejected by the manifest's digest and by every script's own first line."""
    _, out = written
    buggy = load_mission_text(BUGGY_TEXT, "buggy.yaml")
    assert any(v.obligation == "no-stuck" and v.status.value == "refuted"
               for v in check(buggy).verdicts)
    got = recheck_dir(out, buggy, solvers=("z3",))
    assert not got.accepted
    assert mission_digest(buggy) in got.problems[0] and "not for" in got.problems[0]
    assert any("does not name this mission" in p for p in got.problems)


def test_the_claim_of_the_real_mission_does_not_prove_the_buggy_one(
        written: tuple[Mission, Path]) -> None:
    """The relation is the mission's own, not the engine's: book_fetch's no-stuck invariant,
    put around the buggy variant's relation, is refuted by z3 and by cvc5 (the old
    certificates, which carried the engine's formulas, re-checked on the buggy variant)."""
    mission, out = written
    buggy = load_mission_text(BUGGY_TEXT, "buggy.yaml")
    claims, ranks = read_claims((out / "certificate-no-stuck.smt2").read_text()) or ({}, {})
    assert claims
    control = Assembler(mission).script("no-stuck", claims, "; control")
    planted = Assembler(buggy).script("no-stuck", claims, "; planted")
    assert control is not None and planted is not None
    for solver in ("z3", "cvc5") if cvc5_available() else ("z3",):
        jobs = [Job("x.smt2", control.text, control.labels, shared=False)]
        assert run_batch(solver, "", jobs, 60.0) == [], solver
        jobs = [Job("x.smt2", planted.text, planted.labels, shared=False)]
        bad = run_batch(solver, "", jobs, 60.0)
        assert bad and all(answer == "sat" for _, _, answer in bad), (solver, bad)


def _edit_and_rehash(out: Path, obligation: str, file: str, old: str, new: str) -> None:
    path = out / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    m = _manifest(out)  # cover the tracks: the hash check alone must not be what catches it
    for item in m["obligations"][obligation]["scripts"]:
        if item["file"] == file:
            item["sha256"] = hashlib.sha256(path.read_text().encode()).hexdigest()
    (out / MANIFEST).write_text(json.dumps(m))


def test_an_edited_invariant_is_rejected_by_the_solvers(written: tuple[Mission, Path],
                                                        tmp_path: Path) -> None:
    """Row 3's invariant (every copy of it) made empty (at == 99, out of range): the script is still
    the one its claim gives, but a reachable state breaks inductiveness: sat for both."""
    mission, out = written
    out = _copy(out, tmp_path)
    obligation = "invariant:hand_empty_or_holding_book"
    file = "certificate-invariant_hand_empty_or_holding_book.smt2"
    claims, _ = read_claims((out / file).read_text()) or ({}, {})
    assert claims[3] not in ("true", "false")
    params = (out / file).read_text().split("(define-fun |inv 3| (", 1)[1].split(") Bool ")[0]
    _edit_and_rehash(out, obligation, file, f"(define-fun |inv 3| ({params}) Bool {claims[3]})",
                     f"(define-fun |inv 3| ({params}) Bool (= |at| 99))")
    got = recheck_dir(out, mission)
    assert not got.accepted
    assert any(p.startswith(f"z3: {file} (Inv is inductive") and p.endswith("answered sat")
               for p in got.problems), got.problems
    if cvc5_available():
        assert any(p.startswith(f"cvc5: {file} (Inv is inductive") for p in got.problems)
    unedited = recheck_dir(_copy(written[1], tmp_path / "control"), mission, solvers=("z3",))
    assert unedited.accepted, unedited.problems


def test_an_edit_outside_the_claim_is_rejected(written: tuple[Mission, Path], tmp_path: Path
                                               ) -> None:
    """A weakened check (its assertion replaced by false), hash updated: the script is no
    longer what the mission's relation and its claim give, so no solver is asked."""
    mission, out = written
    out = _copy(out, tmp_path)
    text = (out / "certificate-goal.smt2").read_text()
    first = text.split("(assert ", 1)[1].split("\n", 1)[0]
    _edit_and_rehash(out, "goal", "certificate-goal.smt2", "(assert " + first, "(assert false)")
    got = recheck_dir(out, mission, solvers=("z3",))
    assert not got.accepted
    assert got.problems == ("goal: script certificate-goal.smt2 is not this mission's "
                            "transition relation and checks around its claim (edited outside "
                            "the claim?)",)


def test_a_claim_cannot_smuggle_a_command(written: tuple[Mission, Path], tmp_path: Path
                                          ) -> None:
    mission, out = written
    out = _copy(out, tmp_path)
    file = "certificate-goal.smt2"
    claims, _ = read_claims((out / file).read_text()) or ({}, {})
    _edit_and_rehash(out, "goal", file, f" Bool {claims[3]})",
                     " Bool true) (assert false) (define-fun |x| () Bool true)")
    got = recheck_dir(out, mission, solvers=("z3",))
    assert not got.accepted
    assert any("not one SMT-LIB2 term" in p or "no readable invariant claim" in p
               for p in got.problems), got.problems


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


def test_relabelled_certificates_of_another_mission_are_rejected(
        written: tuple[Mission, Path], tmp_path: Path) -> None:
    """book_fetch's certificates relabelled as the buggy variant's (digest in the manifest and
    in every script, hashes updated): the scripts are not the buggy mission's relation around
    their claims, so each one is rejected before a solver is asked."""
    mission, out = written
    out = _copy(out, tmp_path)
    buggy = load_mission_text(BUGGY_TEXT, "buggy.yaml")
    old, new = mission_digest(mission), mission_digest(buggy)
    m = _manifest(out)
    m["digest"] = new
    for entry in m["obligations"].values():
        for item in entry.get("scripts", []):
            path = out / item["file"]
            path.write_text(path.read_text().replace(old, new))
            item["sha256"] = hashlib.sha256(path.read_text().encode()).hexdigest()
    (out / MANIFEST).write_text(json.dumps(m))
    got = recheck_dir(out, buggy, solvers=("z3",))
    assert not got.accepted
    assert any(p.startswith("no-stuck: script certificate-no-stuck.smt2 is not this mission's "
                            "transition relation") for p in got.problems), got.problems


def test_a_proof_without_a_claim_keeps_the_engines_scripts(tmp_path: Path) -> None:
    """An engine proof that hands out no invariant claim is never assembled around 'true'
    (which would not re-check): its own scripts are written, marked not stand-alone."""
    from dataclasses import replace

    from proofs.evidence.certificate_files import certificate_files

    mission = load_mission(ROOT / "spec" / "missions" / "deliver_through_door.yaml")
    report = check(mission)
    verdicts = tuple(replace(v, certificate=replace(v.certificate, invariant=()))
                     if v.obligation == "goal" and v.certificate is not None else v
                     for v in report.verdicts)
    files = certificate_files(replace(report, verdicts=verdicts))
    goal = json.loads(files[MANIFEST])["obligations"]["goal"]
    assert not goal["standalone"] and "no invariant claim" in goal["gaps"][0]
    assert all(not s["standalone"] for s in goal["scripts"]) and goal["scripts"]
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    got = recheck_dir(tmp_path, mission, solvers=("z3",))
    assert got.accepted, got.problems
    # solved, but said plainly not to be stand-alone evidence, and not counted as re-checked
    assert got.engine_only == ("goal",)
    assert got.tallies[0].unsat == got.checks
    assert got.checks == sum(s["checks"] for e in json.loads(files[MANIFEST])[
        "obligations"].values() if isinstance(e, dict) for s in e.get("scripts", ())
        if s["standalone"])
    # control: the real directory has no such obligation
    full = certificate_files(report)
    assert all(e.get("standalone", True) for e in json.loads(full[MANIFEST])[
        "obligations"].values())
    # an engine script that is not unsat still rejects (its hash updated: the solver decides)
    engine = next(s["file"] for s in goal["scripts"])
    sat = "\n".join(line for line in (tmp_path / engine).read_text().split("\n")
                    if not line.startswith("(assert"))
    (tmp_path / engine).write_text(sat)
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    for s in manifest["obligations"]["goal"]["scripts"]:
        if s["file"] == engine:
            s["sha256"] = hashlib.sha256(sat.encode()).hexdigest()
    (tmp_path / MANIFEST).write_text(json.dumps(manifest))
    again = recheck_dir(tmp_path, mission, solvers=("z3",))
    assert not again.accepted and again.engine_only == ("goal",)
