"""The one typed, located reader of YAML fields: missions, worlds, bindings, fault plans, rates.

Every reader raises :class:`spec.errors.SpecError` naming the file, line, column and field
path (``shelves[1].rows[0][3]``) and what was found instead (``expected a number, found
text``), with the same words whichever file is being read. :class:`Fields` reads one mapping
key by key and :meth:`Fields.finish` refuses the keys nobody asked for; :func:`check_keys`
refuses keys outside a known set up front. Both word an unknown key the same way.

Example::

    f = Fields(node, "robot")
    mass = f.num("mass", positive=True)
    f.finish()                      # robot.maas: unknown field (did you mean 'mass'? ...)
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

from spec.errors import SpecError
from spec.yaml_source import YMap, YNode, YScalar, YSeq, kind_of

__all__ = ["MAX_INTEGER", "Fields", "as_map", "as_scalar", "as_seq", "check_keys",
           "scalar_bool", "scalar_float", "scalar_int", "scalar_str", "unknown_field"]

MAX_INTEGER = 10**12  # larger integers are refused: they only overflow what is built from them


def as_map(node: YNode, path: str) -> YMap:
    if not isinstance(node, YMap):
        raise SpecError(node.loc, path, f"expected a mapping, found {kind_of(node)}")
    return node


def as_seq(node: YNode, path: str) -> YSeq:
    if not isinstance(node, YSeq):
        raise SpecError(node.loc, path, f"expected a list, found {kind_of(node)}")
    return node


def as_scalar(node: YNode, path: str) -> YScalar:
    if not isinstance(node, YScalar):
        raise SpecError(node.loc, path, f"expected a single value, found {kind_of(node)}")
    return node


def scalar_float(node: YNode, path: str, lo: float | None = None, hi: float | None = None,
                 positive: bool = False) -> float:
    if not isinstance(node, YScalar) or isinstance(node.value, bool) or not isinstance(
            node.value, (int, float)):
        raise SpecError(node.loc, path, f"expected a number, found {kind_of(node)}")
    v = float(node.value)
    if not math.isfinite(v):
        raise SpecError(node.loc, path, "expected a finite number")
    if positive and v <= 0.0:
        raise SpecError(node.loc, path, f"must be > 0, got {v:g}")
    if lo is not None and v < lo:
        raise SpecError(node.loc, path, f"must be >= {lo:g}, got {v:g}")
    if hi is not None and v > hi:
        raise SpecError(node.loc, path, f"must be <= {hi:g}, got {v:g}")
    return v


def scalar_int(node: YNode, path: str, lo: int | None = None, hi: int | None = None) -> int:
    if not isinstance(node, YScalar) or isinstance(node.value, bool) or not isinstance(
            node.value, int):
        raise SpecError(node.loc, path, f"expected an integer, found {kind_of(node)}")
    v = int(node.value)
    if abs(v) > MAX_INTEGER:
        raise SpecError(node.loc, path, "integer too large")
    if lo is not None and hi is not None and not lo <= v <= hi:
        raise SpecError(node.loc, path, f"expected an integer within {lo}..{hi}, got {v}")
    if lo is not None and v < lo:
        raise SpecError(node.loc, path, f"must be >= {lo}, got {v}")
    if hi is not None and v > hi:
        raise SpecError(node.loc, path, f"must be <= {hi}, got {v}")
    return v


def scalar_str(node: YNode, path: str, choices: tuple[str, ...] = (),
               non_empty: bool = True, what: str = "text") -> str:
    """A text value; ``what`` names it in the error (``expected a name, found a list``)."""
    if not isinstance(node, YScalar) or not isinstance(node.value, str):
        raise SpecError(node.loc, path, f"expected {what}, found {kind_of(node)}")
    if non_empty and not node.value:
        raise SpecError(node.loc, path, f"expected {what}, found empty text")
    if choices and node.value not in choices:
        raise SpecError(node.loc, path,
                        f"must be one of {', '.join(choices)}, got {node.value!r}")
    return node.value


def scalar_bool(node: YNode, path: str) -> bool:
    if not isinstance(node, YScalar) or not isinstance(node.value, bool):
        raise SpecError(node.loc, path, f"expected true or false, found {kind_of(node)}")
    return node.value


def unknown_field(key: YScalar, where: str, allowed: Iterable[str]) -> SpecError:
    """The error for a key nobody reads: the closest known name, then all of them."""
    known = sorted(allowed)
    near = difflib.get_close_matches(str(key.value), known, n=1)
    hint = f"did you mean {near[0]!r}? " if near else ""
    return SpecError(key.loc, where, f"unknown field ({hint}expected one of: {', '.join(known)})")


def check_keys(node: YMap, allowed: Iterable[str], path: str) -> YMap:
    """``node`` if each of its keys is in ``allowed``; else the first other one, located."""
    known = frozenset(allowed)
    for key, _ in node.items:
        if not isinstance(key.value, str) or key.value not in known:
            where = f"{path}.{key.value}" if path else str(key.value)
            raise unknown_field(key, where, known)
    return node


class Fields:
    """The fields of one mapping at ``path``; read each once, then call :meth:`finish`."""

    def __init__(self, node: YNode, path: str) -> None:
        self.node = as_map(node, path)
        self.path = path
        self.used: set[str] = set()

    def sub(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def raw(self, key: str) -> YNode | None:
        self.used.add(key)
        return self.node.get(key)

    def need(self, key: str) -> YNode:
        v = self.raw(key)
        if v is None:
            raise SpecError(self.node.loc, self.sub(key), "missing required field")
        return v

    def has(self, key: str) -> bool:
        return self.node.get(key) is not None

    def num(self, key: str, default: float | None = None, lo: float | None = None,
            hi: float | None = None, positive: bool = False) -> float:
        v = self.raw(key)
        if v is None:
            if default is None:
                raise SpecError(self.node.loc, self.sub(key), "missing required field")
            return default
        return scalar_float(v, self.sub(key), lo, hi, positive)

    def integer(self, key: str, default: int | None = None, lo: int | None = None,
                hi: int | None = None) -> int:
        v = self.raw(key)
        if v is None:
            if default is None:
                raise SpecError(self.node.loc, self.sub(key), "missing required field")
            return default
        return scalar_int(v, self.sub(key), lo, hi)

    def text(self, key: str, default: str | None = None, choices: tuple[str, ...] = ()) -> str:
        v = self.raw(key)
        if v is None:
            if default is None:
                raise SpecError(self.node.loc, self.sub(key), "missing required field")
            return default
        return scalar_str(v, self.sub(key), choices)

    def flag(self, key: str, default: bool) -> bool:
        v = self.raw(key)
        return default if v is None else scalar_bool(v, self.sub(key))

    def seq(self, key: str) -> YSeq:
        return as_seq(self.need(key), self.sub(key))

    def opt_seq(self, key: str) -> YSeq | None:
        v = self.raw(key)
        return None if v is None else as_seq(v, self.sub(key))

    def floats(self, key: str, n: int, default: tuple[float, ...] | None = None,
               positive: bool = False, lo: float | None = None,
               hi: float | None = None) -> tuple[float, ...]:
        v = self.raw(key)
        if v is None:
            if default is None:
                raise SpecError(self.node.loc, self.sub(key), "missing required field")
            return default
        seq = as_seq(v, self.sub(key))
        if len(seq.items) != n:
            raise SpecError(seq.loc, self.sub(key), f"expected {n} numbers, got {len(seq.items)}")
        return tuple(scalar_float(x, f"{self.sub(key)}[{i}]", lo, hi, positive)
                     for i, x in enumerate(seq.items))

    def loc_of(self, key: str) -> YNode:
        """The node of ``key`` if present, else the mapping itself (for cross-field errors)."""
        return self.node.get(key) or self.node

    def finish(self) -> None:
        for k, _ in self.node.items:
            name = str(k.value)
            if name not in self.used:
                raise unknown_field(k, self.sub(name), self.used)
