"""Fault plans: which outcome the abstract world picks whenever the model leaves a choice.

A *choice point* is a step where the model allows more than one outcome (an action row: Success,
Fail, maybe Give up; a decision row's outcome is forced by its guard). A fault plan is frozen,
serialisable data; :meth:`FaultPlan.source` makes the per-run chooser from a seeded RNG.

* :class:`Schedule` — a fixed list of outcomes, one per choice point, repeated cyclically (a
  cyclic schedule can express "fail forever", so a livelock has a one-entry witness);
* :class:`~spec.rates.Rates` — per-primitive outcome probabilities (e.g. 30% Fail everywhere;
  the one ``Rates`` of rates files and measured rates too, re-exported here);
* :class:`RandomSchedules` — each run draws its own short cyclic schedule: an adversarial
  search that finds retry loops no probability would ever drive.

When the chosen outcome is impossible at a choice point, the first possible one (in the order
ok, fail, giveup) is taken instead.

Files (YAML or JSON)::

    {kind: schedule, outcomes: [ok, fail, ok], cycle: true}
    {kind: rates, default: {ok: 0.7, fail: 0.3}, primitives: {MOVE_TO: {ok: 0.9, fail: 0.1}}}
    {kind: random-schedules, max_length: 6, outcomes: [ok, fail]}
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, Union

from spec.errors import Location, SpecError
from spec.model import Mission, Outcome, OutcomeRates, Row, RowKind
from spec.rates import Rates, read_outcome_rates
from spec.yaml_fields import as_map, check_keys, scalar_bool, scalar_int
from spec.yaml_source import YMap, YNode, YScalar, YSeq, parse_yaml, read_yaml_file

__all__ = [
    "FaultPlan",
    "FaultSource",
    "Memo",
    "RandomSchedules",
    "Rates",
    "Schedule",
    "fault_plan_from_json",
    "fault_plan_to_json",
    "load_fault_plan",
    "parse_schedule",
    "render_schedule",
]

_BY_NAME = {o.value: o for o in Outcome}


#: Per-worker memo a plan's sources may share across runs (e.g. cumulative weights per row).
Memo = dict[Any, Any]


class FaultSource(Protocol):
    """The per-run chooser."""

    def choose(self, row: Row, possible: tuple[Outcome, ...]) -> Outcome: ...


@dataclass(frozen=True, slots=True)
class Schedule:
    outcomes: tuple[Outcome, ...]
    cycle: bool = True

    def source(self, rng: random.Random, memo: Memo | None = None) -> FaultSource:
        return _ScheduleSource(self.outcomes, self.cycle)


@dataclass(frozen=True, slots=True)
class RandomSchedules:
    """Each run draws a cyclic schedule of 1..max_length outcomes from ``outcomes``."""

    max_length: int = 6
    outcomes: tuple[Outcome, ...] = (Outcome.OK, Outcome.FAIL)

    def source(self, rng: random.Random, memo: Memo | None = None) -> FaultSource:
        n = rng.randint(1, self.max_length)
        return _ScheduleSource(tuple(rng.choice(self.outcomes) for _ in range(n)), True)


FaultPlan = Union[Schedule, Rates, RandomSchedules]


class _ScheduleSource:
    def __init__(self, outcomes: tuple[Outcome, ...], cycle: bool) -> None:
        self.outcomes, self.cycle, self.i = outcomes, cycle, 0

    def choose(self, row: Row, possible: tuple[Outcome, ...]) -> Outcome:
        n = len(self.outcomes)
        if n == 0 or (self.i >= n and not self.cycle):
            want = Outcome.OK
        else:
            want = self.outcomes[self.i % n]
        self.i += 1
        return want if want in possible else possible[0]


# ---------------------------------------------------------------- text forms


def render_schedule(outcomes: Sequence[Outcome]) -> str:
    """``ok,fail,ok`` — the form ``--replay-schedule`` takes."""
    return ",".join(o.value for o in outcomes)


def parse_schedule(text: str, where: Location = Location("--replay-schedule")) -> Schedule:
    """Parse ``ok,fail,giveup,...`` into a cyclic :class:`Schedule`."""
    out = []
    col = 0  # offset inside the text; the location is where the text starts
    if not text.strip():
        raise SpecError(where, "", "an empty schedule (expected outcomes like ok,fail,ok)")
    for part in text.split(","):
        word = part.strip().lower()
        if word not in _BY_NAME:
            skip = col + len(part) - len(part.lstrip())  # an argument's columns count from 1
            at = Location(where.file, where.line, (where.col or 1) + skip)
            raise SpecError(at, "", "an empty outcome between two commas" if not word else
                            f"unknown outcome {part.strip()!r} (expected ok, fail or giveup)")
        out.append(_BY_NAME[word])
        col += len(part) + 1
    return Schedule(tuple(out))


def _rates_json(r: OutcomeRates) -> dict[str, float]:
    return {"ok": r.ok, "fail": r.fail, "giveup": r.giveup}


def fault_plan_to_json(plan: FaultPlan) -> dict[str, Any]:
    if isinstance(plan, Schedule):
        return {"kind": "schedule", "outcomes": [o.value for o in plan.outcomes],
                "cycle": plan.cycle}
    if isinstance(plan, Rates):
        out: dict[str, Any] = {"kind": "rates"}
        if plan.default is not None:
            out["default"] = _rates_json(plan.default)
        out["primitives"] = {n: _rates_json(r) for n, r in plan.primitives}
        return out
    return {"kind": "random-schedules", "max_length": plan.max_length,
            "outcomes": [o.value for o in plan.outcomes]}


class _Reader:
    def __init__(self, field_prefix: str, known: frozenset[str] | None = None) -> None:
        self.prefix = field_prefix
        self.known = known  # the mission's primitive names, when the plan is for one

    def f(self, field: str) -> str:
        return f"{self.prefix}.{field}" if self.prefix and field else (self.prefix or field)

    def err(self, node: YNode, field: str, message: str) -> SpecError:
        return SpecError(node.loc, self.f(field), message)

    def mapping(self, node: YNode, field: str, allowed: set[str]) -> YMap:
        return check_keys(as_map(node, self.f(field)), allowed, self.f(field))

    def outcomes(self, node: YNode, field: str) -> tuple[Outcome, ...]:
        if isinstance(node, YScalar) and isinstance(node.value, str):
            # a quoted string starts one column after its quote; a block scalar is not exact
            return parse_schedule(node.value, node.loc.shifted(0 if node.plain else 1)).outcomes
        if not isinstance(node, YSeq):
            raise self.err(node, field, "expected a list of outcomes")
        out = []
        for i, item in enumerate(node.items):
            if not isinstance(item, YScalar) or item.value not in _BY_NAME:
                raise self.err(item, f"{field}[{i}]", "expected ok, fail or giveup")
            out.append(_BY_NAME[str(item.value)])
        if not out:
            raise self.err(node, field, "an empty schedule (expected at least one outcome)")
        return tuple(out)

    def plan(self, node: YNode) -> FaultPlan:
        if not isinstance(node, YMap):
            raise self.err(node, "", "a fault plan is a mapping with a 'kind'")
        kind_node = node.get("kind")
        if not isinstance(kind_node, YScalar):
            raise self.err(node, "kind", "missing required field")
        kind = kind_node.value
        if kind == "schedule":
            m = self.mapping(node, "", {"kind", "outcomes", "cycle"})
            o = m.get("outcomes")
            if o is None:
                raise self.err(m, "outcomes", "missing required field")
            cycle = True
            c = m.get("cycle")
            if c is not None:
                cycle = scalar_bool(c, self.f("cycle"))
            return Schedule(self.outcomes(o, "outcomes"), cycle)
        if kind == "rates":
            m = self.mapping(node, "", {"kind", "default", "primitives"})
            d = m.get("default")
            default = None if d is None else read_outcome_rates(d, self.f("default"))
            prims: list[tuple[str, OutcomeRates]] = []
            p = m.get("primitives")
            if p is not None:
                for k, v in as_map(p, self.f("primitives")).items:
                    if self.known is not None and str(k.value) not in self.known:
                        raise SpecError(k.loc, self.f(f"primitives.{k.value}"),
                                        f"the mission runs no primitive {k.value!r} (it "
                                        f"runs: {', '.join(sorted(self.known))})")
                    field = self.f(f"primitives.{k.value}")
                    prims.append((str(k.value), read_outcome_rates(v, field)))
            return Rates(default, tuple(prims))
        if kind == "random-schedules":
            m = self.mapping(node, "", {"kind", "max_length", "outcomes"})
            n = m.get("max_length")
            length = 6
            if n is not None:
                length = scalar_int(n, self.f("max_length"), 1, 10_000)
            o = m.get("outcomes")
            outs = (Outcome.OK, Outcome.FAIL) if o is None else self.outcomes(o, "outcomes")
            if not outs:
                raise self.err(o or m, "outcomes", "needs at least one outcome")
            return RandomSchedules(length, outs)
        raise self.err(kind_node, "kind",
                       f"unknown fault plan kind {kind!r} (expected schedule, rates or "
                       f"random-schedules)")


def load_fault_plan(path: str | Path, mission: Mission | None = None) -> FaultPlan:
    """Read a fault plan file (YAML or JSON); raises a located :class:`SpecError` (with
    ``mission``: also for rates of a primitive the mission never runs)."""
    known = None if mission is None else frozenset(
        r.primitive for r in mission.rows if r.kind is RowKind.ACTION)
    return _Reader("", known).plan(read_yaml_file(path))


def fault_plan_from_json(data: Mapping[str, Any], where: Location, field: str) -> FaultPlan:
    """Rebuild a plan from :func:`fault_plan_to_json` output (e.g. a trace header)."""
    import json

    try:
        node = parse_yaml(json.dumps(data), where.file)
        return _Reader(field).plan(node)
    except SpecError as exc:
        raise SpecError(where, exc.field or field, exc.message) from None
    except (TypeError, ValueError) as exc:
        raise SpecError(where, field, f"not a fault plan: {exc}") from None
