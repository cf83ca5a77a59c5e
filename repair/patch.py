"""Writing a repair back into the user's YAML text: a text patch, so comments, key order and
layout stay as the user wrote them, and a unified diff of it.

Only the touched scalars change; a missing key is added at the end of its row (inside the
braces of a flow mapping, on a new line of a block one); a counter variable is added at the
end of ``vars``.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable

import yaml

from repair.edits import Edit, counter_contracts
from spec.model import Mission

__all__ = ["patch_text", "unified_diff"]


class _Patch:
    def __init__(self, text: str) -> None:
        self.text = text
        self.ops: list[tuple[int, int, int, str]] = []  # (start, end, seq, replacement)

    def put(self, start: int, end: int, new: str) -> None:
        self.ops.append((start, end, len(self.ops), new))

    def result(self) -> str:
        out = self.text
        for start, end, _, new in sorted(self.ops, reverse=True):
            out = out[:start] + new + out[end:]
        return out


def _get(node: yaml.MappingNode, key: str) -> yaml.Node | None:
    for k, v in node.value:
        if isinstance(k, yaml.ScalarNode) and k.value == key:
            return v  # type: ignore[no-any-return]
    return None


def _set(patch: _Patch, node: yaml.MappingNode, key: str, value: str) -> None:
    existing = _get(node, key)
    if existing is not None:
        patch.put(existing.start_mark.index, existing.end_mark.index, value)
        return
    text = patch.text
    if node.flow_style:
        end = node.end_mark.index - 1  # the closing brace
        while end > 0 and text[end - 1] in " \t":
            end -= 1
        sep = ", " if node.value else ""
        patch.put(end, end, f"{sep}{key}: {value}")
    else:
        last = node.value[-1][1]
        indent = " " * node.value[0][0].start_mark.column
        patch.put(last.end_mark.index, last.end_mark.index, f"\n{indent}{key}: {value}")


def _scalar(value: int | str | None) -> str:
    return str(value) if isinstance(value, int) else json.dumps(value)


def patch_text(text: str, mission: Mission, edits: Iterable[Edit], budget: int) -> str:
    """``text`` (the source of ``mission``) with ``edits`` written into it."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(root, yaml.MappingNode):  # pragma: no cover - it loaded as a mission
        raise ValueError("a mission file is a mapping")
    rows_node = _get(root, "rows")
    vars_node = _get(root, "vars")
    assert isinstance(rows_node, yaml.SequenceNode) and isinstance(vars_node, yaml.MappingNode)
    nodes: dict[int, yaml.MappingNode] = {}
    for item in rows_node.value:
        rid = _get(item, "id")
        if isinstance(item, yaml.MappingNode) and isinstance(rid, yaml.ScalarNode):
            nodes[int(rid.value)] = item
    patch = _Patch(text)
    for e in sorted(edits, key=Edit.sort_key):
        node = nodes[e.row]
        row = mission.row(e.row)
        if e.field == "retries":
            _set(patch, node, "retries", str(e.value))
        elif e.field in ("exhausted", "ok", "fail"):
            _set(patch, node, e.field, str(e.value))
        elif e.field == "counter":
            assert isinstance(e.value, str)
            ok_if, post = counter_contracts(row, e.value)
            _set(patch, node, "ok_if", json.dumps(ok_if))
            _set(patch, node, "post", json.dumps(post))
            _set(patch, vars_node, e.value,
                 f"{{type: int, min: 0, max: {budget}, init: {budget}}}")
        elif e.field == "pre":
            _set(patch, node, "pre", _scalar("true" if e.value is None else e.value))
    return patch.result()


def unified_diff(before: str, after: str, name: str) -> str:
    """``--- a/name`` / ``+++ b/name`` unified diff of the two texts."""
    return "".join(difflib.unified_diff(before.splitlines(keepends=True),
                                        after.splitlines(keepends=True),
                                        f"a/{name}", f"b/{name}"))
