"""YAML read safely into a small located tree, so every later error can name file, line, column.

Only PyYAML's safe loader is used (no tags that construct Python objects). Aliases are refused
(they buy nothing in a mission or world file and are the way to write an alias bomb), nesting is
capped, duplicate keys are errors, and the file size is limited.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import yaml

from spec.errors import Location, SpecError

__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "LoadTimedOut",
    "Scalar",
    "YMap",
    "YNode",
    "YScalar",
    "YSeq",
    "kind_of",
    "parse_yaml",
    "read_yaml_file",
]

MAX_BYTES = 4 * 1024 * 1024
MAX_DEPTH = 64

Scalar = Union[str, int, float, bool, None]


@dataclass(frozen=True, slots=True)
class YScalar:
    """A scalar with its resolved value (str, int, float, bool or None) and where it stands."""

    value: Scalar
    loc: Location
    plain: bool  # written without quotes or block style, so columns inside it are exact


@dataclass(frozen=True, slots=True)
class YSeq:
    items: tuple[YNode, ...]
    loc: Location


@dataclass(frozen=True, slots=True)
class YMap:
    items: tuple[tuple[YScalar, YNode], ...]
    loc: Location

    def get(self, key: str) -> YNode | None:
        for k, v in self.items:
            if k.value == key:
                return v
        return None

    def keys(self) -> list[str]:
        return [str(k.value) for k, _ in self.items]

    def key_loc(self, key: str) -> Location:
        for k, _ in self.items:
            if k.value == key:
                return k.loc
        return self.loc


YNode = Union[YScalar, YSeq, YMap]


class _AliasRefusingComposer(yaml.composer.Composer):
    """PyYAML's composer, refusing aliases where they stand (before anything is expanded), and
    watching a deadline (``time.perf_counter()`` seconds) every :data:`_DEADLINE_EVERY` nodes."""

    deadline: float | None = None
    _nodes = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):  # type: ignore[attr-defined]
            mark = self.peek_event().start_mark  # type: ignore[attr-defined]
            raise _AliasFound(mark.line + 1, mark.column + 1)
        self._nodes += 1
        if self.deadline is not None and self._nodes % _DEADLINE_EVERY == 0:
            if time.perf_counter() >= self.deadline:
                mark = self.peek_event().start_mark  # type: ignore[attr-defined]
                raise LoadTimedOut(mark.line + 1)
        return super().compose_node(parent, index)


_DEADLINE_EVERY = 256

class _PureNoAliasLoader(_AliasRefusingComposer, yaml.SafeLoader):
    """The pure-Python safe loader with the composer above: the fallback, and what words and
    locates a syntax error (libyaml's messages and marks are coarser: see :func:`parse_yaml`)."""


_CParser: Any = getattr(yaml, "cyaml", None) and getattr(yaml.cyaml, "CParser", None)

if _CParser is not None:
    class _NoAliasLoader(_AliasRefusingComposer, _CParser,  # type: ignore[misc]
                         yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """libyaml's scanner and parser (C: ~15x the pure-Python one on a large table) under
        the pure-Python composer above, so that aliases are refused as they are met and the
        tree keeps every node's line and column; constructing is the safe constructor's."""

        def __init__(self, stream: str) -> None:
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
else:  # pragma: no cover - PyYAML built without libyaml
    _NoAliasLoader = _PureNoAliasLoader  # type: ignore[misc,assignment]


class LoadTimedOut(TimeoutError):
    """Reading a file ran past the caller's deadline (``line`` is how far it had read)."""

    def __init__(self, line: int) -> None:
        super().__init__(f"the deadline passed while reading line {line}")
        self.line = line


class _AliasFound(Exception):
    def __init__(self, line: int, col: int) -> None:
        self.line, self.col = line, col


def _loc(file: str, node: yaml.Node) -> Location:
    mark = node.start_mark
    return Location(file, mark.line + 1, mark.column + 1)


class _Builder:
    def __init__(self, file: str, loader: _NoAliasLoader, deadline: float | None) -> None:
        self.file = file
        self.loader = loader
        self.deadline = deadline
        self.seen: set[int] = set()
        self.constructed: dict[tuple[str, str], Scalar] = {}

    def build(self, node: yaml.Node, depth: int) -> YNode:
        loc = _loc(self.file, node)
        if self.deadline is not None and self.seen and len(self.seen) % _DEADLINE_EVERY == 0:
            if time.perf_counter() >= self.deadline:
                raise LoadTimedOut(loc.line)
        if depth > MAX_DEPTH:
            raise SpecError(loc, "", f"nesting deeper than {MAX_DEPTH} levels")
        if id(node) in self.seen:
            raise SpecError(loc, "", "YAML aliases (*name) are not allowed")
        self.seen.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            return self.scalar(node)
        if isinstance(node, yaml.SequenceNode):
            return YSeq(tuple(self.build(n, depth + 1) for n in node.value), loc)
        if isinstance(node, yaml.MappingNode):
            items: list[tuple[YScalar, YNode]] = []
            keys: set[Scalar] = set()
            for knode, vnode in node.value:
                if not isinstance(knode, yaml.ScalarNode):
                    raise SpecError(_loc(self.file, knode), "", "mapping keys must be plain scalars")
                key = self.scalar(knode)
                if key.value == "<<":
                    raise SpecError(key.loc, "", "YAML merge keys (<<) are not allowed")
                if key.value in keys:
                    raise SpecError(key.loc, str(key.value), "duplicate key")
                keys.add(key.value)
                items.append((key, self.build(vnode, depth + 1)))
            return YMap(tuple(items), loc)
        raise SpecError(loc, "", f"unsupported YAML node {type(node).__name__}")

    def scalar(self, node: yaml.ScalarNode) -> YScalar:
        loc = _loc(self.file, node)
        key = (node.tag, node.value)
        if key in self.constructed:
            value = self.constructed[key]
        else:
            try:
                value = self.loader.construct_object(node, deep=False)
            except yaml.YAMLError as exc:
                raise SpecError(loc, "", f"bad scalar: {exc}") from None
            if not isinstance(value, (str, int, float, bool)) and value is not None:
                # timestamps, binary: keep the text as written
                value = str(node.value)
            # the same tag and text construct the same immutable value: a large table
            # repeats most of its scalars (primitive names, row ids, small numbers)
            self.constructed[key] = value
        return YScalar(value, loc, not node.style)  # libyaml: '', pure Python: None


class _Fallback(Exception):
    """The event builder met a file it does not judge itself (a bad key, too deep): the
    composing path reads it again and says what is wrong, in its words and order."""


class _EventBuilder:
    """The located tree straight from libyaml's events, without composing ``yaml.Node``s first
    (the composer, its resolver walk and the node objects were half of reading a large table).

    Same tree as composer + :class:`_Builder`, node for node: the same tag resolution (the
    loader's own resolver, memoised per text), the same safe construction, aliases refused
    where they stand, the deadline watched every :data:`_DEADLINE_EVERY` nodes. Anything it
    would refuse besides an alias goes back to the composing path (:class:`_Fallback`), so a
    bad file gets exactly the error it always got.
    """

    def __init__(self, file: str, loader: Any, deadline: float | None) -> None:
        self.file = file
        self.loader = loader
        self.deadline = deadline
        self.nodes = 0
        self.anchors: set[str] = set()
        self.tags: dict[tuple[str, Any], str] = {}
        self.constructed: dict[tuple[str, str], Scalar] = {}

    def document(self) -> YNode | None:
        ld = self.loader
        ld.get_event()  # stream start
        if ld.check_event(yaml.StreamEndEvent):
            ld.get_event()
            return None
        ld.get_event()  # document start
        node = self.node(0)
        ld.get_event()  # document end
        if not ld.check_event(yaml.StreamEndEvent):
            event = ld.get_event()
            raise yaml.composer.ComposerError(
                "expected a single document in the stream", None,
                "but found another document", event.start_mark)
        ld.get_event()
        return node

    def _watch(self, event: Any) -> None:
        self.nodes += 1
        if self.deadline is not None and self.nodes % _DEADLINE_EVERY == 0 \
                and time.perf_counter() >= self.deadline:
            raise LoadTimedOut(event.start_mark.line + 1)

    def node(self, depth: int) -> YNode:
        ld = self.loader
        event = ld.get_event()
        mark = event.start_mark
        if isinstance(event, yaml.AliasEvent):
            raise _AliasFound(mark.line + 1, mark.column + 1)
        self._watch(event)
        if depth > MAX_DEPTH:
            raise _Fallback()
        anchor = event.anchor
        if anchor is not None:
            if anchor in self.anchors:
                raise _Fallback()
            self.anchors.add(anchor)
        loc = Location(self.file, mark.line + 1, mark.column + 1)
        if isinstance(event, yaml.ScalarEvent):
            return self.scalar(event, loc)
        if isinstance(event, yaml.SequenceStartEvent):
            items: list[YNode] = []
            while not ld.check_event(yaml.SequenceEndEvent):
                items.append(self.node(depth + 1))
            ld.get_event()
            return YSeq(tuple(items), loc)
        if isinstance(event, yaml.MappingStartEvent):
            pairs: list[tuple[YScalar, YNode]] = []
            keys: set[Scalar] = set()
            while not ld.check_event(yaml.MappingEndEvent):
                if not ld.check_event(yaml.ScalarEvent):
                    raise _Fallback()  # an alias, or a collection as a key
                kevent = ld.get_event()
                self._watch(kevent)
                if kevent.anchor is not None:
                    raise _Fallback()
                kmark = kevent.start_mark
                key = self.scalar(kevent, Location(self.file, kmark.line + 1, kmark.column + 1))
                if key.value == "<<" or key.value in keys:
                    raise _Fallback()
                keys.add(key.value)
                pairs.append((key, self.node(depth + 1)))
            ld.get_event()
            return YMap(tuple(pairs), loc)
        raise _Fallback()

    def scalar(self, event: Any, loc: Location) -> YScalar:
        tag = event.tag
        value = event.value
        if tag is None or tag == "!":
            tkey = (value, event.implicit)
            tag = self.tags.get(tkey)
            if tag is None:
                tag = self.loader.resolve(yaml.ScalarNode, value, event.implicit)
                self.tags[tkey] = tag
        ckey = (tag, value)
        if ckey in self.constructed:
            result = self.constructed[ckey]
        else:
            node = yaml.ScalarNode(tag, value, event.start_mark, event.end_mark, event.style)
            try:
                result = self.loader.construct_object(node, deep=False)
            except yaml.YAMLError as exc:
                raise SpecError(loc, "", f"bad scalar: {exc}") from None
            if not isinstance(result, (str, int, float, bool)) and result is not None:
                result = str(value)  # timestamps, binary: keep the text as written
            self.constructed[ckey] = result
        return YScalar(result, loc, not event.style)


def parse_yaml(text: str | bytes, file: str, deadline: float | None = None) -> YNode:
    """Parse one YAML document into a located tree, or raise a located :class:`SpecError`;
    past ``deadline`` (a ``time.perf_counter()`` reading) raise :class:`LoadTimedOut`."""
    top = Location(file, 1, 1)
    if isinstance(text, bytes):
        raw = text
        if len(raw) > MAX_BYTES:
            raise SpecError(top, "", f"file larger than {MAX_BYTES} bytes")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = raw[: exc.start].count(b"\n") + 1
            raise SpecError(Location(file, line, 1), "", "not UTF-8 text") from None
    if len(text) > MAX_BYTES:
        raise SpecError(top, "", f"file larger than {MAX_BYTES} bytes")
    if "\x00" in text:
        line = str(text)[: text.index("\x00")].count("\n") + 1
        raise SpecError(Location(file, line, 1), "", "NUL byte in text")
    try:
        return _parse_text(text, file, deadline, _NoAliasLoader)
    except _SyntaxError as fast:
        if _NoAliasLoader is _PureNoAliasLoader:
            raise SpecError(fast.location, "", fast.message) from None
        # libyaml found the file malformed: the pure-Python parser says where and what in the
        # words (and at the line and column) aprim's errors have always used
        try:
            _parse_text(text, file, deadline, _PureNoAliasLoader)
        except _SyntaxError as exc:
            raise SpecError(exc.location, "", exc.message) from None
        raise SpecError(fast.location, "", fast.message) from None


class _SyntaxError(SpecError):
    """A YAML syntax error (re-worded by the pure-Python parser when libyaml found it)."""


@contextmanager
def _located_errors(text: str, file: str) -> Iterator[None]:
    """PyYAML's errors (and ours from reading) as located :class:`SpecError`\\ s."""
    top = Location(file, 1, 1)
    try:
        yield
    except yaml.MarkedYAMLError as exc:
        if "nesting depth" in str(exc.problem):  # libyaml's own cap (1,000 levels)
            raise SpecError(_too_deep_at(text, file), "",
                            f"nesting deeper than {MAX_DEPTH} levels") from None
        mark = exc.problem_mark or exc.context_mark
        loc = Location(file, mark.line + 1, mark.column + 1) if mark else top
        raise _SyntaxError(loc, "", f"invalid YAML: {exc.problem or exc.context}") from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise _SyntaxError(Location(file, line, 1), "", f"invalid YAML: {exc.reason}") from None
    except yaml.YAMLError as exc:
        raise _SyntaxError(top, "", f"invalid YAML: {exc}") from None
    except _AliasFound as alias:
        raise SpecError(Location(file, alias.line, alias.col), "",
                        "YAML aliases (*name) are not allowed") from None
    except RecursionError:
        raise SpecError(_too_deep_at(text, file), "",
                        f"nesting deeper than {MAX_DEPTH} levels") from None


def _parse_text(text: str, file: str, deadline: float | None, loader_class: Any) -> YNode:
    top = Location(file, 1, 1)
    with _located_errors(text, file):
        loader = loader_class(text)
        loader.deadline = deadline
    if _CParser is not None and issubclass(loader_class, _CParser):
        try:
            with _located_errors(text, file):  # the fast path: the tree from the events
                tree = _EventBuilder(file, loader, deadline).document()
            if tree is None:
                raise SpecError(top, "", "the file is empty")
            return tree
        except _Fallback:
            pass  # composed again below, to say what is wrong as it always did
        finally:
            loader.dispose()
        loader = loader_class(text)
        loader.deadline = deadline
    try:
        with _located_errors(text, file):
            node = loader.get_single_node()
        if node is None:
            raise SpecError(top, "", "the file is empty")
        with _located_errors(text, file):
            return _Builder(file, loader, deadline).build(node, 0)
    finally:
        loader.dispose()


def _too_deep_at(text: str, file: str) -> Location:
    """Where flow brackets (``[``, ``{``) first nest deeper than :data:`MAX_DEPTH` (quoted
    text skipped); the file's start when the nesting is by indentation."""
    depth, line, col, quote = 0, 1, 0, ""
    for ch in text:
        col += 1
        if ch == "\n":
            line, col = line + 1, 0
        elif quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return Location(file, line, col)
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return Location(file, 1, 1)


def read_yaml_file(path: str | Path, deadline: float | None = None) -> YNode:
    """Read and parse a YAML file; a missing or unreadable file is a :class:`SpecError` too;
    past ``deadline`` (``time.perf_counter()``) :class:`LoadTimedOut`."""
    name = str(path)
    p = Path(path)
    try:
        if p.is_dir():
            raise SpecError(Location(name), "", "is a directory, not a file")
        with p.open("rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise SpecError(Location(name), "", f"cannot read: {exc.strerror or exc}") from None
    return parse_yaml(data, name, deadline)


def kind_of(node: YNode) -> str:
    """How an error names what was found instead: ``a mapping``, ``a list``, ``a boolean``..."""
    if isinstance(node, YMap):
        return "a mapping"
    if isinstance(node, YSeq):
        return "a list"
    v = node.value
    if v is None:
        return "nothing"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "text"}.get(
        type(v), type(v).__name__
    )
