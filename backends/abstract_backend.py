"""The abstract backend: contract-faithful primitives with no physics.

Its world is the vector of physical variables. A primitive asks the fault plan for its outcome
at every choice point, then moves the world exactly as the contract says: on Success to a
state the post allows (chosen with the seeded RNG when there are several), on Fail part of the
way towards its post and then — in ``restore()`` — back to the start, on Give up nowhere. So a
primitive implementation that forgets to restore, or lies about its post, shows up in the
monitor just as it would on a robot.

Decision rows are not registered: the executor decides them (they do not move the robot).
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from campaigns.fault_plans import FaultPlan, Memo
from planner.compiled import CompiledMission
from planner.registry import PrimitiveImpl, Registry
from primitives.base import ActionPrimitive, Call, Status
from spec.expr import Value
from spec.model import Outcome, RowKind

__all__ = [
    "AbstractBackend",
    "AbstractPrimitive",
    "BackendFactory",
    "PrimitiveFactory",
    "abstract_backend",
]

Values = tuple[Value, ...]


class AbstractPrimitive(ActionPrimitive):
    """One primitive of the abstract world; subclass it to plant bugs in tests."""

    def __init__(self, backend: AbstractBackend, name: str) -> None:
        self.backend = backend
        self.name = name
        self._outcome = Outcome.OK
        self._start: list[Value] = []
        self._target: Values = ()
        self._values: Values = ()
        self._duration = 0.0

    def start(self, call: Call) -> None:
        b = self.backend
        c = b.compiled
        self.row = c.rows[call.row]
        self._start = b.physical
        values, possible = b.situation(call.row, call.knowledge)
        self._values = values
        if not possible:
            self._outcome = Outcome.GIVEUP
            self._target = values
        else:
            outcome = possible[0]
            if len(possible) > 1:
                outcome = b.source.choose(self.row, possible)
                b.choices.append(outcome)
            self._outcome = outcome
            targets = c.targets(call.row, outcome, values)
            self._target = targets[b.rng.randrange(len(targets))] if len(targets) > 1 \
                else targets[0]
        self._duration = self.row.duration or 0.0

    def step(self) -> Status:
        b = self.backend
        c = b.compiled
        b.clock += self._duration
        if self._outcome is Outcome.OK:
            b.set_physical(self._target)
            return Status.SUCCESS
        if self._outcome is Outcome.FAIL:
            # Part of the way: the physical effect of a Success, then abort.
            oks = c.targets(self.row.id, Outcome.OK, self._values)
            if oks:
                b.set_physical(oks[0])
            return Status.FAIL
        return Status.GIVEUP

    def restore(self) -> None:
        self.backend.set_physical_part(self._start)

    def learned(self) -> Mapping[str, Value]:
        c = self.backend.compiled
        if self._outcome is Outcome.GIVEUP:
            return {}
        t, v = self._target, self._values
        return {c.names[i]: t[i] for i in c.knowledge_idx if t[i] != v[i]}

    def elapsed(self) -> float:
        return self._duration


#: Builds the implementation of one primitive name for a backend (default: AbstractPrimitive).
PrimitiveFactory = Callable[["AbstractBackend", str], PrimitiveImpl]


class AbstractBackend:
    """One run's abstract world: physical values, the fault source, the choices made."""

    def __init__(self, compiled: CompiledMission, fault_plan: FaultPlan, seed: int, *,
                 factories: Mapping[str, PrimitiveFactory] | None = None,
                 memo: Memo | None = None) -> None:
        self.compiled = compiled
        self._memo: Memo = {} if memo is None else memo
        self._init = [compiled.initial().values[i] for i in compiled.physical_idx]
        names = sorted({r.primitive for r in compiled.mission.rows if r.kind is RowKind.ACTION})
        made = factories or {}
        self._registry = Registry({
            n: (made[n](self, n) if n in made else AbstractPrimitive(self, n)) for n in names})
        self.reset(fault_plan, seed)

    def reset(self, fault_plan: FaultPlan, seed: int) -> None:
        """Start a new run (same primitives, fresh world, fresh RNG)."""
        # Two streams, so replaying the chosen outcomes as a Schedule reproduces the run:
        # one for the fault plan, one for choosing among the states a post allows.
        self.rng = random.Random(seed)
        self.source = fault_plan.source(random.Random(f"faults:{seed}"), self._memo)
        self.physical: list[Value] = list(self._init)
        self.choices: list[Outcome] = []
        self.clock = 0.0
        self._view: dict[str, Value] | None = None

    @property
    def registry(self) -> Registry:
        return self._registry

    def abstract(self) -> Mapping[str, Value]:
        view = self._view
        if view is None:
            view = self._view = dict(zip(self.compiled.physical_names, self.physical))
        return view

    def sim_time(self) -> float:
        return self.clock

    # ------------------------------------------------------------ for primitives

    def situation(self, row_id: int, knowledge: Mapping[str, Value]
                  ) -> tuple[Values, tuple[Outcome, ...]]:
        """The full value vector (physical from the world, knowledge from the call) and the
        outcomes the model allows from it."""
        c = self.compiled
        key = (row_id, tuple(self.physical), tuple([knowledge[n] for n in c.knowledge_names]))
        got: tuple[Values, tuple[Outcome, ...]] | None = self._memo.get(key)
        if got is None:
            out: list[Value] = list(c.initial().values)
            for i, value in zip(c.physical_idx, key[1]):
                out[i] = value
            for i, value in zip(c.knowledge_idx, key[2]):
                out[i] = value
            values = tuple(out)
            got = (values, c.possible(row_id, values))
            self._memo[key] = got
        return got

    def set_physical(self, full: Values) -> None:
        """Move the world to the physical part of a full value vector."""
        self.set_physical_part([full[i] for i in self.compiled.physical_idx])

    def set_physical_part(self, physical: list[Value]) -> None:
        if physical != self.physical:
            self.physical = list(physical)
            self._view = None


@dataclass(frozen=True, slots=True)
class BackendFactory:
    """A picklable recipe for per-run abstract backends (what campaign workers receive)."""

    factories: tuple[tuple[str, PrimitiveFactory], ...] = ()

    def __call__(self, compiled: CompiledMission, plan: FaultPlan, seed: int,
                 memo: Memo | None = None) -> AbstractBackend:
        return AbstractBackend(compiled, plan, seed, factories=dict(self.factories), memo=memo)


def abstract_backend(**factories: PrimitiveFactory) -> BackendFactory:
    """``abstract_backend(APPROACH=LyingApproach)``: the abstract backend with some primitives
    replaced (how the quality tests plant bugs)."""
    return BackendFactory(tuple(sorted(factories.items())))
