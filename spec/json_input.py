"""JSON and file input with caps: every read, number and nesting level a file can grow is bounded.

Python's ``json`` raises ``ValueError`` for an integer of more than 4,300 digits and
``RecursionError`` for deep nesting, and ``Path.read_bytes`` reads ``/dev/zero`` until memory
runs out. Here each of those is a located :class:`SpecError` (``file:line:col: message``)::

    data = read_capped("trace.jsonl", MAX_TRACE_BYTES, "trace")
    doc = loads_json(data.decode(), "cex.json")

Caps: :data:`MAX_JSON_DEPTH` nesting levels, :data:`MAX_INT_DIGITS` digits in an integer,
no ``NaN``/``Infinity`` (they are not JSON).
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path
from typing import Any

from spec.errors import Location, SpecError

__all__ = ["MAX_INT_DIGITS", "MAX_JSON_DEPTH", "json_location", "loads_json", "read_capped"]

MAX_JSON_DEPTH = 64
MAX_INT_DIGITS = 64


def read_capped(path: str | os.PathLike[str], cap: int, what: str) -> bytes:
    """Read at most ``cap`` bytes of ``path`` (a bigger file, a device, a directory or an
    unreadable path is a SpecError naming the file; the read itself is bounded)."""
    name = os.fspath(path)
    p = Path(path)
    try:
        if p.is_dir():
            raise SpecError(Location(name), "", "is a directory, not a file")
        if p.exists() and (stat.S_ISCHR(p.stat().st_mode) or stat.S_ISBLK(p.stat().st_mode)):
            raise SpecError(Location(name), "", "is a device, not a file")
        with p.open("rb") as fh:
            data = fh.read(cap + 1)
    except OSError as exc:
        raise SpecError(Location(name), "", f"cannot read: {exc.strerror or exc}") from None
    if len(data) > cap:
        raise SpecError(Location(name), "", f"{what} larger than {cap // (1024 * 1024)} MiB")
    return data


def _where(text: str, index: int, file: str, line_offset: int) -> Location:
    line = text.count("\n", 0, index)
    col = index - (text.rfind("\n", 0, index) + 1) + 1
    return Location(file, line + 1 + line_offset, col)


def _depth_exceeded(doc: Any) -> bool:
    stack: list[tuple[Any, int]] = [(doc, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            items: Any = value.values()
        elif isinstance(value, list):
            items = value
        else:
            continue
        if depth > MAX_JSON_DEPTH:
            return True
        stack.extend((v, depth + 1) for v in items)
    return False


class _TooLong(Exception):
    def __init__(self, digits: str) -> None:
        self.digits = digits


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def _int(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooLong(digits)
    return int(digits)


def _float(text: str) -> float:
    value = float(text)
    if value in (float("inf"), float("-inf")):
        raise ValueError(f"{text[:20]} overflows a float")
    return value


def loads_json(text: str, file: str, *, line_offset: int = 0) -> Any:
    """Parse ``text`` as JSON, or raise a located SpecError (syntax, a number of more than
    :data:`MAX_INT_DIGITS` digits or out of a float's range, nesting deeper than
    :data:`MAX_JSON_DEPTH`, NaN/Infinity)."""
    try:
        doc = json.loads(text, parse_constant=_no_constant, parse_int=_int, parse_float=_float)
    except json.JSONDecodeError as exc:
        raise SpecError(Location(file, exc.lineno + line_offset, exc.colno), "",
                        f"not JSON ({exc.msg})") from None
    except _TooLong as exc:
        at = re.search(r"(?<![\d.])" + re.escape(exc.digits) + r"(?![\d.eE])", text)
        loc = (_where(text, at.start(), file, line_offset) if at is not None
               else Location(file, 1 + line_offset, 1))
        raise SpecError(loc, "", f"a number of more than {MAX_INT_DIGITS} digits") from None
    except RecursionError:
        raise SpecError(Location(file, 1 + line_offset, 1), "",
                        f"nesting deeper than {MAX_JSON_DEPTH} levels") from None
    except ValueError as exc:
        raise SpecError(Location(file, 1 + line_offset, 1), "", f"not JSON ({exc})") from None
    if _depth_exceeded(doc):
        raise SpecError(Location(file, 1 + line_offset, 1), "",
                        f"nesting deeper than {MAX_JSON_DEPTH} levels")
    return doc


_STEP = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def json_location(text: str, file: str, field: str, *, line_offset: int = 0) -> Location:
    """Where the value at ``field`` (``trace.steps[3].row``) stands in the JSON ``text``: the
    deepest part of the path that exists (the document's start when nothing does)."""
    from spec.yaml_source import YMap, YSeq, parse_yaml

    top = Location(file, 1 + line_offset, 1)
    try:
        node = parse_yaml(text, file)  # JSON is YAML: its reader knows lines and columns
    except (SpecError, RecursionError, ValueError):
        return top
    loc = node.loc
    for m in _STEP.finditer(field):
        key, index = m.group(1), m.group(2)
        nxt = None
        if key is not None and isinstance(node, YMap):
            nxt = node.get(key)
        elif index is not None and isinstance(node, YSeq) and int(index) < len(node.items):
            nxt = node.items[int(index)]
        if nxt is None:
            break
        node, loc = nxt, nxt.loc
    return Location(file, loc.line + line_offset, loc.col)
