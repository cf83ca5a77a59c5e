"""The mission data model: variables, table rows with contracts, the mission. Pure data.

Nothing here knows about solvers, planners or robots; ``proofs/`` and ``planner/`` read it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Union

from spec.errors import Location
from spec.expr import BoolType, EnumType, Expr, IntType, Value, render
from spec.properties import Property

__all__ = [
    "DECISION_PRIMITIVES",
    "Contract",
    "Invariant",
    "Mission",
    "Outcome",
    "OutcomeRates",
    "Row",
    "RowKind",
    "VarType",
    "Variable",
]

VarType = Union[BoolType, IntType, EnumType]

#: Primitives that decide rather than move: they never give up, and by default they fail
#: exactly when their ``ok_if`` guard is false.
DECISION_PRIMITIVES = frozenset({"START", "CHANGE"})


class Outcome(str, Enum):
    """How a primitive ends (the seed's Success / Fail / Give up)."""

    OK = "ok"
    FAIL = "fail"
    GIVEUP = "giveup"


class RowKind(str, Enum):
    START = "start"
    ACTION = "action"
    DECISION = "decision"
    GOAL = "goal"
    GIVEUP = "giveup"


@dataclass(frozen=True, slots=True)
class Variable:
    """A state variable. Physical ones are restored by a Fail; knowledge ones are not."""

    name: str
    type: VarType
    init: Value
    physical: bool
    loc: Location

    def domain(self) -> Sequence[Value]:
        """Every value the variable may take; an int's is a ``range`` (O(1) to build, to
        measure and to test membership in, whatever its width)."""
        t = self.type
        if isinstance(t, IntType):
            return range(t.lo, t.hi + 1)
        if isinstance(t, EnumType):
            return t.values
        return (False, True)


@dataclass(frozen=True, slots=True)
class Contract:
    """An expression together with its source text and location, for reports and errors."""

    expr: Expr
    text: str
    loc: Location
    field: str  # e.g. "rows[3].pre"

    def __str__(self) -> str:
        return render(self.expr)


@dataclass(frozen=True, slots=True)
class OutcomeRates:
    """Per-outcome probabilities of a primitive (they sum to 1)."""

    ok: float
    fail: float
    giveup: float

    def of(self, outcome: Outcome) -> float:
        return {Outcome.OK: self.ok, Outcome.FAIL: self.fail, Outcome.GIVEUP: self.giveup}[outcome]


@dataclass(frozen=True, slots=True)
class Row:
    """One row of the action-primitive transition table.

    ``ok``/``fail`` are successor row ids (``None`` where the table leaves the edge open).
    With ``retries = N`` the Fail edge is followed at most N times over the whole run (budgets
    never reset); the next Fail goes to ``exhausted``.
    """

    id: int
    primitive: str
    kind: RowKind
    loc: Location
    param: str | None = None
    pre: Contract | None = None
    post: Contract | None = None
    on_fail: Contract | None = None
    ok_if: Contract | None = None
    fail_if: Contract | None = None
    can_give_up: bool = True
    ok: int | None = None
    fail: int | None = None
    retries: int | None = None
    exhausted: int | None = None
    rates: OutcomeRates | None = None
    duration: float | None = None
    field_locs: tuple[tuple[str, Location], ...] = ()
    #: On a GIVEUP row: the condition its routed give-ups must leave (overrides the mission's).
    giveup_condition: Contract | None = None

    @property
    def terminal(self) -> bool:
        return self.kind in (RowKind.GOAL, RowKind.GIVEUP)

    @property
    def label(self) -> str:
        """``MOVE_TO(TARGET_POS)``-style label for reports."""
        return f"{self.primitive}({self.param})" if self.param else self.primitive

    def loc_of(self, name: str) -> Location:
        """Where field ``name`` of this row was written (the row itself when absent)."""
        for key, loc in self.field_locs:
            if key == name:
                return loc
        return self.loc


@dataclass(frozen=True, slots=True)
class Invariant:
    name: str
    contract: Contract


@dataclass(frozen=True, slots=True)
class Mission:
    """A whole mission: variables, the table, the goal condition and user invariants."""

    name: str
    variables: tuple[Variable, ...]
    rows: tuple[Row, ...]
    source: str
    loc: Location
    goal: Contract | None = None
    invariants: tuple[Invariant, ...] = ()
    description: str = ""
    #: What every GIVEUP state the table routes to must satisfy (``giveup:`` in the file).
    giveup_condition: Contract | None = None
    #: The user's temporal properties (``properties:``), each an obligation of ``aprim check``.
    properties: tuple[Property, ...] = ()
    _index: dict[int, Row] = field(default_factory=dict, compare=False, repr=False, hash=False)

    _first: dict[RowKind, Row] = field(default_factory=dict, compare=False, repr=False,
                                       hash=False)

    def __post_init__(self) -> None:
        self._index.update({r.id: r for r in self.rows})
        for r in self.rows:  # start and giveup are asked for per row: keep them O(1)
            self._first.setdefault(r.kind, r)

    def row(self, row_id: int) -> Row:
        return self._index[row_id]

    def has_row(self, row_id: int) -> bool:
        return row_id in self._index

    @property
    def start(self) -> Row:
        got = self._first.get(RowKind.START)
        return got if got is not None else next(r for r in self.rows if r.kind is RowKind.START)

    @property
    def giveup(self) -> Row:
        """The GIVEUP row that Give up outcomes and exhausted budgets go to by default."""
        got = self._first.get(RowKind.GIVEUP)
        return got if got is not None else next(r for r in self.rows
                                                if r.kind is RowKind.GIVEUP)

    def var(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    @property
    def physical(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.physical)

    @property
    def knowledge(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if not v.physical)

    def initial_values(self) -> dict[str, Value]:
        return {v.name: v.init for v in self.variables}
