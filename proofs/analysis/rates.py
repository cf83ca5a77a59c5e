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

:class:`~spec.rates.Rates` itself, and the reader of each ``{ok, fail, giveup}`` block, are
``spec.rates``'s (one class for rates files, fault plans and measured rates).
"""

from __future__ import annotations

from pathlib import Path

from spec.errors import Location, SpecError
from spec.model import OutcomeRates
from spec.rates import Rates, read_outcome_rates
from spec.yaml_fields import as_map, scalar_float
from spec.yaml_source import YNode, YScalar, parse_yaml, read_yaml_file

__all__ = ["Rates", "load_rates", "parse_rates"]

_TOP = ("kind", "default", "primitives", "rows", "durations", "row_durations")


def _err(node: YNode, field: str, message: str) -> SpecError:
    return SpecError(node.loc, field, message)


def _row_id(key: YScalar, field: str) -> int:
    if isinstance(key.value, bool) or not isinstance(key.value, int) or key.value < 0:
        raise SpecError(key.loc, f"{field}.{key.value}", "expected a row id (an integer >= 0)")
    return key.value


MAX_DURATION_S = 1e9  # ~32 years: larger ones only overflow expected times into inf - inf


def _duration(node: YNode, field: str) -> float:
    d = scalar_float(node, field)
    if d < 0:
        raise _err(node, field, "a duration cannot be negative")
    if d > MAX_DURATION_S:
        raise _err(node, field, f"a duration above {MAX_DURATION_S:g} s")
    return d


def _rates(root: YNode) -> Rates:
    top = as_map(root, "")
    for k, _ in top.items:
        if k.value not in _TOP:
            raise SpecError(k.loc, str(k.value),
                            f"unknown field (expected one of: {', '.join(_TOP)})")
    kind = top.get("kind")
    if kind is not None and (not isinstance(kind, YScalar) or kind.value != "rates"):
        raise _err(kind, "kind", "a rates file has kind 'rates'")
    locs: list[tuple[str, Location]] = []
    d = top.get("default")
    default = None if d is None else read_outcome_rates(d, "default")
    prims: list[tuple[str, OutcomeRates]] = []
    rows: list[tuple[int, OutcomeRates]] = []
    durs: list[tuple[str, float]] = []
    row_durs: list[tuple[int, float]] = []
    if (p := top.get("primitives")) is not None:
        for k, v in as_map(p, "primitives").items:
            prims.append((str(k.value), read_outcome_rates(v, f"primitives.{k.value}")))
            locs.append((f"primitives.{k.value}", k.loc))
    if (r := top.get("rows")) is not None:
        for k, v in as_map(r, "rows").items:
            rows.append((_row_id(k, "rows"), read_outcome_rates(v, f"rows.{k.value}")))
            locs.append((f"rows.{k.value}", k.loc))
    if (du := top.get("durations")) is not None:
        for k, v in as_map(du, "durations").items:
            durs.append((str(k.value), _duration(v, f"durations.{k.value}")))
            locs.append((f"durations.{k.value}", k.loc))
    if (rd := top.get("row_durations")) is not None:
        for k, v in as_map(rd, "row_durations").items:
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
