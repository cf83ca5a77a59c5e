"""Fairness rankings (issue 14, session 6): a temporal property that holds on fair runs only
is PROVED with a certificate z3 and cvc5 re-check (``proofs/evidence/property_certificates.py``, the
``pfair``/``prank<j>``/``pfair<j>`` claims). Planted bugs with controls: the Success made
impossible where the cycle passes (a fair cycle: REFUTED, and the good claims do not re-check
on the mutant), edited claims, a fairness ranking around an all-runs obligation, and on disk
an edited inner rank (``prank1``) that ``aprim recheck``'s solvers reject. Slow tier: 300
random pairs on fair runs (engines agree, certificates re-checked) and, for the fair-only
ones, mutants the good claims must not prove."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aprim.testing.strategies import format_mission_texts
from proofs.check import check
from proofs.engines.property_check import RECHECKED, check_properties, obligations
from proofs.evidence.certificate_files import MANIFEST, certificate_files, recheck_dir
from proofs.evidence.certificates import recheck
from proofs.evidence.property_certificates import (
    KIND,
    Claim,
    PropertyCertificates,
    Triple,
)
from proofs.evidence.traces import replay
from proofs.export.crosscheck import cvc5_available, cvc5_recheck
from proofs.verdict import Certificate, CheckReport, Verdict, VerdictStatus
from spec.errors import MissionError
from spec.loader import load_mission_text
from spec.model import Mission
from tests.unit.property_helpers import (
    BOOK,
    FAIR_ROW,
    certificate_claims,
    formulas,
    table1_with,
    with_property,
)

#: FAIR_ROW's loop 1 -fail-> 3 -> 1: with POST = x row 1's Success is possible on every
#: return (the loop is unfair); with POST = not x row 3's ok makes it impossible (fair).
GOOD = FAIR_ROW.replace("POST", "x")
BAD = FAIR_ROW.replace("POST", "not x")
ENDS = "eventually (primitive == GOAL or primitive == GIVEUP)"


def _mission(text: str, fair: bool = True) -> Mission:
    m = load_mission_text(text, "fair_row.yaml")
    return m if fair else with_property(m, ENDS, name="g", fair=False)


def _scripts(mission: Mission, claims: dict[Triple, Claim], rmax: int,
             fair: bool = True) -> Certificate:
    (ob,) = [o for o in obligations(mission) if o.name.startswith("property:")]
    pc = PropertyCertificates(mission, ob.formula, fair=fair)
    return Certificate(KIND, pc.scripts(claims, rmax))


@pytest.fixture(scope="module")
def good() -> tuple[Mission, Verdict]:
    m = _mission(GOOD)
    (v,) = check_properties(m, engine="z3")
    return m, v


def test_a_fair_only_property_is_proved_with_a_fairness_ranking(
        good: tuple[Mission, Verdict]) -> None:
    m, v = good
    (all_runs,) = check_properties(_mission(GOOD, fair=False), engine="z3")
    assert all_runs.status is VerdictStatus.REFUTED  # the unfair loop is a counterexample on all runs
    assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
    assert "a fairness ranking" in v.message and RECHECKED not in v.message
    assert recheck(v.certificate)
    claims, _ = certificate_claims(v.certificate)
    assert any(c.fair == "1" for c in claims.values())  # row 1 is a level's helpful row
    if cvc5_available():
        answers = cvc5_recheck(v.certificate)
        assert answers and all(a.answer == "unsat" for a in answers), answers
    (checked,) = [x for x in check(m).verdicts if x.obligation == "property:g"]
    assert checked.status is VerdictStatus.PROVED and checked.message.endswith(RECHECKED)


def test_a_fair_cycle_is_refuted_and_the_good_claims_do_not_prove_it(
        good: tuple[Mission, Verdict]) -> None:
    """The planted mutation: row 3's ok makes row 1's Success impossible on the loop, so the
    loop is a fair run that never ends. REFUTED (the lasso replays), and the good mission's
    claims around the mutant's transition relation do not re-check (control: around the good
    one they do)."""
    _, v = good
    assert v.certificate is not None
    bad = _mission(BAD)
    (r,) = check_properties(bad, engine="z3")
    assert r.status is VerdictStatus.REFUTED and "fair runs" in r.message, r.message
    (trace,) = r.traces
    assert trace.loop_start is not None and replay(bad, trace) is None
    claims, rmax = certificate_claims(v.certificate)
    assert recheck(_scripts(_mission(GOOD), claims, rmax))
    assert not recheck(_scripts(bad, claims, rmax))


def test_edited_fairness_claims_are_rejected(good: tuple[Mission, Verdict]) -> None:
    """Each claim of the ranking is needed: no helpful row, a flat distance, an invariant
    dropped; and a fairness ranking proves nothing about all runs (the same claims around the
    all-runs obligation's checks are rejected: they name no pfair there)."""
    m, v = good
    assert v.certificate is not None
    claims, rmax = certificate_claims(v.certificate)
    helped = [t for t, c in claims.items() if c.fair != "(- 1)"]
    assert helped
    edits = {
        "no helpful row": {t: Claim(c.inv, c.rank, c.acc, "(- 1)", c.inner)
                           for t, c in claims.items()},
        "flat inner ranks": {t: Claim(c.inv, c.rank, c.acc, c.fair, tuple(("0", h) for _, h in c.inner))
                          for t, c in claims.items()},
        "an invariant dropped": {**claims, helped[0]: Claim("false", *_rest(claims[helped[0]]))},
    }
    for why, edited in edits.items():
        assert not recheck(_scripts(m, edited, rmax)), why
    # the same invariants and ranks without the helpful rows do not prove all runs (the
    # unfair loop is a real counterexample there) ...
    plain = {t: Claim(c.inv, c.rank, c.acc) for t, c in claims.items()}
    assert not recheck(_scripts(_mission(GOOD, fair=False), plain, rmax, fair=False))
    # ... and a fairness ranking is never put around an all-runs obligation, nor all-runs
    # claims around a fair one
    with pytest.raises(ValueError, match="all runs"):
        _scripts(_mission(GOOD, fair=False), claims, rmax, fair=False)
    with pytest.raises(ValueError, match="no pfair"):
        _scripts(m, plain, rmax)


def _rest(c: Claim) -> tuple[str, str, str, tuple[tuple[str, str], ...]]:
    return c.rank, c.acc, c.fair, c.inner


def test_recheck_on_disk_rejects_an_edited_distance(tmp_path: Path) -> None:
    """``check --out``'s stand-alone file of a fair-only property: ``aprim recheck``'s z3 and
    cvc5 accept it; with one inner rank edited the solvers reject it (not the regeneration:
    the checks around the claims are the same)."""
    m = _mission(GOOD)
    out = tmp_path / "out"
    out.mkdir()
    for name, text in certificate_files(CheckReport(m, check_properties(m, engine="z3"),
                                                    "z3")).items():
        (out / name).write_text(text)
    solvers = ("z3", "cvc5") if cvc5_available() else ("z3",)
    got = recheck_dir(out, m, solvers=solvers)
    assert got.accepted and got.standalone == 1, got.problems
    file = out / "certificate-property_g.smt2"
    lines = file.read_text().splitlines()
    head = next(ln for ln in lines if ln.startswith("(define-fun |prank1 ")
                and not ln.endswith(" Int 0)")).split("| ", 1)[0]
    lines = [ln.split(" Int ", 1)[0] + " Int 0)" if ln.startswith(head + "|") else ln
             for ln in lines]  # every chunk states the claim: edit it everywhere
    file.write_text("\n".join(lines) + "\n")
    manifest = json.loads((out / MANIFEST).read_text())
    for entry in manifest["obligations"].values():
        for item in entry.get("scripts", []):
            item["sha256"] = hashlib.sha256((out / item["file"]).read_bytes()).hexdigest()
    (out / MANIFEST).write_text(json.dumps(manifest))
    bad = recheck_dir(out, m, solvers=("z3",))
    assert not bad.accepted
    assert bad.problems and all(p.startswith("z3: certificate-property_g.smt2")
                                and p.endswith("sat") for p in bad.problems), bad.problems


def test_table1_fair_verdicts_are_certified() -> None:
    """A shipped mission, Table 1 as printed, judged on fair runs: the response property is
    refuted (by a run that stops: control) and the safety property is PROVED with a
    certificate that re-checks."""
    m = table1_with({"resp": "{formula: 'response(holding, not holding or outcome == giveup)',"
                             " fair: true}",
                     "safe": "{formula: 'absence(primitive == SEARCH and holding)', fair: true}"})
    got = {v.obligation: v for v in check_properties(m, engine="z3")}
    assert got["property:resp"].status is VerdictStatus.REFUTED
    v = got["property:safe"]
    assert v.status is VerdictStatus.PROVED and v.certificate is not None and recheck(v.certificate)


def test_a_nested_fairness_ranking_for_the_book_mission_without_budgets() -> None:
    """The book mission with every budget removed (each Fail retried forever): every run
    ends only on fair runs, and the Streett argument needs two rounds — PICK_OUT's Success
    leaves the SCC of rows 2-4 (round one), then APPROACH's does (round two) — so some
    claim's inner level has a helpful row of its own. Control: on all runs, REFUTED."""
    text = re.sub(r", retries: \d+(, exhausted: \d+)?", "", BOOK.read_text())
    text = text.split("\nproperties:")[0] + (
        "\nproperties:\n  ends: {formula: '" + ENDS + "', fair: true}\n")
    m = load_mission_text(text, "book_no_budgets.yaml")
    (v,) = [x for x in check_properties(m, engine="z3") if x.obligation == "property:ends"]
    assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
    assert recheck(v.certificate)
    claims, rmax = certificate_claims(v.certificate)
    assert any(h != "(- 1)" for c in claims.values() for _, h in c.inner)
    no_inner_help = {t: Claim(c.inv, c.rank, c.acc, c.fair,
                              tuple((r, "(- 1)") for r, _ in c.inner))
                     for t, c in claims.items()}
    assert not recheck(_scripts(m, no_inner_help, rmax))  # the second round is needed
    (a,) = [x for x in check_properties(with_property(m, ENDS, name="all"), engine="explicit")
            if x.obligation == "property:all"]
    assert a.status is VerdictStatus.REFUTED


# ---------------------------------------------------------------- slow: random fair pairs

#: liveness formulas, where fairness matters (the random formulas rarely need it)
LIVE = [ENDS, "eventually primitive == GOAL", "always eventually outcome == ok",
        "response(outcome == fail, outcome == ok)",
        "always (outcome == fail implies eventually (outcome == ok or primitive == GIVEUP))",
        "eventually always (primitive == GOAL or primitive == GIVEUP)"]


@pytest.mark.slow
def test_fair_random_pairs_agree_and_are_certified() -> None:
    """300 random mission x formula pairs judged on fair runs: the z3 and explicit engines
    agree; every PROVED verdict carries a certificate that re-checks (z3; cvc5 too on the
    fair-only ones, which must occur)."""
    fair_only: list[str] = []

    @settings(max_examples=300, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
    @given(st.data())
    def pair(data: st.DataObject) -> None:
        src = data.draw(format_mission_texts(max_rows=4))
        if data.draw(st.booleans()):  # unbudgeted Fail loops: where fairness matters
            src = re.sub(r", retries: \d+(, exhausted: \d+)?", "", src)
        m = load_mission_text(src, "random.yaml")
        text = data.draw(st.sampled_from(LIVE) | formulas(m))
        fair = with_property(m, text, fair=True)
        (z,) = check_properties(fair, engine="z3")
        (e,) = check_properties(fair, engine="explicit")
        assert z.status is e.status, (text, z.message, e.message)
        if z.status is not VerdictStatus.PROVED:
            return
        assert z.certificate is not None and recheck(z.certificate), z.message
        (a,) = check_properties(with_property(m, text), engine="explicit")
        if a.status is VerdictStatus.REFUTED:
            fair_only.append(text)
            if cvc5_available():
                answers = cvc5_recheck(z.certificate)
                assert all(x.answer == "unsat" for x in answers), answers

    pair()
    assert len(fair_only) >= 3, fair_only


@pytest.mark.slow
def test_fair_only_claims_never_prove_a_refuted_mutant() -> None:
    """Soundness, planted many times: for each random fair-only property (PROVED on fair runs,
    REFUTED on all runs), every mutant that moves one row's ok or fail successor and is
    REFUTED on fair runs is not proved by the good mission's claims (the checks regenerated
    around the mutant's relation answer sat somewhere, or cannot be stated)."""
    tally = {"fair-only": 0, "rejected": 0}

    @settings(max_examples=200, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
    @given(st.data())
    def pair(data: st.DataObject) -> None:
        src = data.draw(format_mission_texts(max_rows=4))
        if data.draw(st.booleans()):
            src = re.sub(r", retries: \d+(, exhausted: \d+)?", "", src)
        m = load_mission_text(src, "random.yaml")
        text = data.draw(st.sampled_from(LIVE) | formulas(m))
        (z,) = check_properties(with_property(m, text, fair=True), engine="z3")
        (a,) = check_properties(with_property(m, text), engine="explicit")
        if z.status is not VerdictStatus.PROVED or a.status is not VerdictStatus.REFUTED:
            return
        assert z.certificate is not None, z.message
        tally["fair-only"] += 1
        claims, rmax = certificate_claims(z.certificate)
        lines = src.splitlines()
        for k, line in enumerate(lines):
            for key in ("ok", "fail"):
                found = re.search(rf"\b{key}: (\d+)", line)
                if found is None or "primitive: START" in line:
                    continue
                for new in (r.id for r in m.rows if str(r.id) != found.group(1)):
                    edited = line[:found.start(1)] + str(new) + line[found.end(1):]
                    try:
                        mu = load_mission_text("\n".join(lines[:k] + [edited] + lines[k + 1:])
                                               + "\n", "mutant.yaml")
                    except MissionError:
                        continue  # e.g. a CHANGE row's ok pointing at itself
                    mu = with_property(mu, text, fair=True)
                    (r,) = check_properties(mu, engine="explicit")
                    if r.status is not VerdictStatus.REFUTED:
                        continue
                    try:
                        cert = _scripts(mu, claims, rmax)
                    except (ValueError, KeyError):
                        continue
                    assert not recheck(cert), (text, edited)
                    tally["rejected"] += 1

    pair()
    assert tally["fair-only"] >= 3 and tally["rejected"] >= 10, tally
