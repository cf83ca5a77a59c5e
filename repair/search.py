"""The repair search: a counterexample-guided loop over z3's ``Optimize``.

Each candidate edit set ``S`` is applied and checked with the ordinary checker. Every
obligation it leaves unproved yields counterexamples; a counterexample path ``π`` (or, for an
obligation refuted without a path such as GOAL unreachable, the rows reachable in the table)
depends only on the configuration of the rows it visits. So every repair must *differ from S on
those rows*: select an edit on them that ``S`` lacks, or drop one that ``S`` has. That clause
is sound (no repair violates it); the cheapest edit set satisfying all clauses found so far is
therefore a lower bound, and once it proves it is a minimum-cost repair. When no edit set
satisfies the clauses (z3 answers unsat) no repair exists within the edit space and
``max_edits``. The loop ends because each clause rules out the current candidate.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import z3

from proofs.verdict import CheckReport, Trace, VerdictStatus
from repair.edits import Edit, EditKind, EditSpace, apply_edits
from spec.model import Mission, Outcome, RowKind

__all__ = ["Conflict", "SearchResult", "cegar", "reachable_rows", "trace_slots", "trace_text"]

Checker = Callable[[Mission], CheckReport]


@dataclass(frozen=True, slots=True)
class Conflict:
    """One counterexample and the clause it adds: select one of ``add`` or drop one of ``drop``."""

    obligation: str
    counterexample: str  # e.g. "lasso [5 -fail-> 5]" or "rows reachable from START: 0 1 2"
    message: str
    core: tuple[str, ...]
    add: tuple[Edit, ...]
    drop: tuple[Edit, ...]
    candidate: tuple[Edit, ...]  # the edit set whose check produced it
    first: bool  # found in the check of the unedited mission


@dataclass(frozen=True, slots=True)
class SearchResult:
    """``edits`` is the minimum-cost repair (None when none exists); ``alternatives`` are the
    other repairs of the same cost (with ``all_alternatives``)."""

    edits: tuple[Edit, ...] | None
    cost: int | None
    alternatives: tuple[tuple[Edit, ...], ...]
    conflicts: tuple[Conflict, ...]
    checks: int
    seconds: float
    original: CheckReport
    last: CheckReport
    incomplete: bool  # a check stayed UNKNOWN, so "none exists" is not proved
    unsat_below: str | None = None  # the minimality proof, in words
    unsat_obligations: tuple[str, ...] = field(default=())


def trace_text(trace: Trace) -> str:
    """Short form of a counterexample: ``lasso [5 -fail-> 5]`` or ``path 0 -ok-> 1 (stuck: ..)``."""
    def hop(i: int) -> str:
        s = trace.steps[i]
        return f"{s.row} -{s.outcome.value}->" if s.outcome is not None else f"{s.row}"

    if trace.loop_start is not None:
        loop = [hop(i) for i in range(trace.loop_start, len(trace.steps))]
        return "lasso [" + " ".join(loop) + f" {trace.steps[trace.loop_start].row}]"
    text = "path " + " ".join(hop(i) for i in range(len(trace.steps)))
    return text + (f" (stuck: {trace.stuck})" if trace.stuck else "")


def reachable_rows(mission: Mission) -> set[int]:
    """Rows reachable from START along ok / fail / exhausted edges and Give up (a superset of
    the rows any run can visit)."""
    seen = {mission.start.id}
    todo = [mission.start.id]
    giveup = mission.giveup.id
    while todo:
        row = mission.row(todo.pop())
        for t in (row.ok, row.fail, row.exhausted, None if row.terminal else giveup):
            if t is not None and t not in seen and mission.has_row(t):
                seen.add(t)
                todo.append(t)
    return seen


_ALL_SLOTS = frozenset({"ok", "fail", "retries", "exhausted", "counter", "pre"})
_STEP_SLOTS = {
    Outcome.OK: frozenset({"ok", "counter", "pre"}),
    Outcome.FAIL: frozenset({"fail", "retries", "exhausted", "counter", "pre"}),
    Outcome.GIVEUP: frozenset({"pre"}),
}


def trace_slots(trace: Trace) -> set[tuple[int, str]]:
    """The slots a counterexample path depends on: each step only on its own row's slots
    for the outcome it takes (an ok step on ``ok`` and the counter, a fail step on ``fail``,
    the budget and ``exhausted``...), the last state of a stuck path on all its row's slots.
    Keeping those slots as they are keeps the path a counterexample, whatever else changes.
    """
    out: set[tuple[int, str]] = set()
    for step in trace.steps:
        names = _ALL_SLOTS if step.outcome is None else _STEP_SLOTS[step.outcome]
        out.update((step.row, n) for n in names)
    return out


def _conflicts(report: CheckReport, space: EditSpace, candidate: tuple[Edit, ...],
               first: bool) -> list[Conflict]:
    out: list[Conflict] = []
    chosen = set(candidate)
    for v in report.failed():
        regions: list[tuple[str, set[tuple[int, str]]]] = []
        for t in v.traces:
            regions.append((trace_text(t), trace_slots(t)))
        if not regions:
            rows = reachable_rows(report.mission)
            regions.append(("rows reachable from START: " + " ".join(map(str, sorted(rows))),
                            {(r, n) for r in rows for n in _ALL_SLOTS}))
        for text, slots in regions:
            near = [e for e in space.on_rows({r for r, _ in slots}) if e.slot in slots]
            add = tuple(e for e in near if e not in chosen)
            drop = tuple(e for e in near if e in chosen)
            out.append(Conflict(v.obligation, text, v.message, v.core, add, drop, candidate,
                                first))
    return out


_TIE_BREAK = {EditKind.RETRIES: 0, EditKind.EXHAUSTED: 1, EditKind.COUNTER: 2,
              EditKind.SUCCESSOR: 3, EditKind.GIVEUP: 4, EditKind.REDIRECT: 5,
              EditKind.WEAKEN_PRE: 6}


_EDGES = frozenset({"ok", "fail", "exhausted"})


def goal_cut(mission: Mission, space: EditSpace, candidate: tuple[Edit, ...]) -> Conflict | None:
    """When the edited table's graph no longer reaches GOAL, the clause that rules this out:
    the rows ``R`` it reaches are closed under its edges, so every repair must give a row of
    ``R`` an edge leaving ``R`` or drop an edge edit the candidate made there (``reachable``
    needs a path to GOAL, and no path leaves a closed set). None when GOAL is reachable."""
    edited = apply_edits(mission, candidate, space.budget)
    rows = reachable_rows(edited)
    if any(edited.row(r).kind is RowKind.GOAL for r in rows):
        return None
    chosen = set(candidate)
    near = [e for e in space.on_rows(rows) if e.field in _EDGES]
    add = tuple(e for e in near if e not in chosen and e.value not in rows)
    drop = tuple(e for e in near if e in chosen)
    return Conflict("reachable", "table graph without a path to GOAL (rows reachable from "
                    f"START: {' '.join(map(str, sorted(rows)))})", "GOAL is not reachable",
                    (), add, drop, candidate, False)


class _Encoding:
    """Selector booleans for the edits met so far, and the clauses over them."""

    def __init__(self, space: EditSpace, max_edits: int) -> None:
        self.space = space
        self.max_edits = max_edits
        self.sel: dict[Edit, z3.BoolRef] = {}
        self.clauses: list[tuple[str, z3.BoolRef]] = []
        self.reach: list[z3.BoolRef] = []
        self.reach = self.goal_reachable()

    def var(self, e: Edit) -> z3.BoolRef:
        if e not in self.sel:
            self.sel[e] = z3.Bool(f"e{len(self.sel)}")
            req = self.space.requires(e)
            if req is not None:
                self.var(req)
        return self.sel[e]

    def add(self, c: Conflict) -> None:
        lits = [self.var(e) for e in c.add] + [z3.Not(self.var(e)) for e in c.drop]
        self.clauses.append((c.obligation, z3.Or(*lits) if lits else z3.BoolVal(False)))

    def goal_reachable(self) -> list[z3.BoolRef]:
        """GOAL reachable along the edited table's edges: necessary for the ``reachable``
        obligation, so sound to require of every candidate (levels rule out cyclic support)."""
        m = self.space.mission
        edits = [e for e in self.space.edits() if e.field in ("ok", "fail", "exhausted")]
        for e in edits:
            self.var(e)
        incoming: dict[int, list[z3.BoolRef]] = {r.id: [] for r in m.rows}
        reach = {r.id: z3.Bool(f"reach{r.id}") for r in m.rows}
        level = {r.id: z3.Int(f"level{r.id}") for r in m.rows}

        def edge(src: int, dst: int, present: z3.BoolRef) -> None:
            if m.has_row(dst):
                incoming[dst].append(z3.And(present, reach[src], level[src] < level[dst]))

        by_slot: dict[tuple[int, str], list[Edit]] = {}
        for e in edits:
            by_slot.setdefault(e.slot, []).append(e)
        for row in m.rows:
            if row.terminal:
                continue
            for name in ("ok", "fail", "exhausted"):
                alts = by_slot.get((row.id, name), [])
                current = getattr(row, name)
                if current is not None:
                    edge(row.id, current, z3.Not(z3.Or(*[self.sel[e] for e in alts]))
                         if alts else z3.BoolVal(True))
                for e in alts:
                    assert isinstance(e.value, int)
                    edge(row.id, e.value, self.sel[e])
        out: list[z3.BoolRef] = []
        for row in m.rows:
            if row.kind is RowKind.START:
                out.append(reach[row.id])
            else:
                out.append(z3.Implies(reach[row.id], z3.Or(*incoming[row.id])))
        out.append(z3.Or(*[reach[r.id] for r in m.rows if r.kind is RowKind.GOAL]))
        return out

    def structure(self) -> list[z3.BoolRef]:
        out: list[z3.BoolRef] = list(self.reach)
        slots: dict[tuple[int, str], list[z3.BoolRef]] = {}
        for e, s in self.sel.items():
            slots.setdefault(e.slot, []).append(s)
            req = self.space.requires(e)
            if req is not None:
                out.append(z3.Implies(s, self.sel[req]))
        out += [z3.AtMost(*group, 1) for group in slots.values() if len(group) > 1]
        if self.sel:
            out.append(z3.PbLe([(s, 1) for s in self.sel.values()], self.max_edits))
        return out

    def cost(self) -> z3.ArithRef:
        if not self.sel:
            return z3.IntVal(0)
        return z3.Sum([z3.If(s, e.cost, 0) for e, s in self.sel.items()])

    def minimum(self) -> tuple[Edit, ...] | None:
        opt = z3.Optimize()
        opt.add(*self.structure(), *(c for _, c in self.clauses))
        # MaxSAT: each selected edit costs its cost; among equal-cost repairs prefer budgets
        # to cutting a retry off (a second, lexicographically later objective)
        for e, s in self.sel.items():
            opt.add_soft(z3.Not(s), e.cost, id="cost")
        for e, s in self.sel.items():
            if _TIE_BREAK[e.kind]:
                opt.add_soft(z3.Not(s), _TIE_BREAK[e.kind], id="tie")
        if opt.check() != z3.sat:
            return None
        return self._chosen(opt.model())

    def _chosen(self, model: z3.ModelRef) -> tuple[Edit, ...]:
        return tuple(sorted((e for e, s in self.sel.items() if z3.is_true(model.eval(s))),
                            key=Edit.sort_key))

    def solver(self, extra: Sequence[z3.BoolRef] = ()) -> z3.Solver:
        s = z3.Solver()
        s.add(*self.structure(), *(c for _, c in self.clauses), *extra)
        return s

    def block(self, edits: tuple[Edit, ...]) -> z3.BoolRef:
        chosen = set(edits)
        return z3.Not(z3.And(*[s if e in chosen else z3.Not(s) for e, s in self.sel.items()]))

    def unsat_alone(self) -> tuple[str, ...]:
        """The smallest group (one, then two obligations) whose clauses alone admit no edit
        set; empty when only all of them together do."""
        names = sorted({o for o, _ in self.clauses})
        groups = [(n,) for n in names] + [(x, y) for i, x in enumerate(names)
                                          for y in names[i + 1:]]
        for group in groups:
            s = z3.Solver()
            s.add(*self.structure(), *(c for o, c in self.clauses if o in group))
            if s.check() == z3.unsat:
                return group
        return ()


def cegar(mission: Mission, space: EditSpace, checker: Checker, *, max_edits: int,
          all_alternatives: bool = False, max_alternatives: int = 20) -> SearchResult:
    """Find a minimum-cost edit set after which ``checker`` proves every obligation."""
    t0 = time.perf_counter()
    enc = _Encoding(space, max_edits)
    conflicts: list[Conflict] = []
    checks = 0
    incomplete = False

    def run(candidate: tuple[Edit, ...]) -> CheckReport:
        nonlocal checks, incomplete
        checks += 1
        report = checker(apply_edits(mission, candidate, space.budget))
        if any(v.status is VerdictStatus.UNKNOWN for v in report.verdicts):
            incomplete = True
        if not report.all_proved:
            new = _conflicts(report, space, candidate, first=not candidate and checks == 1)
            conflicts.extend(new)
            for c in new:
                enc.add(c)
        return report

    def cheapest() -> tuple[Edit, ...] | None:
        """The optimum, after cutting off candidates whose table graph loses GOAL."""
        while True:
            found = enc.minimum()
            if found is None:
                return None
            cut = goal_cut(mission, space, found)
            if cut is None:
                return found
            conflicts.append(cut)
            enc.add(cut)

    original = run(())
    last = original
    candidate: tuple[Edit, ...] | None = ()
    if not original.all_proved:
        while True:
            candidate = cheapest()
            if candidate is None:
                break
            last = run(candidate)
            if last.all_proved:
                break
    if candidate is None:
        return SearchResult(None, None, (), tuple(conflicts), checks,
                            time.perf_counter() - t0, original, last, incomplete,
                            unsat_obligations=enc.unsat_alone())
    cost = sum(e.cost for e in candidate)
    unsat_below = _prove_minimal(enc, cost, len(conflicts))
    alternatives: list[tuple[Edit, ...]] = []
    if all_alternatives and candidate:
        found = [candidate]
        while len(alternatives) < max_alternatives:
            s = enc.solver([enc.cost() <= cost, *(enc.block(f) for f in found)])
            if s.check() != z3.sat:
                break
            other = enc._chosen(s.model())
            if run(other).all_proved:
                alternatives.append(other)
                found.append(other)
    return SearchResult(candidate, cost, tuple(alternatives), tuple(conflicts), checks,
                        time.perf_counter() - t0, original, last, incomplete, unsat_below)


def _prove_minimal(enc: _Encoding, cost: int, n_conflicts: int) -> str:
    if cost == 0:
        return "nothing to repair: every obligation already PROVED"
    answer = enc.solver([enc.cost() < cost]).check()
    if answer != z3.unsat:  # pragma: no cover - Optimize returned the optimum
        raise AssertionError(f"z3 found a cheaper edit set after Optimize: {answer}")
    return (f"z3: no edit set of total cost < {cost} rules out all {n_conflicts} "
            f"counterexamples met (unsat)")
