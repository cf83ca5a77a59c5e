"""Outcome rates and durations for ``aprim analyze``: the rates file and how a row gets its rates.

A rates file is YAML (the ``kind: rates`` fault-plan files of campaigns are valid rates files)::

    kind: rates                       # optional
    default: {ok: 0.8, fail: 0.15, giveup: 0.05}
    primitives:
      MOVE_TO: {ok: 0.9, fail: 0.09, giveup: 0.01}
    rows:                             # by row id, most specific
      3: {ok: 0.7, fail: 0.3}
    durations:                        # seconds, by primitive
      MOVE_TO: 30
    row_durations:
      3: 12

A row's rates are, first found: the file's ``rows``, the file's ``primitives``, the mission's
own (row ``rates``, then the mission-level ``rates``), the file's ``default`` (action rows
only: a decision row without rates of its own follows its guards, uniformly among the
outcomes they leave possible). Durations: the
file's ``row_durations``, ``durations``, then the mission's. Missing outcomes count 0; the
three must sum to 1 (within 1e-6). Every error is a located :class:`SpecError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from spec.errors import UNKNOWN_LOCATION, Location, SpecError
from spec.model import Mission, OutcomeRates, Row, RowKind
from spec.yaml_source import YMap, YNode, YScalar, parse_yaml, read_yaml_file

__all__ = ["Rates", "load_rates", "parse_rates"]

_TOP = ("kind", "default", "primitives", "rows", "durations", "row_durations")


@dataclass(frozen=True, slots=True)
class Rates:
    """Outcome probabilities and durations from a rates file (all parts optional)."""

    default: OutcomeRates | None = None
    primitives: tuple[tuple[str, OutcomeRates], ...] = ()
    rows: tuple[tuple[int, OutcomeRates], ...] = ()
    durations: tuple[tuple[str, float], ...] = ()
    row_durations: tuple[tuple[int, float], ...] = ()
    #: where each primitive name / row id was written, for :meth:`validate`
    locations: tuple[tuple[str, Location], ...] = ()

    def for_row(self, row: Row) -> OutcomeRates | None:
        """The row's outcome rates by the precedence in the module docstring (None: none)."""
        for rid, r in self.rows:
            if rid == row.id:
                return r
        for name, r in self.primitives:
            if name == row.primitive:
                return r
        if row.rates is not None:
            return row.rates
        return self.default if row.kind is RowKind.ACTION else None

    def weights(self, row: Row) -> tuple[float, float, float]:
        """(ok, fail, giveup) weights of ``row``: its rates, or 1, 1, 1 on a decision row
        without rates (its guards decide; if several outcomes are possible, uniformly).

        Raises:
            SpecError: an action row has no rates anywhere (located at the row).
        """
        r = self.for_row(row)
        if r is not None:
            return (r.ok, r.fail, r.giveup)
        if row.kind is not RowKind.ACTION:
            return (1.0, 1.0, 1.0)
        raise SpecError(row.loc, f"rows[id={row.id}].rates",
                        f"no outcome rates for row {row.id} {row.label}: give them in the "
                        "mission (rates, or the row's rates) or in the rates file")

    def duration(self, row: Row) -> float | None:
        for rid, d in self.row_durations:
            if rid == row.id:
                return d
        for name, d in self.durations:
            if name == row.primitive:
                return d
        return row.duration

    def validate(self, mission: Mission) -> None:
        """Every row id and primitive the file names exists in ``mission``.

        Raises:
            SpecError: at the first unknown name, located in the rates file.
        """
        prims = {r.primitive for r in mission.rows}
        where = dict(self.locations)
        for field, names in (("primitives", [n for n, _ in self.primitives]),
                             ("durations", [n for n, _ in self.durations])):
            for n in names:
                if n not in prims:
                    raise SpecError(where.get(f"{field}.{n}", UNKNOWN_LOCATION),
                                    f"{field}.{n}",
                                    f"mission {mission.name} has no primitive {n}")
        for field, ids in (("rows", [i for i, _ in self.rows]),
                           ("row_durations", [i for i, _ in self.row_durations])):
            for i in ids:
                if not mission.has_row(i):
                    raise SpecError(where.get(f"{field}.{i}", UNKNOWN_LOCATION),
                                    f"{field}.{i}", f"mission {mission.name} has no row {i}")


def _err(node: YNode, field: str, message: str) -> SpecError:
    return SpecError(node.loc, field, message)


def _number(node: YNode, field: str) -> float:
    if not isinstance(node, YScalar) or isinstance(node.value, bool) \
            or not isinstance(node.value, (int, float)) or not math.isfinite(float(node.value)):
        raise _err(node, field, "expected a number")
    return float(node.value)


def _mapping(node: YNode, field: str) -> YMap:
    if not isinstance(node, YMap):
        raise _err(node, field, "expected a mapping")
    return node


def _outcome_rates(node: YNode, field: str) -> OutcomeRates:
    m = _mapping(node, field)
    got = {"ok": 0.0, "fail": 0.0, "giveup": 0.0}
    for k, v in m.items:
        if k.value not in got:
            raise SpecError(k.loc, f"{field}.{k.value}", "unknown outcome (expected ok, fail "
                                                        "or giveup)")
        p = _number(v, f"{field}.{k.value}")
        if not 0.0 <= p <= 1.0:
            raise _err(v, f"{field}.{k.value}", "a probability must be within 0..1")
        got[str(k.value)] = p
    total = sum(got.values())
    if abs(total - 1.0) > 1e-6:
        raise _err(m, field, f"probabilities sum to {total:g}, not 1")
    return OutcomeRates(got["ok"], got["fail"], got["giveup"])


def _row_id(key: YScalar, field: str) -> int:
    if isinstance(key.value, bool) or not isinstance(key.value, int) or key.value < 0:
        raise SpecError(key.loc, f"{field}.{key.value}", "expected a row id (an integer >= 0)")
    return key.value


MAX_DURATION_S = 1e9  # ~32 years: larger ones only overflow expected times into inf - inf


def _duration(node: YNode, field: str) -> float:
    d = _number(node, field)
    if d < 0:
        raise _err(node, field, "a duration cannot be negative")
    if d > MAX_DURATION_S:
        raise _err(node, field, f"a duration above {MAX_DURATION_S:g} s")
    return d


def _rates(root: YNode) -> Rates:
    top = _mapping(root, "")
    for k, _ in top.items:
        if k.value not in _TOP:
            raise SpecError(k.loc, str(k.value),
                            f"unknown field (expected one of: {', '.join(_TOP)})")
    kind = top.get("kind")
    if kind is not None and (not isinstance(kind, YScalar) or kind.value != "rates"):
        raise _err(kind, "kind", "a rates file has kind 'rates'")
    locs: list[tuple[str, Location]] = []
    d = top.get("default")
    default = None if d is None else _outcome_rates(d, "default")
    prims: list[tuple[str, OutcomeRates]] = []
    rows: list[tuple[int, OutcomeRates]] = []
    durs: list[tuple[str, float]] = []
    row_durs: list[tuple[int, float]] = []
    if (p := top.get("primitives")) is not None:
        for k, v in _mapping(p, "primitives").items:
            prims.append((str(k.value), _outcome_rates(v, f"primitives.{k.value}")))
            locs.append((f"primitives.{k.value}", k.loc))
    if (r := top.get("rows")) is not None:
        for k, v in _mapping(r, "rows").items:
            rows.append((_row_id(k, "rows"), _outcome_rates(v, f"rows.{k.value}")))
            locs.append((f"rows.{k.value}", k.loc))
    if (du := top.get("durations")) is not None:
        for k, v in _mapping(du, "durations").items:
            durs.append((str(k.value), _duration(v, f"durations.{k.value}")))
            locs.append((f"durations.{k.value}", k.loc))
    if (rd := top.get("row_durations")) is not None:
        for k, v in _mapping(rd, "row_durations").items:
            row_durs.append((_row_id(k, "row_durations"),
                             _duration(v, f"row_durations.{k.value}")))
            locs.append((f"row_durations.{k.value}", k.loc))
    return Rates(default, tuple(prims), tuple(rows), tuple(durs), tuple(row_durs), tuple(locs))


def parse_rates(text: str, file: str = "<rates>") -> Rates:
    """A rates file's text.

    Raises:
        SpecError: bad YAML or a bad field, located.
    """
    return _rates(parse_yaml(text, file))


def load_rates(path: str | Path) -> Rates:
    """Read a rates file.

    Raises:
        SpecError: as :func:`parse_rates`; also when the file cannot be read.
    """
    return _rates(read_yaml_file(path))
