"""Certificates of temporal properties that do not enumerate the product (issue 14,
``proofs/evidence/property_certificates.py``): planted bugs with controls — an edited invariant, an
edited ranking, another property's or another mission's claims, an edit outside the claims —
and, in the slow tier, every property of the book mission certified through the CLI and
re-checked by z3 and cvc5 with ``aprim recheck``, and a larger product."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from proofs.engines.property_check import check_properties, obligations
from proofs.evidence.certificate_files import MANIFEST, certificate_files, recheck_dir
from proofs.evidence.certificates import recheck
from proofs.evidence.property_certificates import (
    KIND,
    Claim,
    PropertyCertificates,
    Triple,
    read_claims,
)
from proofs.export.crosscheck import cvc5_available
from proofs.verdict import Certificate, CheckReport, Verdict, VerdictStatus
from spec.loader import load_mission_text
from spec.model import Mission
from tests.unit.property_helpers import (
    BOOK,
    RESPONSE,
    book_text_with,
    certificate_claims,
    table1_with,
)

ROOT = Path(__file__).resolve().parents[2]
EVERY_RUN_ENDS = "existence(primitive == GOAL or primitive == GIVEUP)"
NEVER_SEARCH_HOLDING = "absence(primitive == SEARCH and holding)"
#: Table 1's MOVE_TO(GOAL) row: its Fail loops forever with the book in the hand
NO_BUDGET = [("ok: 6, fail: 5, retries: 3, exhausted: 11", "ok: 6, fail: 5")]


def _one(mission: Mission) -> Verdict:
    (v,) = [v for v in check_properties(mission, engine="z3")
            if v.obligation.startswith("property:")]
    return v


def _scripts(mission: Mission, claims: dict[Triple, Claim], rmax: int) -> Certificate:
    (ob,) = [o for o in obligations(mission) if o.name.startswith("property:")]
    return Certificate(KIND, PropertyCertificates(mission, ob.formula).scripts(claims, rmax))


@pytest.fixture(scope="module")
def response() -> tuple[Mission, Verdict]:
    m = book_text_with([], {"p": RESPONSE})
    return m, _one(m)


def test_a_large_product_is_certified_without_enumerating_it(
        response: tuple[Mission, Verdict]) -> None:
    m, v = response
    assert v.status is VerdictStatus.PROVED and "certificate built" in v.message, v.message
    assert "re-checked" not in v.message  # check_properties builds it; proofs.check re-checks
    assert v.certificate is not None and v.certificate.kind == KIND
    assert recheck(v.certificate)
    claims, _ = certificate_claims(v.certificate)
    states = int(v.message.split(" product states")[0].rsplit("(", 1)[1])
    assert states > 1_000 and len(claims) < states / 20  # claims per triple, not per state
    # the regenerated scripts are the certificate's own (the claims are all it carries)
    assert _scripts(m, *certificate_claims(v.certificate)).smtlib == v.certificate.smtlib


def test_an_edited_invariant_is_rejected(response: tuple[Mission, Verdict]) -> None:
    m, v = response
    assert v.certificate is not None
    claims, rmax = certificate_claims(v.certificate)
    assert recheck(_scripts(m, claims, rmax))  # control: unedited
    start = next(t for t in claims if t[0] == 0)
    biggest = max((t for t in claims if t[0] != 0), key=lambda t: len(claims[t].inv))
    for t in (start, biggest):  # initiation, then consecution breaks
        edited = dict(claims)
        edited[t] = Claim("false", claims[t].rank, claims[t].acc)
        assert not recheck(_scripts(m, edited, rmax)), t


@pytest.mark.slow
def test_an_edited_ranking_is_rejected_for_liveness_only() -> None:
    """every_run_ends needs its ranks (the CHANGE loop is broken by shelves_left, so some rank
    is an ite over values); a safety property's proof is its invariant alone."""
    live = book_text_with([], {"p": EVERY_RUN_ENDS})
    safe = book_text_with([], {"p": NEVER_SEARCH_HOLDING})
    for m, needs_rank in ((live, True), (safe, False)):
        v = _one(m)
        assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
        claims, rmax = certificate_claims(v.certificate)
        flat = {t: Claim(c.inv, "0", c.acc) for t, c in claims.items()}
        assert recheck(_scripts(m, claims, rmax))
        assert recheck(_scripts(m, flat, rmax)) is not needs_rank
    claims, _ = certificate_claims(_one(live).certificate)  # type: ignore[arg-type]
    assert any(not c.rank.isdigit() for c in claims.values())  # ranked by a value


@pytest.mark.slow
def test_another_propertys_claims_do_not_prove_a_false_one(
        response: tuple[Mission, Verdict]) -> None:
    """The response property's claims, put around a property the mission violates (RELEASE
    fails at the desk with the book in the hand): no claims can prove it, these do not."""
    _, v = response
    assert v.certificate is not None
    claims, rmax = certificate_claims(v.certificate)
    other = book_text_with([], {"p": "absence(holding and at == goal and outcome == fail)"})
    assert _one(other).status is VerdictStatus.REFUTED
    (ob,) = [o for o in obligations(other) if o.name == "property:p"]
    pc = PropertyCertificates(other, ob.formula)
    fits = {t: c for t, c in claims.items() if t[2] < len(pc.aut.nodes)}
    assert fits and not recheck(Certificate(KIND, pc.scripts(fits, rmax)))


def test_the_real_claims_do_not_prove_a_mutant(response: tuple[Mission, Verdict]) -> None:
    """MOVE_TO(GOAL) without its budget (as in Table 1) refutes the response property; the
    real mission's claims, put around the mutant's transition relation, do not re-check."""
    _, v = response
    assert v.certificate is not None
    mutant = book_text_with(NO_BUDGET, {"p": RESPONSE})
    assert _one(mutant).status is VerdictStatus.REFUTED
    claims, rmax = certificate_claims(v.certificate)
    assert not recheck(_scripts(mutant, claims, rmax))


def test_a_certificate_that_does_not_recheck_is_not_reported_proved(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The certificate builder planted to claim the start state away: ``aprim check`` turns
    the proof UNKNOWN (exit 3) instead of reporting it PROVED; control: unplanted, PROVED."""
    import proofs.engines.property_check as pc_module
    from proofs.check import check

    m = table1_with({"p": NEVER_SEARCH_HOLDING})
    from proofs.evidence.property_certificates import certify as real


    def planted(product: object, formula: object, deadline: float | None = None,
                cubes: object = None, fair: bool = False) -> tuple[Certificate | None, str]:
        cert, why = real(product, formula, deadline)  # type: ignore[arg-type]
        assert cert is not None, why
        claims, rmax = certificate_claims(cert)
        start = next(t for t in claims if t[0] == 0)
        claims[start] = Claim("false", claims[start].rank, claims[start].acc)
        return _scripts(m, claims, rmax), ""

    def verdict() -> Verdict:
        (v,) = [v for v in check(m).verdicts if v.obligation == "property:p"]
        return v

    assert verdict().status is VerdictStatus.PROVED
    monkeypatch.setattr(pc_module, "certify", planted)
    v = verdict()
    assert v.status is VerdictStatus.UNKNOWN and "did not re-check" in v.message, v.message
    assert "certificate re-checked" not in v.message  # the message follows the re-check


TINY = """mission: tiny
vars:
  at: {type: enum, values: [start, shelf], init: start, physical: true}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: SHELF, post: at == shelf, ok: 2, fail: 1, retries: RETRIES, exhausted: 3}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
properties:
  p: always (spent(1) <= 2 and (primitive == GOAL implies at == shelf))
"""


def test_a_property_reading_spent_is_certified_over_every_budget() -> None:
    m = load_mission_text(TINY.replace("RETRIES", "2"), "tiny.yaml")
    v = _one(m)
    assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
    assert recheck(v.certificate)
    claims, rmax = certificate_claims(v.certificate)
    assert any("spent@1" in c.inv for c in claims.values())
    mutant = load_mission_text(TINY.replace("RETRIES", "3"), "tiny3.yaml")
    assert _one(mutant).status is VerdictStatus.REFUTED
    assert not recheck(_scripts(mutant, claims, rmax))


LEX = """mission: lex
vars:
  a: {type: int, min: 0, max: 2, init: 2}
  b: {type: int, min: 0, max: 2, init: 2}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: X, ok_if: b > 0, post: b == old(b) - 1, ok: 1, fail: 2}
  - {id: 2, primitive: SEARCH, param: Y, ok_if: a > 0, post: a == old(a) - 1 and b == 2, ok: 1, fail: 3}
  - {id: 3, primitive: GIVEUP}
  - {id: 4, primitive: GOAL}
properties:
  p: existence(primitive == GIVEUP)
"""


def test_a_cycle_no_single_variable_ranks_is_ranked_state_by_state() -> None:
    """Row 1's loop lowers b, row 2 lowers a and resets b: a lexicographic (a, b) argument, no
    one variable ranks it, so the component's states get an ite of ranks. It re-checks; the
    ranks flattened do not."""
    m = load_mission_text(LEX, "lex.yaml")
    v = _one(m)
    assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
    claims, rmax = certificate_claims(v.certificate)
    assert any(c.rank.startswith("(ite ") for c in claims.values())
    assert recheck(v.certificate)
    flat = {t: Claim(c.inv, "0", c.acc) for t, c in claims.items()}
    assert not recheck(_scripts(m, flat, rmax))


def test_a_fair_verdict_that_holds_on_all_runs_needs_no_helpful_row() -> None:
    """Fair runs are some of all runs: a fair-run property that holds on all runs gets a
    fairness ranking whose every level avoids an acceptance set (helpful row -1 throughout);
    tests/unit/test_fair_certificates.py has the ones that need fairness."""
    fair = TINY.replace("  p: always (spent(1) <= 2 and (primitive == GOAL implies at == shelf))",
                        "  p: {formula: 'eventually (primitive == GOAL or primitive == GIVEUP)', "
                        "fair: true}")
    m = load_mission_text(fair.replace("RETRIES", "2"), "tiny_fair.yaml")
    v = _one(m)
    assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
    assert "a fairness ranking" in v.message and recheck(v.certificate)
    claims, _ = certificate_claims(v.certificate)
    assert claims and all(c.fair == "(- 1)" for c in claims.values())


def test_the_timeout_covers_building_the_certificate() -> None:
    """Past the deadline no certificate is built (and check_properties says UNKNOWN, never
    PROVED without the certificate it owes); control: no deadline, a certificate."""
    import time

    from proofs.engines.ltl_automaton import translate
    from proofs.engines.property_product import Product, RunGraph
    from proofs.evidence.property_certificates import certify
    from spec import ltl

    m = load_mission_text(TINY.replace("RETRIES", "2"), "tiny.yaml")
    (ob,) = [o for o in obligations(m) if o.name == "property:p"]
    product = Product(RunGraph(m, quotient=False), translate(ltl.Not(ob.formula)))
    assert certify(product, ob.formula, time.perf_counter() - 1.0) == (None, "past the timeout")
    cert, _ = certify(product, ob.formula)
    assert cert is not None and recheck(cert)
    (v,) = check_properties(m, engine="z3", timeout=1e-9)
    assert v.status is VerdictStatus.UNKNOWN and "timeout" in v.message, v.message


# ---------------------------------------------------------------- on disk: aprim recheck


def _write(mission: Mission, out: Path) -> None:
    verdicts = check_properties(mission, engine="z3")
    out.mkdir()
    for name, text in certificate_files(CheckReport(mission, verdicts, "z3")).items():
        (out / name).write_text(text)


def _rehash(out: Path) -> None:
    m = json.loads((out / MANIFEST).read_text())
    for entry in m["obligations"].values():
        for item in entry.get("scripts", []):
            item["sha256"] = hashlib.sha256((out / item["file"]).read_bytes()).hexdigest()
    (out / MANIFEST).write_text(json.dumps(m))


@pytest.fixture(scope="module")
def two(tmp_path_factory: pytest.TempPathFactory) -> tuple[Mission, Path]:
    m = book_text_with([], {"resp": RESPONSE, "safe": NEVER_SEARCH_HOLDING})
    out = tmp_path_factory.mktemp("props") / "out"
    _write(m, out)
    return m, out


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.iterdir():
        (dst / f.name).write_bytes(f.read_bytes())
    return dst


def test_recheck_accepts_the_stand_alone_files(two: tuple[Mission, Path]) -> None:
    m, out = two
    manifest = json.loads((out / MANIFEST).read_text())["obligations"]
    for name in ("giveup", "property:resp", "property:safe"):
        assert manifest[name]["kind"] == KIND and manifest[name]["standalone"], manifest[name]
    got = recheck_dir(out, m, solvers=("z3",))
    assert got.accepted, got.problems
    assert got.standalone == got.scripts == 3


def test_recheck_rejects_an_edited_claim_by_the_solver(two: tuple[Mission, Path],
                                                       tmp_path: Path) -> None:
    m, out = two
    out = _copy(out, tmp_path / "c")
    file = out / "certificate-property_resp.smt2"
    text = file.read_text()
    claims, _ = read_claims(text.split("; ---- chunks", 1)[1]) or ({}, 0)
    t = max((t for t in claims if t[0] != 0), key=lambda t: len(claims[t].inv))
    head = f"(define-fun |pinv {t[0]} {t[1]} {t[2]}| "
    lines = [ln if not ln.startswith(head) else ln.rsplit(" Bool ", 1)[0] + " Bool false)"
             for ln in text.splitlines()]
    file.write_text("\n".join(lines) + "\n")
    _rehash(out)
    got = recheck_dir(out, m, solvers=("z3",))
    assert not got.accepted
    assert all(p.startswith("z3: certificate-property_resp.smt2") and p.endswith("sat")
               for p in got.problems), got.problems


def test_recheck_rejects_another_propertys_file(two: tuple[Mission, Path],
                                                tmp_path: Path) -> None:
    m, out = two
    out = _copy(out, tmp_path / "c")
    (out / "certificate-property_resp.smt2").write_bytes(
        (out / "certificate-property_safe.smt2").read_bytes()
        .replace(b"obligation property:safe", b"obligation property:resp"))
    _rehash(out)
    got = recheck_dir(out, m, solvers=("z3",))
    assert not got.accepted
    assert got.problems == ("property:resp: script certificate-property_resp.smt2 is not this "
                            "property's checks around its claims over this mission's transition "
                            "relation (edited outside the claims, or another property's?)",)


def test_recheck_rejects_an_edit_outside_the_claims_and_another_mission(
        two: tuple[Mission, Path], tmp_path: Path) -> None:
    m, out = two
    out = _copy(out, tmp_path / "c")
    file = out / "certificate-property_safe.smt2"
    text = file.read_text()
    first = text.split("(assert ", 2)[2].split("\n", 1)[0]
    file.write_text(text.replace("(assert " + first, "(assert false)"))
    _rehash(out)
    got = recheck_dir(out, m, solvers=("z3",))
    assert not got.accepted and len(got.problems) == 1
    assert "property:safe: script certificate-property_safe.smt2 is not this property's" \
        in got.problems[0]
    m2 = json.loads((out / MANIFEST).read_text())  # marked as an engine script: still regenerated
    for item in m2["obligations"]["property:safe"]["scripts"]:
        item["standalone"] = False
    (out / MANIFEST).write_text(json.dumps(m2))
    again = recheck_dir(out, m, solvers=("z3",))
    assert again.problems == got.problems
    mutant = book_text_with(NO_BUDGET, {"resp": RESPONSE, "safe": NEVER_SEARCH_HOLDING})
    got = recheck_dir(two[1], mutant, solvers=("z3",))
    assert not got.accepted and "not for" in got.problems[0]


def test_recheck_rejects_a_claim_that_smuggles_a_command(two: tuple[Mission, Path],
                                                         tmp_path: Path) -> None:
    m, out = two
    out = _copy(out, tmp_path / "c")
    file = out / "certificate-property_safe.smt2"
    lines = file.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("(define-fun |pinv "))
    lines[k] = lines[k].rsplit(" Bool ", 1)[0] + " Bool true) (assert false) (push 1)"
    file.write_text("\n".join(lines) + "\n")
    _rehash(out)
    got = recheck_dir(out, m, solvers=("z3",))
    assert not got.accepted
    assert got.problems == ("property:safe: script certificate-property_safe.smt2 has no "
                            "readable claims (pinv/prank/pacc, one balanced term each)",)


# ---------------------------------------------------------------- slow: the CLI, bigger


@pytest.mark.slow
def test_cli_book_mission_every_property_certified_and_rechecked(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "aprim", "check", str(BOOK), "--out", str(out)],
                         capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    props = [ln for ln in run.stdout.splitlines()
             if ln.strip().startswith("PROVED") and ("property:" in ln or " giveup " in ln)]
    assert len(props) == 9, run.stdout
    assert all("certificate re-checked" in ln for ln in props), run.stdout
    manifest = json.loads((out / MANIFEST).read_text())["obligations"]
    assert all(manifest[k]["standalone"] for k in manifest if "kind" in manifest[k])
    again = subprocess.run([sys.executable, "-m", "aprim", "recheck", str(out)],
                           capture_output=True, text=True, env=env, timeout=900)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "0 engine scripts" in again.stdout and "ACCEPTED" in again.stdout
    if cvc5_available():
        assert "cvc5: " in again.stdout and "skipped" not in again.stdout


@pytest.mark.slow
def test_a_larger_mission_is_certified() -> None:
    """A 40-row fetch-segment mission (bench/check_scaling.py, seed 47) with bench/properties.py's
    four properties (bench/property_certificates.py measures the ~100-row one)."""
    from bench.check_scaling import mission_text
    from bench.properties import PROPERTIES

    m = load_mission_text(mission_text(40, 47) + PROPERTIES, "scaling_40.yaml")
    verdicts = check_properties(m, engine="z3")
    proved = [v for v in verdicts if v.status is VerdictStatus.PROVED]
    assert proved and all(v.certificate is not None and recheck(v.certificate)
                          for v in proved), [v.message for v in verdicts]
