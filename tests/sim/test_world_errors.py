"""A bad world file gets a located error: file, line, column, field, message — on one line."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.world_loader import DEFAULT_WORLD, load_world, parse_world
from spec.errors import SpecError

OFFICE = DEFAULT_WORLD.read_text()


def _error(text: str) -> SpecError:
    with pytest.raises(SpecError) as info:
        parse_world(text, "bad.yaml")
    return info.value


def _line_of(text: str, needle: str) -> int:
    for i, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return i
    raise AssertionError(needle)


def test_the_default_office_parses() -> None:
    assert parse_world(OFFICE, "office.yaml").name == "office"


def test_unknown_field_is_located_with_a_suggestion() -> None:
    text = OFFICE.replace("    stand_distance: 0.75\n", "    stand_distnce: 0.75\n", 1)
    err = _error(text)
    assert err.location.file == "bad.yaml"
    assert err.location.line == _line_of(text, "stand_distnce")
    assert err.field == "shelves[0].stand_distnce"
    assert "did you mean 'stand_distance'" in err.message
    assert err.one_line().startswith(f"bad.yaml:{err.location.line}:5: shelves[0].stand_distnce:")


def test_book_missing_from_the_catalogue() -> None:
    text = OFFICE.replace("[b07, b08, b09,", "[b07, b08, zz99,", 1)
    err = _error(text)
    assert err.location.line == _line_of(text, "zz99")
    assert err.field == "shelves[1].rows[1][2]"
    assert "zz99" in err.message


def test_wrong_type_names_the_field() -> None:
    text = OFFICE.replace("height: 1.6\n", "height: tall\n", 1)
    err = _error(text)
    assert err.field == "shelves[0].height" and "number" in err.message
    assert err.location.line == _line_of(text, "height: tall")


def test_overlapping_furniture_is_refused() -> None:
    text = OFFICE.replace("{name: table, x: 3.6, y: 3.0,", "{name: table, x: 6.2, y: 1.6,", 1)
    err = _error(text)
    assert "overlaps" in err.message and err.field.startswith("obstacles[")
    assert err.location.line == _line_of(text, "name: cabinet") or err.location.line == \
        _line_of(text, "name: table")


def test_a_row_too_wide_for_its_board() -> None:
    text = OFFICE.replace("book_gap: 0.04", "book_gap: 0.19", 1)
    err = _error(text)
    assert err.field == "shelves[0].rows[0]" and "wide" in err.message


def test_target_not_in_catalogue() -> None:
    text = OFFICE.replace("target: b09", "target: nope", 1)
    err = _error(text)
    assert err.field == "target" and err.location.line == _line_of(text, "target: nope")


def test_landmark_off_its_wall() -> None:
    text = OFFICE.replace("wall: north, along: 7.0", "wall: north, along: 9.5", 1)
    err = _error(text)
    assert err.field.startswith("landmarks[") and err.field.endswith(".along")


def test_missing_file_and_bad_yaml(tmp_path: Path) -> None:
    with pytest.raises(SpecError) as info:
        load_world(tmp_path / "none.yaml")
    assert "cannot read" in info.value.message
    bad = tmp_path / "broken.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(SpecError) as info:
        load_world(bad)
    assert info.value.location.file == str(bad) and info.value.location.line >= 1


def test_desk_books_start_on_the_desk_and_leave_their_slot_empty() -> None:
    from sim.world import book_placements, home_slot

    world = parse_world(OFFICE.replace("target: b09\n", "target: b09\ndesk_books: [b09]\n"), "w.yaml")
    on_desk = [p for p in book_placements(world) if p.book.id == "b09"]
    assert len(on_desk) == 1 and on_desk[0].shelf == ""
    assert abs(on_desk[0].z - (world.desk.height + on_desk[0].book.height / 2)) < 1e-9
    slot = home_slot(world, "b09")
    assert (slot.shelf, slot.board, slot.slot) == ("shelf_b", 1, 2)
    # the neighbours keep their places: the slot is the gap it goes back to
    plain = {p.book.id: (p.x, p.y) for p in book_placements(parse_world(OFFICE, "o.yaml"))}
    moved = {p.book.id: (p.x, p.y) for p in book_placements(world)}
    assert all(moved[b] == plain[b] for b in plain if b != "b09")


@pytest.mark.parametrize(("entry", "message"), [
    ("desk_books: [zz9]\n", "book 'zz9' is in no shelf row"),
    ("desk_books: [b09, b09]\n", "book 'b09' is listed twice"),
    ("desk_books: b09\n", "expected a list of book ids"),
])
def test_a_bad_desk_book_is_located(entry: str, message: str) -> None:
    text = OFFICE.replace("target: b09\n", "target: b09\n" + entry)
    err = _error(text)
    assert err.location.line == _line_of(text, "desk_books")
    assert err.field.startswith("desk_books") and message in err.message, err.one_line()


def test_a_mission_variant_keeps_a_desk_books_home_slot() -> None:
    """Campaign worlds move the target to a random shelf; a book on the desk must keep the
    slot its mission returns it to (the control: a shelved target is moved for some seed)."""
    from sim.world import home_slot
    from sim.world_variants import mission_variant

    plain = parse_world(OFFICE, "o.yaml")
    on_desk = parse_world(OFFICE.replace("target: b09\n", "target: b09\ndesk_books: [b09]\n"),
                          "w.yaml")
    assert all(home_slot(mission_variant(on_desk, s), "b09").shelf == "shelf_b"
               for s in range(12))
    assert any(mission_variant(plain, s).target_shelf() != "shelf_b" for s in range(12))
