"""Fuzzed bad input: random bytes, broken YAML, deep nesting, alias bombs, expressions that try
to reach Python. Always a located SpecError — never another exception, never a side effect."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spec.errors import SpecError
from spec.loader import load_mission_text

BOOK = Path("spec/missions/book_fetch.yaml").read_text()
LOCATED = re.compile(r"^m\.yaml(:\d+:\d+)?: ")


def _assert_located_or_loads(data: str | bytes) -> None:
    try:
        load_mission_text(data, "m.yaml")
    except SpecError as exc:
        line = exc.one_line()
        assert LOCATED.match(line), line
        assert "\n" not in line


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=400))
def test_random_bytes(data: bytes) -> None:
    _assert_located_or_loads(data)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, len(BOOK) - 1), st.integers(1, 30),
       st.text(alphabet=st.characters(codec="utf-8"), max_size=12))
def test_mutated_book_mission(at: int, cut: int, insert: str) -> None:
    _assert_located_or_loads(BOOK[:at] + insert + BOOK[at + cut:])


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=60))
def test_random_expressions(text: str) -> None:
    doc = BOOK.replace("post: located,", "post: " + repr(text) + ",", 1)
    _assert_located_or_loads(doc)


@pytest.mark.parametrize("depth", [70, 1000, 100_000])
def test_deep_nesting(depth: int) -> None:
    with pytest.raises(SpecError) as info:
        load_mission_text("a: " + "[" * depth + "]" * depth, "m.yaml")
    assert LOCATED.match(info.value.one_line())


def test_alias_bomb() -> None:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    with pytest.raises(SpecError) as info:
        load_mission_text("\n".join(lines), "m.yaml")
    assert "aliases" in info.value.one_line()


@pytest.mark.parametrize(
    "expr",
    [
        "__import__('os').system('touch pwned')",
        "().__class__.__bases__[0]",
        "open('x', 'w')",
        "at == shelf; import os",
        "lambda: 1",
        "holding if true else false",
        "eval('1')",
    ],
)
def test_expressions_cannot_reach_python(expr: str, tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    doc = BOOK.replace("pre: holding,", "pre: " + repr(expr) + ",", 1)
    with pytest.raises(SpecError) as info:
        load_mission_text(doc, "m.yaml")
    assert re.match(r"^m\.yaml:\d+:\d+: row 5 \(MOVE_TO\)\.pre: ", info.value.one_line())
    assert list(tmp_path.iterdir()) == []


def test_python_tags_are_refused() -> None:
    with pytest.raises(SpecError):
        load_mission_text("mission: !!python/object/apply:os.system ['true']", "m.yaml")
