"""``export(mission, to=...)``: every format, the counterexample drawing, and its errors."""

from __future__ import annotations

import re
import shutil

import pytest
import z3

from proofs import check
from proofs.export import FORMATS, export
from proofs.export.dot import to_dot
from proofs.export.guarded_commands import GuardedMission, simplify
from spec.expr import BOOL, BoolOp, Const, Not, Var
from spec.loader import load_mission_text
from tests.unit.crosscheck_helpers import shipped


def _mission(name: str):  # type: ignore[no-untyped-def]
    return next(m for m in shipped() if m.name == name)


def test_every_text_format_of_every_shipped_mission() -> None:
    for m in shipped():
        for fmt in ("promela", "prism", "mdp", "dot"):
            text = export(m, fmt)
            assert isinstance(text, str) and m.name in text, fmt


@pytest.mark.slow  # the SMT-LIB encoding of fetch_two alone takes ~13 s of CPU
def test_smtlib_of_every_shipped_mission() -> None:
    for m in shipped():
        text = export(m, "smtlib")
        assert isinstance(text, str) and m.name in text


def test_promela_has_one_location_per_row_and_both_claims() -> None:
    m = _mission("book_fetch")
    text = export(m, "promela")
    assert isinstance(text, str)
    for row in m.rows:
        assert f"m0_r{row.id}:" in text
    assert "ltl m0_terminates" in text and "ltl m0_goal_never" in text
    assert "m0_c_1 < 3" in text and "m0_c_1 >= 3" in text  # the budget of row 1


def test_prism_is_a_dtmc_only_with_rates() -> None:
    m = _mission("book_fetch")
    assert "\nmdp\n" in str(export(m, "prism"))  # the book mission has no rates
    rated = load_mission_text("""\
mission: rated
vars: {}
rates: {MOVE_TO: {ok: 0.9, fail: 0.1}}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, ok: 2, fail: 1, retries: 1}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
""", "rated.yaml")
    text = str(export(rated, "prism"))
    assert "\ndtmc\n" in text and "0.9/" in text
    assert "\nmdp\n" in str(export(rated, "mdp"))


@pytest.mark.parametrize(("name", "obligations"), [
    ("book_fetch_table1", ["reachable", "no-stuck", "termination", "goal"]),
    pytest.param("book_fetch", ["reachable", "no-stuck", "termination", "goal",
                                "invariant:hand_empty_or_holding_book"],
                 marks=pytest.mark.slow),  # its encoding takes ~5 s of CPU
])
def test_smtlib_text_is_one_valid_script_per_obligation(name: str,
                                                        obligations: list[str]) -> None:
    m = _mission(name)
    text = str(export(m, "smtlib"))
    names = re.findall(r"; ==== obligation (\S+)", text)
    assert names == obligations
    for part in text.split("(reset)\n"):
        s = z3.Solver()
        s.from_string(part)  # parses as SMT-LIB2
        assert len(s.assertions()) > 0


def test_dot_highlights_a_lasso() -> None:
    m = _mission("book_fetch_table1")
    (term,) = [v for v in check(m).verdicts if v.obligation == "termination"]
    lasso = next(t for t in term.traces if t.loop_start is not None)
    text = to_dot(m, lasso)
    assert "(repeats)" in text and "counterexample:" in text
    red = [ln for ln in text.splitlines() if "->" in ln and "color=red, penwidth=2.5" in ln]
    assert len(red) == len({(s.row, s.outcome) for s in lasso.steps if s.outcome})
    assert 'label="?"' in text  # row 10 has no successors
    assert "(repeats)" not in to_dot(m)


def test_dot_marks_the_stuck_row() -> None:
    m = _mission("book_fetch_table1")
    (term,) = [v for v in check(m).verdicts if v.obligation == "termination"]
    stuck = next(t for t in term.traces if t.stuck)
    text = to_dot(m, stuck)
    assert re.search(r"r10 \[[^]]*color=red, penwidth=3", text)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_png_and_svg_pictures() -> None:
    m = _mission("book_fetch_table1")
    (term,) = [v for v in check(m).verdicts if v.obligation == "termination"]
    png = export(m, "png", term.traces[0])
    assert isinstance(png, bytes) and png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000
    svg = export(m, "svg", term.traces[0])
    assert isinstance(svg, bytes) and b"<svg" in svg and b"MOVE_TO" in svg


def test_unknown_format() -> None:
    with pytest.raises(ValueError, match="unknown export format 'pdf'"):
        export(_mission("book_fetch"), "pdf")
    assert set(FORMATS) >= {"promela", "prism", "smtlib", "dot", "png"}


def test_simplify_folds_constants_only() -> None:
    x = Var("x")
    assert simplify(BoolOp("and", (Const(True, BOOL), x))) == x
    assert simplify(BoolOp("or", (x, Const(True, BOOL)))) == Const(True, BOOL)
    assert simplify(Not(Not(x))) == x
    assert simplify(BoolOp("implies", (Const(False, BOOL), x))) == Const(True, BOOL)


def test_branches_enumerate_exactly_the_post_states() -> None:
    """CHANGE's post 'shelves_left == old(shelves_left) - 1' leaves one vector per value."""
    m = _mission("book_fetch")
    g = GuardedMission(m)
    (ok,) = [mv for mv in g.moves[10] if mv.kind == "ok"]
    assert [b.assign for b in ok.branches] == [(("shelves_left", v),) for v in range(4)]
