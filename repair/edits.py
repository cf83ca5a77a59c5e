"""The edit space of ``aprim repair``: the kinds of edit, their costs, and applying them.

An :class:`Edit` changes one *slot* of the table (a row's ``retries``, ``exhausted``, ``ok`` or
``fail``, a decision row's counter, with ``--contracts`` a row's ``pre``); a repair is a set of
edits with at most one per slot. :func:`edit_space` lists the candidates of a mission and
:func:`apply_edits` builds the edited :class:`~spec.model.Mission` (pure data, no solver).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields, replace
from enum import Enum

from spec.errors import UNKNOWN_LOCATION, SpecError
from spec.expr import BoolOp, Expr, IntType, Type, parse_expr, render
from spec.model import Contract, Mission, Row, RowKind, Variable

__all__ = [
    "Costs",
    "Edit",
    "EditKind",
    "EditSpace",
    "apply_edits",
    "counter_name",
    "edit_space",
    "parse_costs",
]


class EditKind(str, Enum):
    """What an edit does; each kind has its own cost in :class:`Costs`."""

    RETRIES = "retries"      # add a retry budget to a row, or raise the one it has
    EXHAUSTED = "exhausted"  # set where a spent budget's Fail goes
    REDIRECT = "redirect"    # send an existing ok / fail successor elsewhere
    SUCCESSOR = "successor"  # add a missing ok / fail successor
    GIVEUP = "giveup"        # add a path to GIVEUP (a successor or exhausted edge to it)
    COUNTER = "counter"      # a budget counter for a decision row (as CHANGE's shelf counter)
    WEAKEN_PRE = "weaken-pre"  # only with --contracts: drop a precondition or one conjunct


@dataclass(frozen=True, slots=True)
class Costs:
    """What each kind of edit costs; the repair minimises the total. All must be >= 1."""

    retries: int = 1
    exhausted: int = 1
    redirect: int = 2
    successor: int = 2
    giveup: int = 1
    counter: int = 2
    weaken_pre: int = 3

    def of(self, kind: EditKind) -> int:
        return int(getattr(self, kind.value.replace("-", "_")))


def parse_costs(text: str) -> Costs:
    """``"redirect=1,giveup=3"`` -> :class:`Costs` (unnamed kinds keep their defaults).

    Raises:
        ValueError: an unknown kind, or a cost that is not a positive integer.
    """
    known = {f.name.replace("_", "-"): f.name for f in fields(Costs)}
    values: dict[str, int] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or name not in known:
            raise ValueError(f"expected KIND=COST with KIND one of {', '.join(known)}; got {part!r}")
        try:
            cost = int(value)
        except ValueError:
            raise ValueError(f"cost of {name} must be an integer, got {value.strip()!r}") from None
        if cost < 1 or cost > 1000:
            raise ValueError(f"cost of {name} must be between 1 and 1000, got {cost}")
        values[known[name]] = cost
    return Costs(**values)


@dataclass(frozen=True, slots=True)
class Edit:
    """One change to one slot of the table.

    ``value`` is the new retries count (RETRIES), the target row (EXHAUSTED, REDIRECT,
    SUCCESSOR, GIVEUP), the counter variable's name (COUNTER), or the weakened ``pre`` text
    (WEAKEN_PRE; ``None`` drops the precondition).
    """

    row: int
    kind: EditKind
    field: str  # retries | exhausted | ok | fail | counter | pre
    value: int | str | None
    cost: int
    was: int | str | None = None  # the slot's value before the edit (None: absent)

    @property
    def slot(self) -> tuple[int, str]:
        return (self.row, self.field)

    def describe(self) -> str:
        """``retries 3``, ``fail → 9 (was 5)``, ``counter row10_left``, ``pre dropped``."""
        if self.kind is EditKind.RETRIES:
            return f"retries {self.value}" + ("" if self.was is None else f" (was {self.was})")
        if self.kind is EditKind.COUNTER:
            return (f"counter {self.value} (ok only while {self.value} > 0, "
                    f"each ok counts it down)")
        if self.kind is EditKind.WEAKEN_PRE:
            new = "dropped" if self.value is None else f"weakened to {self.value!r}"
            return f"pre {new} (was {self.was!r}) — CONTRACT EDITED"
        was = "" if self.was is None else f" (was {self.was})"
        return f"{self.field} → {self.value}{was}"

    def sort_key(self) -> tuple[int, int, str]:
        order = ("counter", "retries", "exhausted", "ok", "fail", "pre")
        return (self.row, order.index(self.field), str(self.value))


def counter_name(mission: Mission, row: Row) -> str:
    """A fresh variable name for ``row``'s counter (``row10_left``, ``row10_left_1``...)."""
    taken = {v.name for v in mission.variables}
    base = f"row{row.id}_left"
    name, k = base, 0
    while name in taken:
        k += 1
        name = f"{base}_{k}"
    return name


@dataclass(frozen=True, slots=True)
class EditSpace:
    """Every candidate edit of a mission, by row, and the edits each one needs alongside."""

    mission: Mission
    by_row: Mapping[int, tuple[Edit, ...]]
    budget: int  # the retries count a RETRIES edit sets, and a counter's start value

    def edits(self) -> tuple[Edit, ...]:
        return tuple(e for row in sorted(self.by_row) for e in self.by_row[row])

    def on_rows(self, rows: Iterable[int]) -> tuple[Edit, ...]:
        return tuple(e for r in sorted(set(rows)) for e in self.by_row.get(r, ()))

    def requires(self, edit: Edit) -> Edit | None:
        """The RETRIES edit an EXHAUSTED edit needs on a row that has no budget yet."""
        if edit.field != "exhausted" or self.mission.row(edit.row).retries is not None:
            return None
        return next(e for e in self.by_row[edit.row] if e.field == "retries")

    def valid(self, edits: Iterable[Edit]) -> bool:
        """At most one edit per slot, and every edit's requirement present."""
        chosen = list(edits)
        slots = [e.slot for e in chosen]
        if len(set(slots)) != len(slots):
            return False
        return all((req := self.requires(e)) is None or req in chosen for e in chosen)


def _conjuncts(expr: Expr) -> list[Expr]:
    if isinstance(expr, BoolOp) and expr.op == "and":
        return [c for a in expr.args for c in _conjuncts(a)]
    return [expr]


def edit_space(mission: Mission, costs: Costs = Costs(), *, budget: int = 3,
               contracts: bool = False, targets: str = "recovery") -> EditSpace:
    """The candidate edits of ``mission``.

    Successor targets (``ok``/``fail``/``exhausted``): with ``targets="recovery"`` (the
    default) the GIVEUP rows and the action rows without a precondition (recovery rows such
    as "MOVE_TO START"), so that the space grows linearly with the table; with ``targets="all"`` every action and decision row as well. GOAL is never a
    target (jumping to GOAL would skip the work the table describes) and neither is START.
    """
    if targets not in ("recovery", "all"):
        raise ValueError(f"targets must be 'recovery' or 'all', not {targets!r}")
    if budget < 1:
        raise ValueError("the budget a repair adds must be at least 1")
    giveups = [r.id for r in mission.rows if r.kind is RowKind.GIVEUP]
    workers = [r.id for r in mission.rows if r.kind in (RowKind.ACTION, RowKind.DECISION)]
    if targets == "recovery":
        workers = [r for r in workers
                   if mission.row(r).pre is None and mission.row(r).kind is RowKind.ACTION]
    goals = sorted(set(giveups) | set(workers))
    by_row: dict[int, tuple[Edit, ...]] = {}
    for row in mission.rows:
        if row.terminal:
            continue
        out: list[Edit] = []

        def edge(field: str, target: int, was: int | None, rid: int = row.id,
                 into: list[Edit] = out) -> None:
            kind = (EditKind.GIVEUP if target in giveups else
                    EditKind.SUCCESSOR if was is None else EditKind.REDIRECT)
            into.append(Edit(rid, kind, field, target, costs.of(kind), was))

        if row.kind is not RowKind.START:
            if row.retries is None or row.retries < budget:
                out.append(Edit(row.id, EditKind.RETRIES, "retries", budget,
                                costs.of(EditKind.RETRIES), row.retries))
            current = row.exhausted if row.retries is not None else mission.giveup.id
            for t in goals:
                if t != current:
                    if t in giveups:
                        edge("exhausted", t, row.exhausted)
                    else:
                        out.append(Edit(row.id, EditKind.EXHAUSTED, "exhausted", t,
                                        costs.of(EditKind.EXHAUSTED), row.exhausted))
        for field in ("ok",) if row.kind is RowKind.START else ("ok", "fail"):
            was = getattr(row, field)
            for t in goals:
                if t != was:
                    edge(field, t, was)
        if row.kind is RowKind.DECISION:
            out.append(Edit(row.id, EditKind.COUNTER, "counter", counter_name(mission, row),
                            costs.of(EditKind.COUNTER)))
        if contracts and row.pre is not None:
            was_text = str(row.pre)
            out.append(Edit(row.id, EditKind.WEAKEN_PRE, "pre", None,
                            costs.of(EditKind.WEAKEN_PRE), was_text))
            parts = _conjuncts(row.pre.expr)
            if len(parts) > 1:
                for i in range(len(parts)):
                    rest = " and ".join(f"({render(p)})" for j, p in enumerate(parts) if j != i)
                    out.append(Edit(row.id, EditKind.WEAKEN_PRE, "pre", rest,
                                    costs.of(EditKind.WEAKEN_PRE), was_text))
        by_row[row.id] = tuple(out)
    return EditSpace(mission, by_row, budget)


def _types(variables: Iterable[Variable]) -> dict[str, Type | IntType]:
    return {v.name: v.type for v in variables}


def _contract(text: str, variables: Iterable[Variable], field: str, *,
              allow_old: bool = False) -> Contract:
    try:
        expr = parse_expr(text, _types(variables), UNKNOWN_LOCATION, field, allow_old=allow_old)
    except SpecError as exc:  # pragma: no cover - the texts are built here from parsed ones
        raise AssertionError(f"repair built an ill-typed contract {text!r}: {exc}") from exc
    return Contract(expr, text, UNKNOWN_LOCATION, field)


def _and(extra: str, existing: Contract | None) -> str:
    return extra if existing is None else f"{extra} and ({existing.text})"


def counter_contracts(row: Row, name: str) -> tuple[str, str]:
    """The ``ok_if`` and ``post`` texts a COUNTER edit gives ``row``."""
    return (_and(f"{name} > 0", row.ok_if),
            _and(f"{name} == old({name}) - 1", row.post))


def apply_edits(mission: Mission, edits: Iterable[Edit], budget: int = 3) -> Mission:
    """``mission`` with ``edits`` made (a new Mission; the given one is not changed)."""
    chosen = sorted(edits, key=Edit.sort_key)
    variables = list(mission.variables)
    for e in chosen:
        if e.kind is EditKind.COUNTER:
            assert isinstance(e.value, str)
            variables.append(Variable(e.value, IntType(0, budget), budget, False,
                                      mission.row(e.row).loc))
    by_row: dict[int, list[Edit]] = {}
    for e in chosen:
        by_row.setdefault(e.row, []).append(e)
    rows: list[Row] = []
    for row in mission.rows:
        index = mission.rows.index(row)
        for e in by_row.get(row.id, ()):
            field = f"rows[{index}].{e.field}"
            if e.field == "retries":
                assert isinstance(e.value, int)
                row = replace(row, retries=e.value, exhausted=(
                    row.exhausted if row.exhausted is not None else mission.giveup.id))
            elif e.field in ("exhausted", "ok", "fail"):
                assert isinstance(e.value, int)
                if e.field == "exhausted":
                    row = replace(row, exhausted=e.value)
                elif e.field == "ok":
                    row = replace(row, ok=e.value)
                else:
                    row = replace(row, fail=e.value)
            elif e.field == "counter":
                assert isinstance(e.value, str)
                ok_if, post = counter_contracts(row, e.value)
                row = replace(row, ok_if=_contract(ok_if, variables, f"rows[{index}].ok_if"),
                              post=_contract(post, variables, f"rows[{index}].post",
                                             allow_old=True))
            elif e.field == "pre":
                row = replace(row, pre=None if e.value is None else
                              _contract(str(e.value), variables, field))
        rows.append(row)
    return replace(mission, variables=tuple(variables), rows=tuple(rows), _index={})
