"""Mutations of the repaired book mission: each breaks a contract and must be caught."""

from __future__ import annotations

from pathlib import Path

import pytest

from proofs import VerdictStatus, check
from proofs.evidence.traces import replay
from spec.loader import load_mission_text

BOOK = (Path(__file__).resolve().parents[2] / "spec" / "missions" / "book_fetch.yaml").read_text()


def mutate(old: str, new: str) -> str:
    assert BOOK.count(old) == 1, old
    return BOOK.replace(old, new)


MUTANTS = {
    # deleting a budget: MOVE_TO may fail and retry itself forever
    "no budget on row 1": (mutate("fail: 1, retries: 3}", "fail: 1}"), "termination"),
    "no budget on row 5": (mutate("fail: 5, retries: 3, exhausted: 11}", "fail: 5}"),
                           "termination"),
    "no budget on row 3": (mutate("ok: 4, fail: 2, retries: 3}", "ok: 4, fail: 2}"),
                           "termination"),
    # breaking a restore: MOVE_TO's Fail goes to SEARCH, whose pre only holds after the post
    "fail successor needs the post": (mutate("ok: 2, fail: 1, retries: 3}",
                                             "ok: 2, fail: 2, retries: 3}"), "no-stuck"),
    # breaking a restore: APPROACH demands 'not near', but PICK_OUT's Fail restores near
    "pre broken by restore": (mutate("pre: at == shelf and located and not holding,",
                                     "pre: at == shelf and located and not holding and not near,"),
                              "no-stuck"),
    # weakening a post: PICK_OUT no longer says the hand left the near pose
    "weaker PICK_OUT post": (mutate("post: holding and not near,", "post: holding,"),
                             "invariant:hand_empty_or_holding_book"),
    # weakening a post: RELEASE no longer says the book left the hand
    "weaker RELEASE post": (mutate("post: not holding, ok: 7", "post: true, ok: 7"), "goal"),
    # weakening a post: CHANGE no longer counts shelves down, SEARCH/CHANGE loop forever
    "weaker CHANGE post": (mutate("post: shelves_left == old(shelves_left) - 1",
                                  "post: shelves_left <= old(shelves_left)"), "termination"),
}


@pytest.mark.parametrize("engine", ["z3", "explicit"])
@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_mutant_is_caught(name: str, engine: str) -> None:
    text, obligation = MUTANTS[name]
    mission = load_mission_text(text, "mutant.yaml")
    report = check(mission, engine=engine)
    verdict = next(v for v in report.verdicts if v.obligation == obligation)
    assert verdict.status is VerdictStatus.REFUTED, (name, verdict.message)
    assert verdict.traces
    for trace in verdict.traces:
        assert replay(mission, trace) is None, trace.render()
    assert report.exit_code() == 1


def test_fail_successor_trace_shows_the_restore() -> None:
    mission = load_mission_text(MUTANTS["fail successor needs the post"][0], "mutant.yaml")
    verdict = check(mission).verdicts[2]
    last = verdict.traces[0].steps[-1]
    assert last.row == 2 and dict(last.values)["at"] == "start"
    assert verdict.traces[0].stuck is not None and "precondition" in verdict.traces[0].stuck
    row2 = mission.row(2)
    assert row2.pre is not None and verdict.location == row2.pre.loc


@pytest.mark.parametrize(("name", "core"), [
    ("pre broken by restore", ("rows[3].post", "rows[4].restore")),
    ("fail successor needs the post", ("init", "rows[0].frame", "rows[1].restore")),
    # RELEASE's pre says the hand holds the book; with no post it still does at GOAL
    ("weaker RELEASE post", ("rows[6].frame", "rows[6].pre")),
])
def test_unsat_core_names_the_contracts(name: str, core: tuple[str, ...]) -> None:
    """The z3 engine says which contracts force the counterexample (a minimal unsat core)."""
    text, obligation = MUTANTS[name]
    report = check(load_mission_text(text, "mutant.yaml"))
    verdict = next(v for v in report.verdicts if v.obligation == obligation)
    assert verdict.core == core
    mission = load_mission_text(text, "mutant.yaml")
    shown = [f"row {c[5:c.index(']')]} ({mission.row(int(c[5:c.index(']')])).label}){c[c.index(']') + 1:]}"
             if c.startswith("rows[") else c for c in core]
    assert verdict.message.endswith("forced by " + ", ".join(shown)), verdict.message


def test_termination_proof_uses_a_ranking_function() -> None:
    report = check(load_mission_text(BOOK, "book.yaml"))
    term = next(v for v in report.verdicts if v.obligation == "termination")
    assert term.certificate is not None
    assert any("ranking function" in n for n in term.certificate.notes)
    assert any("rank decreases" in s for s in term.certificate.smtlib)
