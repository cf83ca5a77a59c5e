"""Temporal properties and the safe give-up (issue 14): the language, the shipped book
mission's proofs, Table 1's lasso, planted mutations per pattern with replayed
counterexamples, certificates (with a tampered control)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

from planner.executor import RunStatus
from proofs.check import check
from proofs.engines.ltl_lasso import holds_on_trace
from proofs.engines.property_check import check_properties
from proofs.evidence.certificates import recheck
from proofs.evidence.traces import replay
from proofs.verdict import Certificate, Verdict, VerdictStatus
from spec import ltl
from spec.errors import Location, SpecError
from spec.expr import BOOL
from spec.loader import load_mission_text
from spec.patterns import PATTERNS, SCOPES
from spec.properties import parse_formula
from tests.unit.property_helpers import (
    BOOK,
    FAIR_ROW,
    RESPONSE,
    ROOT,
    book,
    book_text_with,
    replay_on_abstract,
    table1_with,
    unrolled,
)

_TYPES = {"p": BOOL, "q": BOOL, "r": BOOL, "s": BOOL}
_LOC = Location("m.yaml", 3, 5)


def _parse(text: str) -> ltl.Formula:
    return parse_formula(text, _TYPES, _LOC, "properties.x")[0]


# ---------------------------------------------------------------- the language


def test_operators_parse_and_print_back() -> None:
    for text in ["always (p implies eventually q)", "p until q", "p release q", "p unless q",
                 "next next p", "within 3 steps p", "not (p and q) or always r"]:
        f = _parse(text)
        assert _parse(ltl.render_ltl(f)) == f, text


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_every_pattern_and_scope_expands_to_printable_ltl(pattern: str) -> None:
    args = "p" if PATTERNS[pattern] == 1 else "p, s"
    for scope, n in SCOPES.items():
        suffix = "" if scope == "globally" else f" {scope}(q)" if n == 1 else f" {scope}(q, r)"
        if scope == "globally":
            suffix = " globally"
        f, used = parse_formula(f"{pattern}({args}){suffix}", _TYPES, _LOC, "properties.x")
        assert used == f"{pattern} {scope}"
        printed = ltl.render_ltl(f)
        assert _parse(printed) == f, printed
        assert pattern not in printed  # the expansion is plain LTL


def test_dwyer_response_globally_is_the_catalogue_formula() -> None:
    f = _parse("response(p, s)")
    assert ltl.render_ltl(f) == "always (not p or eventually s)"
    assert ltl.render_ltl(_parse("precedence(s, p)")) == "not p unless s"


@pytest.mark.parametrize("text, col, message", [
    ("always (p and", 14, "expected an atom"),
    ("response(p)", 1, "takes 2 formulas"),
    ("eventually zz", 12, "unknown"),
    ("within 500 steps p", 8, "within at most"),
    ("absence(p) before(q) within 2 steps", 22, "bounds response and existence"),
])
def test_bad_formulas_are_located(text: str, col: int, message: str) -> None:
    with pytest.raises(SpecError) as err:
        _parse(text)
    assert message in err.value.message
    assert err.value.location.line == 3
    assert err.value.location.col == 5 + col - 1


def test_cli_bad_property_is_one_located_line_and_exit_2(tmp_path: object) -> None:
    text = BOOK.read_text().replace("absence(primitive == SEARCH and holding)",
                                    "absence(primitive == SERCH and holding)")
    path = os.path.join(str(tmp_path), "bad.yaml")
    with open(path, "w") as fh:
        fh.write(text)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "aprim", "check", path], capture_output=True,
                          text=True, env=env, cwd=str(ROOT), timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "properties.search_never_holding" in lines[0] and "SERCH" in lines[0]
    assert lines[0].startswith(f"{path}:")


def test_run_atoms_spent_needs_a_budget() -> None:
    base = BOOK.read_text()
    head = base[:base.index("\nproperties:\n") + 1]
    load_mission_text(head + "properties:\n  x: always spent(5) <= 3\n", "ok.yaml")
    with pytest.raises(SpecError, match="no retry budget"):
        load_mission_text(head + "properties:\n  x: always spent(2) <= 3\n", "bad.yaml")


# ---------------------------------------------------------------- the book mission

_REQUIRED = {"property:hold_until_release", "property:search_never_holding",
             "property:change_after_failed_search", "giveup"}


def test_book_mission_proves_its_properties_and_the_safe_giveup() -> None:
    verdicts = check_properties(book(), engine="explicit")
    names = {v.obligation for v in verdicts}
    assert _REQUIRED <= names and len(names) >= 6
    bad = [(v.obligation, v.message) for v in verdicts if v.status is not VerdictStatus.PROVED]
    assert not bad
    giveup = next(v for v in verdicts if v.obligation == "giveup")
    # a primitive's own Give up is information, not the obligation
    assert any("row 5 MOVE_TO(GOAL)" in w and "emergency stop" in w for w in giveup.warnings)


def test_book_mission_before_the_repair_gives_up_holding() -> None:
    """Control: the table as it was before issue 14 (row 6's Fail and row 5's exhausted
    budget went to row 9 and GIVEUP with the book) refutes the safe give-up."""
    m = book_text_with([("fail: 6, retries: 2, exhausted: 11}", "fail: 9}"),
                        ("retries: 3, exhausted: 11}", "retries: 3, exhausted: 9}"),
                        ("primitive: MOVE_TO, param: START, pre: not holding,",
                         "primitive: MOVE_TO, param: START,")],
                       {"hold_until_release": RESPONSE})
    verdicts = {v.obligation: v for v in check_properties(m, engine="explicit")}
    assert verdicts["giveup"].status is VerdictStatus.REFUTED
    (trace,) = verdicts["giveup"].traces
    assert trace.steps[-1].row == 8 and dict(trace.steps[-1].values)["holding"] is True
    assert verdicts["property:hold_until_release"].status is VerdictStatus.REFUTED


def test_table1_refutes_the_response_property_with_a_lasso() -> None:
    m = table1_with({"hold_until_release": RESPONSE})
    for engine in ("explicit", "z3"):
        (v,) = check_properties(m, engine=engine)
        assert v.status is VerdictStatus.REFUTED, v.message
        (trace,) = v.traces
        assert trace.loop_start is not None and "lasso" in v.message
        assert replay(m, trace) is None
        assert not holds_on_trace(m, m.properties[0].formula, trace)
        looped = trace.steps[trace.loop_start:]
        assert all(s.row == 5 and s.outcome is not None and s.outcome.value == "fail"
                   for s in looped)


def test_check_json_lists_property_obligations() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "aprim", "check", "--engine", "explicit",
                           "--json", str(BOOK)], capture_output=True, text=True, env=env,
                          cwd=str(ROOT), timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    text = json.dumps(data)
    for name in _REQUIRED:
        assert name in text


# ---------------------------------------------------------------- planted mutations

_MUTANTS = {
    "absence": ("absence(primitive == SEARCH and holding)",
                [("fail: 5, retries: 3, exhausted: 11}", "fail: 2, retries: 3, exhausted: 11}"),
                 ("pre: at == shelf and not holding, post: located", "post: located")]),
    "universality": ("universality(holding implies at != start)",
                     [("retries: 3, exhausted: 11}", "retries: 3, exhausted: 9}"),
                      ("primitive: MOVE_TO, param: START, pre: not holding,",
                       "primitive: MOVE_TO, param: START,")]),
    "existence": ("existence(primitive == GOAL or primitive == GIVEUP)",
                  [("ok: 2, fail: 1, retries: 3}", "ok: 2, fail: 1}")]),
    "response": (RESPONSE, [("fail: 6, retries: 2, exhausted: 11}", "fail: 6}")]),
    "precedence": ("precedence(located, primitive == PICK_OUT)",
                   [("not located and not near, ok: 2", "not located and near, ok: 4")]),
}


def _only(verdicts: tuple[Verdict, ...], name: str) -> list[Verdict]:
    return [v for v in verdicts if v.obligation == name]


@pytest.mark.parametrize("pattern", sorted(_MUTANTS))
def test_planted_mutation_per_pattern_is_refuted_and_replays(pattern: str) -> None:
    formula, mutation = _MUTANTS[pattern]
    original = book_text_with([], {"p": formula})
    (ok,) = _only(check_properties(original, engine="explicit"), "property:p")
    assert ok.status is VerdictStatus.PROVED, ok.message  # control: the shipped table satisfies it
    mutant = book_text_with(mutation, {"p": formula})
    (v,) = _only(check_properties(mutant, engine="explicit"), "property:p")
    assert v.status is VerdictStatus.REFUTED, v.message
    (trace,) = v.traces
    assert replay(mutant, trace) is None                       # explicit semantics
    assert not holds_on_trace(mutant, mutant.properties[0].formula, trace)
    rows, run = replay_on_abstract(mutant, trace)               # the abstract backend
    want = [r for r, _ in unrolled(trace, 3)]
    if trace.loop_start is not None:  # the last outcome leads back into the loop
        want.append(trace.steps[trace.loop_start].row)
    assert rows == want[:len(rows)]
    if len(rows) < len(want):  # the run-time monitor stopped it at the bad prefix
        assert run.status is RunStatus.VIOLATION and run.violation is not None
        assert run.violation.check == "property:p"


# ---------------------------------------------------------------- certificates


def test_certificates_recheck_and_a_tampered_one_does_not() -> None:
    m = table1_with({"search_never_holding": "absence(primitive == SEARCH and holding)",
                     "pick_after_located": "precedence(located, primitive == PICK_OUT)"})
    report = check(m)
    props = [v for v in report.verdicts if v.obligation.startswith("property:")]
    assert props and all(v.status is VerdictStatus.PROVED for v in props)
    for v in props:
        assert v.certificate is not None and v.certificate.kind == "ltl-invariant"
        assert recheck(v.certificate)
        # planted: the start's invariant claimed false -> initiation fails
        broken = Certificate(v.certificate.kind, tuple(
            re.sub(r"(define-fun \|pinv 0 none (\d+)\| \(.*?\) Bool ).*\)$", r"\1false)", s,
                   flags=re.M) for s in v.certificate.smtlib))
        assert broken != v.certificate and not recheck(broken)


def test_fairness_is_owed_only_where_success_is_possible() -> None:
    """Regression: the Streett refinement removed *every* state of an unfair row. Row 1 can
    succeed only when x holds; the loop 1 (x false) -fail-> 3 -ok (x false)-> 1 never owes
    row 1 a Success, so it is a fair run that never ends: REFUTED (it was PROVED). Control:
    with row 3's ok keeping x true, every loop enters row 1 where it can succeed: PROVED."""
    m = load_mission_text(FAIR_ROW.replace("POST", "not x"), "fair_row.yaml")
    (v,) = check_properties(m, engine="explicit")
    assert v.status is VerdictStatus.REFUTED and "fair runs" in v.message, v.message
    (trace,) = v.traces
    assert trace.loop_start is not None and replay(m, trace) is None
    assert not holds_on_trace(m, m.properties[0].formula, trace)
    loop = trace.steps[trace.loop_start:]
    assert all(s.row != 1 or dict(s.values)["x"] is False for s in loop)
    control = load_mission_text(FAIR_ROW.replace("POST", "x"), "fair_row.yaml")
    (c,) = check_properties(control, engine="explicit")
    assert c.status is VerdictStatus.PROVED, c.message


def test_fair_runs_on_request() -> None:
    """Table 1's MOVE_TO(GOAL) Fail loop is unfair; under fairness the response property is
    refuted only by a run that stops (RELEASE fails, row 9, GIVEUP holding)."""
    m = table1_with({"resp": "{formula: '" + RESPONSE + "', fair: true}"})
    (v,) = check_properties(m, engine="explicit")
    assert v.status is VerdictStatus.REFUTED and "fair runs" in v.message
    (trace,) = v.traces
    assert trace.loop_start is None and trace.steps[-1].row == 8
    m2 = table1_with({"goal": "{formula: 'eventually primitive == GOAL or "
                              "eventually primitive == GIVEUP', fair: true}"})
    (v2,) = check_properties(m2, engine="explicit")
    all_runs = table1_with({"goal": "eventually primitive == GOAL or "
                                    "eventually primitive == GIVEUP"})
    (v3,) = check_properties(all_runs, engine="explicit")
    assert v3.status is VerdictStatus.REFUTED  # the Fail self-loops run forever
    assert v2.status is VerdictStatus.REFUTED  # row 10 CHANGE is stuck: a run may stop there
