"""Mission files: the shipped ones load; every kind of bad input is a located SpecError."""

from __future__ import annotations

import re

import pytest

from spec.errors import SpecError
from spec.expr import EnumType, IntType
from spec.loader import load_mission, load_mission_text
from spec.model import RowKind

GOOD = """\
mission: tiny
vars:
  at: {type: enum, values: [a, b], init: a, physical: true}
  n:  {type: int, min: 0, max: 2, init: 2}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: B, post: at == b, ok: 2, fail: 1, retries: 2}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
"""


def test_book_missions_load() -> None:
    m = load_mission("spec/missions/book_fetch.yaml")
    assert m.name == "book_fetch"
    assert [r.id for r in m.rows] == list(range(12))
    assert m.row(5).exhausted == 11  # issue 14: put the book down before returning
    assert m.row(1).exhausted == 8  # default: the GIVEUP row
    assert m.row(10).kind is RowKind.DECISION and not m.row(10).can_give_up
    assert isinstance(m.var("shelves_left").type, IntType)
    assert isinstance(m.var("at").type, EnumType)
    t1 = load_mission("spec/missions/book_fetch_table1.yaml")
    assert t1.row(10).ok is None and t1.row(10).fail is None


def test_good_text_loads() -> None:
    m = load_mission_text(GOOD, "tiny.yaml")
    assert m.start.id == 0 and m.giveup.id == 3
    assert m.row(1).retries == 2 and m.row(1).exhausted == 3


def _error(text: str) -> str:
    with pytest.raises(SpecError) as info:
        load_mission_text(text, "m.yaml")
    return info.value.one_line()


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (("post: at == b", "post: at == c"), r"^m.yaml:7:\d+: row 1 \(MOVE_TO\).post: 'c' is not a value"),
        (("post: at == b", "pre: hold"), r"^m.yaml:7:\d+: row 1 \(MOVE_TO\).pre: unknown variable 'hold'"),
        (("ok: 2, fail: 1", "ok: 9, fail: 1"), r"^m.yaml:7:\d+: row 1 \(MOVE_TO\).ok: unknown successor row 9"),
        (("{id: 2, primitive: GOAL}", "{id: 1, primitive: GOAL}"),
         r"^m.yaml:8:\d+: row 1 \(GOAL\).id: duplicate row id 1"),
        (("  - {id: 0, primitive: START, ok: 1}\n", ""), r"^m.yaml:\d+:\d+: rows: needs exactly one START"),
        (("  - {id: 3, primitive: GIVEUP}\n", ""), r"rows: needs a GIVEUP row"),
        (("  - {id: 2, primitive: GOAL}\n", ""), r"rows: needs a GOAL row"),
        (("retries: 2}", "retries: 2, on_fail: at == a}"),
         r"row 1 \(MOVE_TO\).on_fail: a Fail effect may change knowledge variables only"),
        (("init: 2}", "init: 5}"), r"^m.yaml:4:\d+: vars.n.init: 5 is outside 0..2"),
        (("type: int", "type: float"), r"vars.n.type: unknown type 'float'"),
        (("param: B,", "param: B, colour: red,"), r"row 1 \(MOVE_TO\).colour: unknown field"),
        (("post: at == b", "post: at < b"), r"row 1 \(MOVE_TO\).post: '<' needs integers"),
        (("post: at == b", "pre: old(at) == a"), r"row 1 \(MOVE_TO\).pre: old\(...\) is only allowed"),
        (("retries: 2}", "retries: -1}"), r"row 1 \(MOVE_TO\).retries: a budget cannot be negative"),
        (("{id: 2, primitive: GOAL}", "{id: 2, primitive: GOAL, ok: 1}"),
         r"row 2 \(GOAL\).ok: a GOAL row ends the run"),
        (("primitive: MOVE_TO", "primitive: move_to"), r"row 1 \(move_to\).primitive: a primitive name"),
        (("mission: tiny", "mission: [1]"), r"^m.yaml:1:10: mission: expected a single value"),
        (("post: at == b", "post: __import__('os').system('true')"),
         r"row 1 \(MOVE_TO\).post: unexpected character"),
    ],
)
def test_located_errors(edit: tuple[str, str], expected: str) -> None:
    old, new = edit
    assert old in GOOD
    message = _error(GOOD.replace(old, new, 1))
    assert re.search(expected, message), message
    assert "\n" not in message


def test_expression_column_points_inside_the_text() -> None:
    message = _error(GOOD.replace("post: at == b", "post: at == b and not hold"))
    # line 7 is the MOVE_TO row; the column is where 'hold' starts
    line = GOOD.splitlines()[6].replace("post: at == b", "post: at == b and not hold")
    col = line.index("hold") + 1
    assert message.startswith(f"m.yaml:7:{col}: row 1 (MOVE_TO).post: unknown variable 'hold'"), message


def test_missing_file_is_located() -> None:
    with pytest.raises(SpecError) as info:
        load_mission("does/not/exist.yaml")
    assert info.value.one_line().startswith("does/not/exist.yaml: cannot read")


def test_a_row_is_named_by_its_id_not_its_position() -> None:
    """The second row in the file has id 10: errors say ``row 10 (CHANGE)``, not ``rows[1]``."""
    text = GOOD.replace("id: 1,", "id: 10,", 1).replace("ok: 1", "ok: 10", 1)
    message = _error(text.replace("post: at == b", "post: at == b and not hold"))
    assert "row 10 (MOVE_TO).post: unknown variable 'hold'" in message, message
    assert "rows[" not in message
    message = _error(text.replace("fail: 1,", "fail: 7,"))
    assert "row 10 (MOVE_TO).fail: unknown successor row 7" in message, message
