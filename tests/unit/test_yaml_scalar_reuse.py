"""Repeated scalars are constructed once per (tag, text) while reading (issue #20): the same
text under another tag (quoted, or a different implicit type) stays its own value, and every
occurrence keeps its own location."""

from __future__ import annotations

from spec.yaml_source import YMap, YScalar, YSeq, parse_yaml


def test_repeated_scalars_keep_their_type_and_location() -> None:
    text = "a: [1, '1', 1, true, 'true', true, 1.0, 1.0, null, ~, 2001-01-01, 2001-01-01]\n"
    top = parse_yaml(text, "t.yaml")
    assert isinstance(top, YMap)
    seq = top.get("a")
    assert isinstance(seq, YSeq)
    items = [n for n in seq.items if isinstance(n, YScalar)]
    values = [n.value for n in items]
    assert values == [1, "1", 1, True, "true", True, 1.0, 1.0, None, None, "2001-01-01",
                      "2001-01-01"]
    assert [type(v) for v in values[:6]] == [int, str, int, bool, str, bool]
    assert [n.loc.col for n in items[:3]] == [5, 8, 13]
    assert [n.plain for n in items[:3]] == [True, False, True]
