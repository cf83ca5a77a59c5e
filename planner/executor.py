"""The decision program: plan, run one primitive at a time, monitor, re-plan after a Fail.

The executor never touches the robot while a primitive runs: it abstracts the world into the
spec's variables, checks the row's ``pre``, hands control to the primitive, waits for its
outcome, abstracts the world again and checks the contract (:mod:`planner.monitor`). Then it
follows the table's OK / Fail / exhausted edge exactly as :mod:`spec.semantics` does, re-plans
after a Fail, and stops at GOAL, GIVEUP, a contract violation, a stuck row or the step limit.
Every ending is a :class:`RunResult` with a status; nothing is raised for a failed run.

Knowledge variables (what the program has learned) are kept by the executor and updated from
each primitive's reported knowledge; physical variables come from ``backend.abstract()``.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import networkx as nx

from planner.compiled import CompiledMission, Edge
from planner.model_graph import reachable_graph
from planner.monitor import Check, Monitor, first_failure
from planner.property_monitor import PropertyMonitor
from planner.registry import Backend, PrimitiveImpl, Registry
from planner.search import Planner, PlanResult
from planner.verification import Checker, Verification, verify
from primitives.base import Call, PrimitiveResult
from proofs.verdict import CheckReport
from spec.expr import Value
from spec.model import Mission, Outcome, RowKind
from spec.semantics import State

__all__ = [
    "DEFAULT_STEP_LIMIT",
    "Executor",
    "RunResult",
    "RunStatus",
    "StepRecord",
    "Violation",
    "default_step_limit",
    "execute",
]

#: Step limit for missions whose model has no finite bound (unverified missions with cycles).
DEFAULT_STEP_LIMIT = 1000

Values = tuple[Value, ...]


class RunStatus(str, Enum):
    GOAL = "goal"
    GIVEUP = "giveup"
    VIOLATION = "violation"      # a contract the proof assumed was broken at run time
    STEP_LIMIT = "step-limit"
    STUCK = "stuck"              # the table has no successor for what happened
    REFUSED = "refused"          # not verified (and not run --unverified)
    ERROR = "error"              # a primitive or the backend misbehaved (raised, bad value)


@dataclass(frozen=True, slots=True)
class Violation:
    step: int
    row: int
    check: str
    message: str


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One executed primitive (the trace's step record)."""

    index: int
    row: int
    primitive: str
    param: str | None
    outcome: Outcome
    exhausted: bool
    next_row: int | None
    before: Values
    after: Values
    spent_before: tuple[int, ...]
    spent_after: tuple[int, ...]
    checks: tuple[Check, ...]
    wall: float
    sim_time: float
    ticks: int = 0
    message: str = ""
    replan: PlanResult | None = None
    notes: Mapping[str, Any] = field(default_factory=dict)  # the backend's step_notes()


@dataclass(frozen=True, slots=True)
class RunResult:
    status: RunStatus
    reason: str
    steps: int
    final: State
    verified: bool
    seed: int
    plan: PlanResult | None = None
    violation: Violation | None = None
    records: tuple[StepRecord, ...] = ()
    edges: frozenset[Edge] = field(default_factory=frozenset)

    @property
    def ok(self) -> bool:
        """Ended as the model allows (GOAL or GIVEUP)."""
        return self.status in (RunStatus.GOAL, RunStatus.GIVEUP)


def default_step_limit(compiled: CompiledMission) -> int:
    """The longest run the model allows (its proved bound), else :data:`DEFAULT_STEP_LIMIT`.

    Enumerating the model takes about a second for the book mission, and every executor,
    replay and campaign of a mission asks for the same number: it is remembered per
    (frozen, hashable) :class:`Mission`, a pure function of it, for the last few missions.
    """
    return _model_bound(compiled.mission)


@functools.lru_cache(maxsize=16)
def _model_bound(mission: Mission) -> int:
    graph, complete = reachable_graph(CompiledMission(mission))
    if complete and nx.is_directed_acyclic_graph(graph):
        return max(int(nx.dag_longest_path_length(graph)), 1)
    return DEFAULT_STEP_LIMIT


class Executor:
    """Runs one mission many times (memo tables are shared across runs; one per worker)."""

    def __init__(self, mission: Mission | CompiledMission, *,
                 verification: Verification | None = None,
                 checker: Checker | None = None, report: CheckReport | None = None,
                 unverified: bool = False, step_limit: int | None = None,
                 planner: Planner | None = None) -> None:
        self.compiled = mission if isinstance(mission, CompiledMission) else CompiledMission(mission)
        self.mission = self.compiled.mission
        self.verification = verification or verify(self.mission, checker=checker,
                                                   unverified=unverified, report=report)
        self.planner = planner or Planner(self.compiled)
        self.monitor = Monitor(self.compiled)
        self.properties = PropertyMonitor(self.mission)  # issue 14: temporal obligations
        self._step_limit = step_limit
        self._names = self.compiled.names
        self._knowledge_names = frozenset(self.compiled.knowledge_names)
        self._registry: Registry | None = None
        self._impls: dict[int, PrimitiveImpl | None] = {}

    @property
    def step_limit(self) -> int:
        if self._step_limit is None:
            self._step_limit = default_step_limit(self.compiled)
        return self._step_limit

    # ------------------------------------------------------------ one run

    def run(self, backend: Backend, *, seed: int = 0, record: bool = True) -> RunResult:
        """Execute the mission once against ``backend``.

        Raises :class:`spec.errors.SpecError` only for bad input: a registry that lacks an
        action row's primitive.
        """
        c = self.compiled
        state = c.initial()
        v = self.verification
        if not v.allowed:
            return RunResult(RunStatus.REFUSED, v.reason, 0, state, False, seed)
        registry = backend.registry
        if registry is not self._registry:
            registry.check(self.mission)
            self._registry = registry
            self._impls = {r.id: registry.get(r.primitive) for r in self.mission.rows}
        impls = self._impls
        notes_of = getattr(backend, "step_notes", None)  # optional: FunctionBackend has it
        limit = self.step_limit
        monitor, planner, rows = self.monitor, self.planner, c.rows
        first_plan = planner.plan(state)
        records: list[StepRecord] = []
        edges: set[int] = set()
        knowledge = {n: state.values[c.index[n]] for n in c.knowledge_names}
        # The world as last observed: a primitive's end is the next one's start, since
        # nothing runs in between (the executor never moves the robot itself).
        observed: Values | None = None
        i = 0

        def end(status: RunStatus, reason: str, violation: Violation | None = None) -> RunResult:
            return RunResult(status, reason, i, state, v.verified, seed, first_plan, violation,
                             tuple(records), frozenset(c.edge_list[e] for e in edges))

        props = self.properties if self.properties.active else None
        if props is not None and (pv := props.start(state)) is not None:
            return end(RunStatus.VIOLATION, pv.message,
                       Violation(0, state.row, pv.obligation, pv.message))
        while True:
            row = rows[state.row]
            if row.kind in _TERMINAL:
                if props is not None and (pv := props.finish(state)) is not None:
                    return end(RunStatus.VIOLATION, pv.message,
                               Violation(i, row.id, pv.obligation, pv.message))
                if row.kind is RowKind.GIVEUP:
                    return end(RunStatus.GIVEUP, f"reached GIVEUP row {row.id}")
                bad = first_failure(monitor.at_goal(row.id, state.values))
                if bad is not None:
                    return end(RunStatus.VIOLATION, bad.message,
                               Violation(i, row.id, bad.name, bad.message))
                return end(RunStatus.GOAL, f"reached GOAL row {row.id} in {i} steps")
            if i >= limit:
                return end(RunStatus.STEP_LIMIT, f"step limit {limit} reached at row {row.id} "
                                                 f"{row.label}")
            if record:
                t0, sim0 = time.perf_counter(), backend.sim_time()
            if observed is None:
                try:
                    observed = self._observe(backend, knowledge)
                except _BackendError as exc:
                    return end(RunStatus.ERROR, str(exc))
                state = State(state.row, observed, state.spent)
            before = observed
            checks, bad = monitor.before(row.id, before)
            if bad is not None:
                return end(RunStatus.VIOLATION, bad.message, Violation(i, row.id, bad.name,
                                                                      bad.message))
            impl = impls[row.id]
            try:
                if impl is None:
                    result = self._decide(row.id, before)
                else:
                    result = impl.run(Call(row.id, row.primitive, row.param, dict(knowledge)))
                    if not isinstance(result, PrimitiveResult):
                        raise TypeError(f"run() returned {type(result).__name__}, "
                                        f"not a PrimitiveResult")
                for name, value in result.knowledge.items():
                    if name not in knowledge:
                        raise TypeError(f"reported '{name}' as knowledge, which is not a "
                                        f"knowledge variable")
                    knowledge[name] = value
                after = observed = self._observe(backend, knowledge)
            except Exception as exc:  # a misbehaving primitive or backend ends the run
                return end(RunStatus.ERROR, f"row {row.id} {row.label}: "
                                            f"{type(exc).__name__}: {exc}")
            outcome = result.outcome
            checks_after, bad = monitor.after(row.id, outcome, before, after)
            target, spent, exhausted, edge = c.move(row.id, outcome, state.spent)
            next_state = None
            replan = None
            if target is not None:
                if edge is not None:
                    edges.add(edge)
                next_state = State(target, after, spent)
                if outcome is Outcome.FAIL and bad is None:
                    replan = planner.plan(next_state)
            if record:
                notes = notes_of() if impl is not None and callable(notes_of) else {}
                records.append(StepRecord(
                    i, row.id, row.primitive, row.param, outcome, exhausted, target, before,
                    after, state.spent, spent, checks + checks_after, time.perf_counter() - t0,
                    backend.sim_time() - sim0, result.ticks, result.message, replan,
                    dict(notes)))
            i += 1
            if bad is not None:
                state = State(state.row, after, spent)
                return end(RunStatus.VIOLATION, bad.message,
                           Violation(i - 1, row.id, bad.name, bad.message))
            if next_state is None:
                state = State(state.row, after, spent)
                return end(RunStatus.STUCK, f"row {row.id} {row.label} has no successor on "
                                            f"{outcome.value}")
            if props is not None and (pv := props.step(next_state, outcome)) is not None:
                state = next_state
                return end(RunStatus.VIOLATION, pv.message,
                           Violation(i - 1, row.id, pv.obligation, pv.message))
            state = next_state

    def _observe(self, backend: Backend, knowledge: dict[str, Value]) -> Values:
        world = backend.abstract()
        try:
            values = tuple([world[n] if n in world else knowledge[n] for n in self._names])
        except KeyError as exc:
            raise _BackendError(f"the backend did not report physical variable "
                                f"{exc.args[0]!r}") from None
        if self._knowledge_names & world.keys():
            for name in self._knowledge_names & world.keys():
                knowledge[name] = world[name]
        return values

    def _decide(self, row_id: int, values: Values) -> PrimitiveResult:
        """A decision row without an implementation: its guard decides, its post updates
        knowledge (the first state the post allows)."""
        c = self.compiled
        possible = c.possible(row_id, values)
        if not possible:
            return PrimitiveResult(Outcome.GIVEUP, message="no outcome is possible")
        outcome = possible[0]
        target = c.targets(row_id, outcome, values)[0]
        learned = {c.names[i]: target[i] for i in c.knowledge_idx if target[i] != values[i]}
        return PrimitiveResult(outcome, message="decided by the executor", knowledge=learned)


_TERMINAL = frozenset({RowKind.GOAL, RowKind.GIVEUP})


class _BackendError(Exception):
    pass


def execute(mission: Mission, backend: Backend, *, seed: int = 0,
            step_limit: int | None = None, unverified: bool = False,
            checker: Checker | None = None, report: CheckReport | None = None,
            record: bool = True) -> RunResult:
    """Run ``mission`` once against ``backend`` (verified by default).

    A mission that is not fully PROVED gives ``RunStatus.REFUSED`` with the failed obligation
    in ``reason``, unless ``unverified=True``. To write a trace, pass the result to
    :func:`planner.trace.write_trace`.
    """
    executor = Executor(mission, checker=checker, report=report, unverified=unverified,
                        step_limit=step_limit)
    return executor.run(backend, seed=seed, record=record)

