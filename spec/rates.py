"""Outcome rates: the one :class:`Rates` and the one reader of an ``{ok, fail, giveup}`` block.

``Rates`` is what a rates file says (``aprim analyze --rates``, :mod:`proofs.analysis.rates`), what a
``kind: rates`` fault plan draws campaign outcomes from (:mod:`campaigns.fault_plans`), and what
a simulation campaign measures (:mod:`campaigns.calibration`). :func:`read_outcome_rates` reads
the ``{ok: 0.7, fail: 0.3}`` block wherever one is written — a mission's ``rates:``, a row's
``rates:``, a rates file, a fault plan — with the same checks and the same located messages.

Which rates a row gets depends on the reader, on purpose:

* the analysis (:meth:`Rates.for_row`): the file's ``rows``, its ``primitives``, the mission's
  own rates (the row's, then the mission-level ones), the file's ``default`` (action rows
  only) — a rates file refines the mission;
* a campaign's fault plan (:meth:`Rates.for_primitive`, :meth:`Rates.source`): the plan's
  ``primitives``, its ``default``, then the row's own rates — the plan is the fault injection
  asked for, so its ``default`` (30 % Fail unless told) applies to every primitive.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from spec.errors import UNKNOWN_LOCATION, Location, SpecError
from spec.model import Mission, Outcome, OutcomeRates, Row, RowKind
from spec.yaml_fields import as_map, scalar_float
from spec.yaml_source import YNode

__all__ = ["OUTCOME_KEYS", "Rates", "read_outcome_rates"]

OUTCOME_KEYS = ("ok", "fail", "giveup")


def read_outcome_rates(node: YNode, field: str) -> OutcomeRates:
    """An ``{ok, fail, giveup}`` block: each a probability within 0..1 (a missing one is 0),
    summing to 1 within 1e-6.

    Raises:
        SpecError: located at the offending key or value (``field.ok``), or at the block
        (``field``) when it is not a mapping or does not sum to 1.
    """
    node = as_map(node, field)
    for k, _ in node.items:
        if not isinstance(k.value, str) or k.value not in OUTCOME_KEYS:
            raise SpecError(k.loc, f"{field}.{k.value}",
                            "unknown outcome (expected ok, fail or giveup)")
    got: dict[str, float] = {}
    for key in OUTCOME_KEYS:
        v = node.get(key)
        if v is None:
            got[key] = 0.0
            continue
        where = f"{field}.{key}"
        p = scalar_float(v, where)
        if not 0.0 <= p <= 1.0:
            raise SpecError(v.loc, where, "a probability must be within 0..1")
        got[key] = p
    total = sum(got.values())
    if abs(total - 1.0) > 1e-6:
        raise SpecError(node.loc, field, f"probabilities sum to {total:g}, not 1")
    return OutcomeRates(got["ok"], got["fail"], got["giveup"])


@dataclass(frozen=True, slots=True)
class Rates:
    """Outcome probabilities and durations (all parts optional); see the module docstring for
    which rates a row gets."""

    default: OutcomeRates | None = None
    primitives: tuple[tuple[str, OutcomeRates], ...] = ()
    rows: tuple[tuple[int, OutcomeRates], ...] = ()
    durations: tuple[tuple[str, float], ...] = ()
    row_durations: tuple[tuple[int, float], ...] = ()
    #: where each primitive name / row id was written, for :meth:`validate`
    locations: tuple[tuple[str, Location], ...] = ()

    @staticmethod
    def failure(p_fail: float, p_giveup: float = 0.0) -> Rates:
        """The same failure probability for every primitive."""
        return Rates(OutcomeRates(1.0 - p_fail - p_giveup, p_fail, p_giveup))

    # ------------------------------------------------------------ the analysis

    def for_row(self, row: Row) -> OutcomeRates | None:
        """The row's outcome rates for the analysis (None: none anywhere)."""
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
        raise SpecError(row.loc, f"row {row.id} ({row.label}).rates",
                        f"no outcome rates for row {row.id} ({row.label}): give them in the "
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
        """Every row id and primitive the rates name exists in ``mission``.

        Raises:
            SpecError: at the first unknown name, located where it was written.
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

    # ------------------------------------------------------------ a campaign's fault plan

    def for_primitive(self, name: str) -> OutcomeRates | None:
        """The plan's rates for primitive ``name``: its own, else the default (None: none)."""
        for n, r in self.primitives:
            if n == name:
                return r
        return self.default

    def as_mapping(self, names: Sequence[str]) -> dict[str, OutcomeRates]:
        out = {}
        for n in names:
            r = self.for_primitive(n)
            if r is not None:
                out[n] = r
        return out

    def source(self, rng: random.Random, memo: dict[Any, Any] | None = None) -> _RatesSource:
        """The per-run outcome chooser of a campaign (a ``campaigns.fault_plans.FaultSource``)."""
        return _RatesSource(self, rng, {} if memo is None else memo)


class _RatesSource:
    """Draws each outcome among the possible ones, weighted by the plan's rates (else the row's
    own, else uniformly); the cumulative weights are shared per worker through ``memo``."""

    def __init__(self, plan: Rates, rng: random.Random, memo: dict[Any, Any]) -> None:
        self.plan, self.rng = plan, rng
        self._cache: dict[tuple[int, tuple[Outcome, ...]],
                          tuple[tuple[Outcome, ...], tuple[float, ...]]] = memo.setdefault(
            ("rates", plan), {})

    def choose(self, row: Row, possible: tuple[Outcome, ...]) -> Outcome:
        key = (row.id, possible)
        got = self._cache.get(key)
        if got is None:
            rates = self.plan.for_primitive(row.primitive) or row.rates
            weights = [rates.of(o) if rates else 1.0 for o in possible]
            total = sum(weights)
            if total <= 0.0:
                got = ((possible[0],), (1.0,))
            else:
                acc, cum = 0.0, []
                for w in weights:
                    acc += w / total
                    cum.append(acc)
                cum[-1] = 1.0
                got = (possible, tuple(cum))
            self._cache[key] = got
        outcomes, cum_weights = got
        r = self.rng.random()
        for o, c in zip(outcomes, cum_weights):
            if r < c:
                return o
        return outcomes[-1]
