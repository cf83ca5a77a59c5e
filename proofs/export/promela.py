"""Missions as Promela models for SPIN, with LTL claims for termination and reachability.

Each row is a control location of one process; leaving it is one ``d_step`` per (outcome,
new-value vector) that sets the row variable and the new values, then jumps to the target row's
location. SPIN 6 accepts at most about 2,000 ``d_step`` sequences in a model ("d_step sequence
too long", its ``MAXDSTEP``); a larger model uses ``atomic`` sequences instead
(:data:`DSTEP_LIMIT`), except for self-loops, which pan rejects as atomic sequences
when their guard is true. With one process the two reach the same states of the mission: ``atomic``
only adds the intermediate states inside the sequence, which no claim can tell apart (the
claims read the row variable, which the sequence sets first). Budget counters are global ``byte``s. A stuck state (pre false, no outcome possible,
a possible outcome without a successor — :meth:`GuardedMission.stuck`) may also jump to the
location ``stuck``, which blocks forever; GOAL and GIVEUP rows end the process. Two claims per
mission:

* ``<name>_terminates``: ``<> terminal``. An acceptance cycle (``./pan -a``) is a run that is
  never terminal: it cycles forever, or it blocks at ``stuck`` (SPIN stutters a blocked run).
  No acceptance cycle = the mission's ``termination`` obligation holds.
* ``<name>_goal_never``: ``[] !goal``. A violation = some run reaches a GOAL row: the
  ``reachable`` obligation holds.

Several missions can share one model (:func:`promela_batch`), so that one ``spin -a`` and one C
compile serve many: the process first picks a mission (``which``) and then runs only it; each
claim is satisfied at once on the other missions' branches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from proofs.export.guarded_commands import FALSE, GuardedMission, Move, conj, counter_name
from proofs.export.promela_ltl import claim_name, ltl_claims
from proofs.export.text import PROMELA, render, value_text
from spec.expr import BoolType, EnumType, IntType
from spec.model import Mission, Row, RowKind

__all__ = ["DSTEP_LIMIT", "PromelaModel", "promela_batch", "to_promela"]

_OUT_CODE = {"ok": 1, "fail": 2, "giveup": 3}

#: the most ``d_step`` sequences a model gets; above it every transition is ``atomic``
DSTEP_LIMIT = 2000


@dataclass(frozen=True, slots=True)
class PromelaModel:
    """Promela text and, per mission (in order), its two claim names."""

    text: str
    terminates: tuple[str, ...]
    goal_never: tuple[str, ...]
    #: per mission: (obligation, claim name) of its temporal obligations (issue 14)
    properties: tuple[tuple[tuple[str, str], ...], ...] = ()


class _Writer:
    def __init__(self, mission: Mission, prefix: str, local_budgets: bool) -> None:
        self.m = mission
        self.p = prefix
        self.g = GuardedMission(mission, local_budgets=local_budgets)
        self.sequence = "d_step"   # or "atomic" (see DSTEP_LIMIT)
        self.temporal = bool(mission.properties) or mission.giveup_condition is not None or \
            any(r.giveup_condition is not None for r in mission.rows)
        self.out_var = f"{prefix}out"

    def name(self, var: str) -> str:
        if var.startswith("budget:"):
            return f"{self.p}c_{var.split(':', 1)[1]}"
        return f"{self.p}v_{var}"

    @property
    def row_var(self) -> str:
        return f"{self.p}row"

    def label(self, row_id: int) -> str:
        return f"{self.p}r{row_id}"

    def declarations(self) -> list[str]:
        out = [f"int {self.row_var} = {self.m.start.id};"]
        for v in self.m.variables:
            t = v.type
            if isinstance(t, BoolType):
                out.append(f"bool {self.name(v.name)} = {value_text(v.init, PROMELA)};")
            elif isinstance(t, EnumType):
                kind = "byte" if len(t.values) <= 256 else "short"
                out.append(f"{kind} {self.name(v.name)} = {value_text(v.init, PROMELA, t)};"
                           f"  /* {', '.join(f'{i}={x}' for i, x in enumerate(t.values))} */")
            else:
                assert isinstance(t, IntType)
                out.append(f"int {self.name(v.name)} = {v.init};  /* {t.lo}..{t.hi} */")
        if self.temporal:
            out.append(f"byte {self.out_var} = 0;  /* last outcome: 0 none, 1 ok, 2 fail, 3 giveup */")
        for r in self.g.budgeted:
            kind = "byte" if (r.retries or 0) < 255 else "int"
            out.append(f"{kind} {self.name(counter_name(r.id))} = 0;  /* row {r.id}: "
                       f"{r.retries} retries */")
        return out

    def terminal(self) -> str:
        rows = [r for r in self.m.rows if r.terminal]
        return "(" + " || ".join(f"{self.row_var} == {r.id}" for r in rows) + ")"

    def goal(self) -> str:
        rows = [r for r in self.m.rows if r.kind is RowKind.GOAL]
        return "(" + " || ".join(f"{self.row_var} == {r.id}" for r in rows) + ")"

    def option(self, row: Row, move: Move, branch_index: int) -> str | None:
        if move.target is None:
            return None
        b = move.branches[branch_index]
        guard = conj([move.guard, b.guard, move.counter_guard(row.retries)])
        if guard == FALSE:
            return None
        stmts = [f"{self.row_var} = {move.target}"]
        for var, value in b.assign:
            t = self.m.var(var).type
            stmts.append(f"{self.name(var)} = "
                         f"{value_text(value, PROMELA, t if isinstance(t, EnumType) else None)}")
        c = self.name(counter_name(row.id))
        if move.increment and row.id not in move.resets:
            stmts.append(f"{c} = {c} + 1")
        stmts += [f"{self.name(counter_name(rid))} = 0" for rid in move.resets]
        if self.temporal:
            stmts.append(f"{self.out_var} = {_OUT_CODE[move.outcome.value]}")
        g = render(guard, PROMELA, self.name)
        # a self-loop stays a d_step: pan rejects an atomic one whose guard is true ("has
        # unconditional self-loop")
        seq = "d_step" if move.target == row.id else self.sequence
        return (f"    :: {seq} {{ {g} -> {'; '.join(stmts)} }}; "
                f"goto {self.label(move.target)}"
                f"  /* {move.outcome.value}{'' if move.kind == move.outcome.value else ' ' + move.kind} */")

    def transitions(self) -> int:
        """How many transition sequences :meth:`body` writes."""
        return sum(1 for row in self.m.rows if not row.terminal for mv in self.g.moves[row.id]
                   for i in range(len(mv.branches)) if self.option(row, mv, i) is not None)

    def body(self) -> list[str]:
        lines: list[str] = []
        for row in self.m.rows:
            lines.append(f"{self.label(row.id)}:  /* {row.id} {row.label} */")
            if row.terminal:
                lines.append("  goto done;")
                continue
            opts = [o for mv in self.g.moves[row.id] for i in range(len(mv.branches))
                    if (o := self.option(row, mv, i)) is not None]
            stuck = self.g.stuck(row)
            if stuck != FALSE:
                opts.append(f"    :: {render(stuck, PROMELA, self.name)} -> goto stuck")
            if not opts:  # nothing can happen: stuck is then true, so this cannot occur
                opts.append("    :: goto stuck")
            lines += ["  if", *opts, "  fi;"]
        return lines


def promela_batch(missions: Sequence[Mission], *, local_budgets: bool = False,
                  dstep_limit: int = DSTEP_LIMIT) -> PromelaModel:
    """One Promela model holding every mission of ``missions`` (see the module docstring).

    Transitions are ``d_step`` sequences while there are at most ``dstep_limit`` of them in
    the model, ``atomic`` ones otherwise.

    Raises:
        ValueError: ``missions`` is empty, or a contract leaves too many vectors to enumerate.
    """
    if not missions:
        raise ValueError("promela_batch needs at least one mission")
    batch = len(missions) > 1
    writers = [_Writer(m, f"m{k}_", local_budgets) for k, m in enumerate(missions)]
    if sum(w.transitions() for w in writers) > dstep_limit:
        for w in writers:
            w.sequence = "atomic"
    lines = [f"/* aprim: {len(missions)} mission(s), generated from "
             f"{', '.join(m.name for m in missions)} */"]
    if batch:
        lines.append("byte which = 255;  /* the mission this run follows (255: not chosen) */")
    terminates: list[str] = []
    goal_never: list[str] = []
    properties: list[tuple[tuple[str, str], ...]] = []
    for k, w in enumerate(writers):
        lines += w.declarations()
        other = f"(which != 255 && which != {k}) || " if batch else ""
        t = f"m{k}_terminates"
        g = f"m{k}_goal_never"
        lines.append(f"ltl {t} {{ <> ({other}{w.terminal()}) }}")
        pick = f"which == {k} && " if batch else ""
        lines.append(f"ltl {g} {{ [] !({pick}{w.goal()}) }}")
        terminates.append(t)
        goal_never.append(g)
        claims = ltl_claims(w.m, w.p, w.name, w.row_var, w.out_var,
                            f"which != 255 && which != {k}" if batch else "")
        lines += [text for _, text in claims]
        properties.append(tuple((ob, claim_name(w.p, ob)) for ob, _ in claims))
    lines.append("active proctype mission() {")
    if batch:
        lines.append("  if")
        for k, w in enumerate(writers):
            lines.append(f"  :: which = {k}; goto {w.label(w.m.start.id)}")
        lines.append("  fi;")
    else:
        lines.append(f"  goto {writers[0].label(missions[0].start.id)};")
    for w in writers:
        lines += w.body()
    lines += ["stuck:", "  false;", "done:", "  skip", "}"]
    return PromelaModel("\n".join(lines) + "\n", tuple(terminates), tuple(goal_never),
                        tuple(properties))


def to_promela(mission: Mission, *, local_budgets: bool = False,
               dstep_limit: int = DSTEP_LIMIT) -> str:
    """The Promela model of one mission (claims ``m0_terminates`` and ``m0_goal_never``)."""
    return promela_batch([mission], local_budgets=local_budgets, dstep_limit=dstep_limit).text
