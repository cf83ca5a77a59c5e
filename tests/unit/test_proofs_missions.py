"""The shipped missions: the repaired book task proves, the paper's Table 1 fails as it should."""

from __future__ import annotations

from pathlib import Path

import pytest
import z3

from proofs import Trace, VerdictStatus, check, recheck, to_smtlib
from proofs.engines.explicit import check_explicit
from proofs.evidence.traces import replay
from proofs.verdict import Certificate, CheckReport
from spec.loader import load_mission
from spec.model import Mission

MISSIONS = Path(__file__).resolve().parents[2] / "spec" / "missions"
ENGINES = ("z3", "explicit")


def cycle_of(trace: Trace) -> frozenset[tuple[int, str, int]]:
    """The loop of a lasso as (row, outcome, next row) edges."""
    assert trace.loop_start is not None
    steps = trace.steps
    out = set()
    for i in range(trace.loop_start, len(steps)):
        nxt = steps[i + 1].row if i + 1 < len(steps) else steps[trace.loop_start].row
        outcome = steps[i].outcome
        assert outcome is not None
        out.add((steps[i].row, outcome.value, nxt))
    return frozenset(out)


@pytest.fixture(scope="module")
def book() -> Mission:
    return load_mission(MISSIONS / "book_fetch.yaml")


@pytest.fixture(scope="module")
def table1() -> Mission:
    return load_mission(MISSIONS / "book_fetch_table1.yaml")


@pytest.fixture(scope="module")
def reports(book: Mission, table1: Mission) -> dict[tuple[str, str], CheckReport]:
    return {(name, engine): check(m, engine=engine)
            for name, m in (("book", book), ("table1", table1)) for engine in ENGINES}


def by_name(report: CheckReport) -> dict[str, object]:
    return {v.obligation: v for v in report.verdicts}


@pytest.mark.parametrize("engine", ENGINES)
def test_book_fetch_proves_everything(reports: dict[tuple[str, str], CheckReport],
                                      engine: str) -> None:
    report = reports["book", engine]
    assert [v.obligation for v in report.verdicts] == [
        "well-formed", "reachable", "no-stuck", "termination", "goal",
        "invariant:hand_empty_or_holding_book", "giveup",  # issue 14: the safe give-up
        *(f"property:{p.name}" for p in report.mission.properties)]
    assert report.all_proved, [(v.obligation, v.message) for v in report.failed()]
    assert report.exit_code() == 0
    assert report.warnings == ()
    plan = report.verdicts[1].traces[0]
    assert [s.row for s in plan.steps] == [0, 1, 2, 3, 4, 5, 6, 7]
    assert replay(report.mission, plan) is None


def test_book_fetch_certificates_recheck(reports: dict[tuple[str, str], CheckReport]) -> None:
    report = reports["book", "z3"]
    # the engine's own obligations (the temporal ones of issue 14 have their own tests)
    certs = [v.certificate for v in report.verdicts[2:6]]
    assert all(c is not None and c.smtlib for c in certs)
    assert all(recheck(c) for c in certs if c is not None)
    term = report.verdicts[3].certificate
    assert term is not None and any("1 -retry-> 1" in n for n in term.notes)


def test_a_tampered_certificate_fails(reports: dict[tuple[str, str], CheckReport]) -> None:
    cert = reports["book", "z3"].verdicts[2].certificate
    assert cert is not None
    # Weaken one invariant to true: the script for that row must stop being unsat somewhere.
    bad = Certificate(cert.kind, cert.smtlib + (
        "(set-logic QF_LIA)\n(declare-fun x () Int)\n(assert (> x 0))\n(check-sat)\n",))
    assert not recheck(bad)
    assert not recheck(Certificate("broken", ("(assert (bogus",)))


@pytest.mark.parametrize("engine", ENGINES)
def test_table1_refutations(reports: dict[tuple[str, str], CheckReport], engine: str) -> None:
    report = reports["table1", engine]
    v = {x.obligation: x for x in report.verdicts}
    assert v["reachable"].status is VerdictStatus.PROVED
    assert v["goal"].status is VerdictStatus.PROVED
    stuck = v["no-stuck"]
    assert stuck.status is VerdictStatus.REFUTED
    assert stuck.traces[0].steps[-1].row == 10
    assert stuck.traces[0].stuck == "row 10 CHANGE(TARGET) has no successor on ok"
    term = v["termination"]
    assert term.status is VerdictStatus.REFUTED
    stuck_traces = [t for t in term.traces if t.stuck]
    lassos = [t for t in term.traces if t.loop_start is not None]
    assert [t.steps[-1].row for t in stuck_traces] == [10]
    assert sorted(map(sorted, map(cycle_of, lassos))) == sorted([
        [(1, "fail", 1)],
        [(5, "fail", 5)],
        [(2, "ok", 3), (3, "fail", 2)],
        [(3, "ok", 4), (4, "fail", 3)],
    ])
    for t in term.traces + stuck.traces:
        assert replay(report.mission, t) is None, t.render()
    assert "(repeats forever)" in lassos[0].render()
    assert report.exit_code() == 1


def test_explicit_state_cap_gives_unknown(book: Mission) -> None:
    result = check_explicit(book, max_states=50)
    assert not result.complete
    statuses = {v.obligation: v.status for v in result.verdicts}
    assert statuses["no-stuck"] is VerdictStatus.UNKNOWN
    assert statuses["termination"] is VerdictStatus.UNKNOWN
    assert "state cap" in result.verdicts[2].message


@pytest.mark.parametrize("name", ["table1", pytest.param("book", marks=pytest.mark.slow)])
def test_smtlib_export_solves(book: Mission, table1: Mission, name: str) -> None:
    # the book mission's five Horn problems take z3 ~10 s: the slow tier solves them
    expected = {
        "book": {"reachable": z3.unsat, "no-stuck": z3.sat, "termination": z3.sat,
                 "goal": z3.sat, "invariant:hand_empty_or_holding_book": z3.sat},
        "table1": {"reachable": z3.unsat, "no-stuck": z3.unsat, "termination": z3.unsat,
                   "goal": z3.sat},
    }
    for mission in ({"book": book, "table1": table1}[name],):
        scripts = to_smtlib(mission)
        assert set(scripts) == set(expected[name])
        for obligation, text in scripts.items():
            assert "(set-logic HORN)" in text
            solver = z3.SolverFor("HORN")
            solver.from_string(text)
            assert solver.check() == expected[name][obligation], (name, obligation)


def test_bad_arguments(book: Mission) -> None:
    with pytest.raises(ValueError):
        check(book, engine="bdd")
    with pytest.raises(ValueError):
        check(book, timeout=0)


def test_symbolic_path(book: Mission, table1: Mission, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the value graph out of reach, the all-Spacer path decides the shipped missions."""
    import proofs.engines.z3_engine as engine

    monkeypatch.setattr(engine, "MAX_VALUE_NODES", 0)
    assert check(book).all_proved
    statuses = {v.obligation: v.status for v in check(table1).verdicts}
    assert statuses["no-stuck"] is VerdictStatus.REFUTED and statuses["termination"] is VerdictStatus.REFUTED
