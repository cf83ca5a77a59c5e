"""Missions in the PRISM language, for PRISM and Storm: an MDP or a DTMC.

* **MDP** (adversarial outcomes, the checker's view): every (outcome, new-value vector) that is
  possible is a nondeterministic choice, exactly the transitions of ``docs/spec-format.md``.
  Labels ``goal``, ``giveup``, ``terminal``, ``stuck``. ``termination`` holds iff
  ``Pmin=? [F "terminal"]`` is 1 and ``Pmax=? [F "stuck"]`` is 0; ``reachable`` iff
  ``Pmax=? [F "goal"]`` > 0. States with no transition (a stuck row with nothing possible)
  get a self-loop, so they are runs that never terminate, as they should be.
  With ``absorbing_stuck=True`` a stuck state only loops (the run ends there): that is the
  model whose ``Rmax=? [F "done"]`` over reward ``runs`` is the longest run.
* **DTMC** (``rates`` given, :mod:`proofs.analysis.markov`'s model): at each state the world draws an
  outcome among the possible ones with probability proportional to the row's rates
  (decision rows without rates: uniformly), then one of the outcome's new-value vectors
  uniformly. Stuck states are absorbing. Rewards ``runs`` (1 per primitive run) and ``time``
  (the row's duration, when every action row has one).

Commands are split by which outcomes are possible (and, on budgeted rows, by the counter), so
every probability is a constant written as the exact quotient of the rates, except the
``1/k`` of a vector choice, written as an expression over the current state.
"""

from __future__ import annotations

import itertools

from proofs.analysis.rates import Rates
from proofs.export.guarded_commands import (
    FALSE,
    TRUE,
    GuardedMission,
    Move,
    conj,
    counter_name,
    disj,
    negate,
)
from proofs.export.text import PRISM, render, value_text
from spec.expr import BoolType, EnumType, Expr, IntType
from spec.model import Mission, Outcome, Row, RowKind

__all__ = ["PROPERTIES_DTMC", "PROPERTIES_MDP", "to_prism"]

#: Properties the cross-checks ask Storm, by name.
PROPERTIES_MDP = {
    "pmax_goal": 'Pmax=? [F "goal"]',
    "pmin_goal": 'Pmin=? [F "goal"]',
    "pmin_terminal": 'Pmin=? [F "terminal"]',
    "pmax_stuck": 'Pmax=? [F "stuck"]',
}
PROPERTIES_DTMC = {
    "p_goal": 'P=? [F "goal"]',
    "p_giveup": 'P=? [F "giveup"]',
    "p_stuck": 'P=? [F "stuck"]',
    "runs": 'R{"runs"}=? [F "done"]',
    "time": 'R{"time"}=? [F "done"]',
}


def _name(var: str) -> str:
    if var.startswith("budget:"):
        return f"c_{var.split(':', 1)[1]}"
    return f"v_{var}"


def _r(expr: Expr) -> str:
    return render(expr, PRISM, _name)


class _Writer:
    def __init__(self, mission: Mission, local_budgets: bool) -> None:
        self.m = mission
        self.g = GuardedMission(mission, local_budgets=local_budgets)
        self.lines: list[str] = []

    def at(self, row: Row) -> str:
        return f"row={row.id}"

    def declarations(self) -> None:
        top = max(r.id for r in self.m.rows)
        self.lines.append(f"  row : [0..{top}] init {self.m.start.id};")
        for v in self.m.variables:
            t = v.type
            if isinstance(t, BoolType):
                self.lines.append(f"  {_name(v.name)} : bool init "
                                  f"{value_text(v.init, PRISM)};")
            elif isinstance(t, EnumType):
                self.lines.append(f"  {_name(v.name)} : [0..{len(t.values) - 1}] init "
                                  f"{value_text(v.init, PRISM, t)};  // "
                                  + ", ".join(f"{i}={x}" for i, x in enumerate(t.values)))
            else:
                assert isinstance(t, IntType)
                self.lines.append(f"  {_name(v.name)} : [{t.lo}..{t.hi}] init {v.init};")
        for r in self.g.budgeted:
            self.lines.append(f"  {_name(counter_name(r.id))} : [0..{r.retries}] init 0;")

    def update(self, row: Row, move: Move, index: int) -> str:
        b = move.branches[index]
        parts = [f"(row'={move.target})"]
        for var, value in b.assign:
            t = self.m.var(var).type
            parts.append(f"({_name(var)}'="
                         f"{value_text(value, PRISM, t if isinstance(t, EnumType) else None)})")
        c = _name(counter_name(row.id))
        if move.increment and row.id not in move.resets:
            parts.append(f"({c}'={c}+1)")
        parts += [f"({_name(counter_name(rid))}'=0)" for rid in move.resets]
        return "&".join(parts)

    def mdp_row(self, row: Row, absorbing_stuck: bool) -> None:
        stuck = self.g.stuck(row)
        guards: list[Expr] = []
        for move in self.g.moves[row.id]:
            if move.target is None:
                continue
            for i, b in enumerate(move.branches):
                guard = conj([move.guard, b.guard, move.counter_guard(row.retries)])
                if guard == FALSE:
                    continue
                guards.append(guard)
                if absorbing_stuck:
                    guard = conj([guard, negate(stuck)])
                self.lines.append(f"  [] {self.at(row)} & {_r(guard)} -> "
                                  f"{self.update(row, move, i)};  // {move.kind}")
        idle = stuck if absorbing_stuck else negate(disj(guards))
        if idle != FALSE:
            self.lines.append(f"  [] {self.at(row)} & {_r(idle)} -> true;  // no way on")

    def dtmc_row(self, row: Row, rates: Rates) -> None:
        stuck = self.g.stuck(row)
        moves = self.g.moves[row.id]
        outcomes = [o for o in Outcome if any(m.outcome is o for m in moves)]
        weights = dict(zip(Outcome, rates.weights(row)))
        possible = {o: self.g.possible(row, o) for o in outcomes}
        counters = [m.counter_guard(row.retries) for m in moves
                    if m.kind in ("retry", "exhausted")] or [TRUE]
        for subset in itertools.product((True, False), repeat=len(outcomes)):
            live = [o for o, on in zip(outcomes, subset) if on]
            if not live:
                continue
            total = sum(weights[o] for o in live)
            for cguard in counters:
                guard = conj([negate(stuck), cguard] + [
                    possible[o] if on else negate(possible[o])
                    for o, on in zip(outcomes, subset)])
                if guard == FALSE:
                    continue
                updates = []
                for o in live:
                    if total > 0:
                        p = f"{_num(weights[o])}/{_num(total)}" if total != weights[o] else "1"
                    else:
                        p = f"1/{len(live)}"
                    for move in moves:
                        if move.outcome is not o or move.target is None:
                            continue
                        if move.counter is not None and move.counter_guard(row.retries) != cguard:
                            continue
                        count = "+".join(f"({_r(b.guard)}?1:0)" for b in move.branches)
                        for i, b in enumerate(move.branches):
                            share = "" if len(move.branches) == 1 else \
                                f"*({_r(b.guard)}?1:0)/max(1,{count})"
                            updates.append(f"{p}{share}:{self.update(row, move, i)}")
                if updates:
                    self.lines.append(f"  [] {self.at(row)} & {_r(guard)} -> "
                                      + " + ".join(updates) + ";")
        if stuck != FALSE:
            self.lines.append(f"  [] {self.at(row)} & {_r(stuck)} -> true;  // stuck")

    def formulas(self) -> list[str]:
        def rows_of(kind: RowKind) -> str:
            return "(" + " | ".join(f"row={r.id}" for r in self.m.rows if r.kind is kind) + ")"
        stuck = [f"({self.at(r)} & {_r(s)})" for r in self.m.rows
                 if (s := self.g.stuck(r)) != FALSE]
        return [
            f"formula is_goal = {rows_of(RowKind.GOAL)};",
            f"formula is_giveup = {rows_of(RowKind.GIVEUP)};",
            "formula is_terminal = is_goal | is_giveup;",
            f"formula is_stuck = {' | '.join(stuck) if stuck else 'false'};",
            "formula is_done = is_terminal | is_stuck;",
        ]

    def labels(self) -> None:
        self.lines += ['label "goal" = is_goal;', 'label "giveup" = is_giveup;',
                       'label "terminal" = is_terminal;', 'label "stuck" = is_stuck;',
                       'label "done" = is_done;', ""]

    def rewards(self, rates: Rates | None) -> None:
        self.lines += ['rewards "runs"', "  !is_done : 1;", "endrewards"]
        if rates is None:
            return
        self.lines.append('rewards "time"')
        start = len(self.lines)
        for r in self.m.rows:
            if r.terminal:
                continue
            d = rates.duration(r)
            if d is None and r.kind is not RowKind.ACTION:
                d = 0.0
            if d:
                self.lines.append(f"  row={r.id} & !is_stuck : {_num(d)};")
        if len(self.lines) == start:
            self.lines.append("  true : 0;")
        self.lines.append("endrewards")


def _num(x: float) -> str:
    """A float as a PRISM literal (no exponent notation)."""
    text = repr(float(x))
    if "e" in text or "E" in text:
        text = f"{x:.30f}".rstrip("0")
    return text


def to_prism(mission: Mission, rates: Rates | None = None, *, absorbing_stuck: bool = False,
             local_budgets: bool = False) -> str:
    """The PRISM-language model: a DTMC when ``rates`` is given, else the adversarial MDP.

    ``absorbing_stuck`` only matters for the MDP (the DTMC always stops at stuck states).

    Raises:
        SpecError: ``rates`` misses the rates of an action row.
        ValueError: a contract leaves too many new-value vectors to enumerate.
    """
    w = _Writer(mission, local_budgets)
    kind = "dtmc" if rates is not None else "mdp"
    w.lines += [f"// aprim: mission {mission.name} as a{' DTMC' if rates else 'n MDP'}",
                kind, ""] + w.formulas() + ["", "module mission"]
    w.declarations()
    for row in mission.rows:
        if row.terminal:
            w.lines.append(f"  [] {w.at(row)} -> true;  // {row.id} {row.label}")
        elif rates is None:
            w.lines.append(f"  // {row.id} {row.label}")
            w.mdp_row(row, absorbing_stuck)
        else:
            w.lines.append(f"  // {row.id} {row.label}")
            w.dtmc_row(row, rates)
    w.lines += ["endmodule", ""]
    w.labels()
    w.rewards(rates)
    return "\n".join(w.lines) + "\n"
