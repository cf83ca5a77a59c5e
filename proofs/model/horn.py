"""Constrained Horn clauses for the reachable states, one predicate per row, solved by Spacer.

``R_r(v, c)`` holds for the values ``v`` and budget counters ``c`` of reachable states at row
``r``. Counters: a budget of row b only matters while the run is inside b's SCC of the row
graph (a run that leaves an SCC never returns, and enters it with nothing spent), so ``R_r``
carries only the counters of budgeted rows in r's own SCC, reset to 0 on entry.

Two modes:

* **approx** (``exact=False``): no counters at all; a budgeted Fail may always take both its
  ``fail`` and its ``exhausted`` edge. A superset of the real transitions, so a safety property
  proved here holds (sound), and a bad state unreachable here is unreachable.
* **exact**: SCC-local counters; the first ``retries`` Fails take ``fail``, later ones
  ``exhausted``. Used to confirm or refute what the approximation could not prove.

Each clause is kept as a :class:`Clause` (body predicate, constraint, head) so that a solution
(an interpretation of every ``R_r``) becomes verification conditions for a certificate.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import z3

from proofs.model.encoding import Encoding
from proofs.model.structure import Edge, EdgeKind, RowGraph
from spec.model import Mission

__all__ = ["Atom", "BuildTimeout", "Clause", "HornSystem", "spacer"]


class BuildTimeout(Exception):
    """The deadline passed while a Horn system was being built (the query is UNKNOWN)."""


@dataclass(frozen=True)
class Atom:
    """A predicate applied to argument terms (``pred`` names a row or another relation)."""

    pred: z3.FuncDeclRef
    args: tuple[z3.ExprRef, ...]

    def term(self) -> z3.BoolRef:
        t = self.pred(*self.args)
        assert isinstance(t, z3.BoolRef)
        return t


@dataclass(frozen=True)
class Clause:
    """``body and constraint => head`` (no body: a fact; ``head`` None: a query clause)."""

    name: str
    body: Atom | None
    constraint: z3.BoolRef
    head: Atom | None


def spacer(ctx: z3.Context, timeout: float | None) -> z3.Fixedpoint:
    """A Spacer instance with the transformations off that would hide our predicates."""
    fp = z3.Fixedpoint(ctx=ctx)
    fp.set(engine="spacer")
    for key in ("xform.inline_linear", "xform.inline_eager", "xform.slice",
                "xform.compress_unbound", "xform.tail_simplifier_pve"):
        fp.set(key, False)
    fp.set("spacer.random_seed", 0)
    if timeout is not None:
        fp.set("timeout", max(1, int(timeout * 1000)))
    return fp


class HornSystem:
    """The reachability clauses of a mission (restricted to ``rows`` when given)."""

    def __init__(self, mission: Mission, enc: Encoding, graph: RowGraph, *, exact: bool,
                 rows: Iterable[int] | None = None, stop: float | None = None) -> None:
        """``stop``: a ``time.perf_counter`` value past which building raises
        :class:`BuildTimeout` (a 1,000-row exact system takes seconds of z3-API work)."""
        self.mission, self.enc, self.graph, self.exact = mission, enc, graph, exact
        self.rows = sorted(rows) if rows is not None else [r.id for r in mission.rows]
        keep = set(self.rows)
        ctx = enc.ctx
        self.counters: dict[int, tuple[int, ...]] = {}
        for r in self.rows:
            if exact:
                self.counters[r] = tuple(b for b in graph.scc_members(r)
                                         if mission.row(b).retries is not None)
            else:
                self.counters[r] = ()
        self.c = {b: z3.Int(f"spent{b}", ctx) for b in self._budgeted()}
        self.d = {b: z3.Int(f"spent{b}'", ctx) for b in self._budgeted()}
        sorts = enc.sorts()
        self.pred = {r: z3.Function(f"R{r}", *sorts, *([z3.IntSort(ctx)] * len(self.counters[r])),
                                    z3.BoolSort(ctx)) for r in self.rows}
        self.clauses: list[Clause] = []
        self._edge_formulas: dict[Edge, z3.BoolRef] = {}
        start = mission.start.id
        if start in keep:
            head = self.atom(start, enc.cur, self.c)
            zero = [self.c[b] == 0 for b in self.counters[start]]
            self.clauses.append(Clause("init", None, enc.conj([enc.initial(enc.cur)] + zero),
                                       head))
        for k, r in enumerate(self.rows):
            if stop is not None and k % 32 == 0 and time.perf_counter() > stop:
                raise BuildTimeout(f"timeout while building the Horn clauses ({k} rows)")
            for e in graph.out.get(r, ()):
                if e.dst is not None and e.dst in keep:
                    self.clauses.append(self.edge_clause(e))

    def _budgeted(self) -> list[int]:
        return sorted({b for cs in self.counters.values() for b in cs})

    def atom(self, row: int, vec: Sequence[z3.ExprRef], counters: dict[int, z3.ArithRef]
             ) -> Atom:
        return Atom(self.pred[row], tuple(vec) + tuple(counters[b] for b in self.counters[row]))

    def body(self, row: int) -> Atom:
        return self.atom(row, self.enc.cur, self.c)

    def counter_guard(self, e: Edge) -> list[z3.BoolRef]:
        if not self.exact or e.kind not in (EdgeKind.RETRY, EdgeKind.EXHAUSTED):
            return []
        retries = self.mission.row(e.src).retries
        assert retries is not None
        if e.kind is EdgeKind.RETRY:
            return [self.c[e.src] < retries]
        return [self.c[e.src] >= retries]

    def edge_formula(self, e: Edge) -> z3.BoolRef:
        """Values and counter guard of an edge (from ``cur``/``c`` to ``nxt``), no counters'."""
        got = self._edge_formulas.get(e)
        if got is None:
            enc = self.enc
            row = self.mission.row(e.src)
            got = enc.conj([enc.effect(row, e.kind.outcome, enc.cur, enc.nxt)]
                           + self.counter_guard(e))
            self._edge_formulas[e] = got
        return got

    def edge_clause(self, e: Edge) -> Clause:
        assert e.dst is not None
        enc = self.enc
        parts = [self.edge_formula(e)]
        same = self.graph.same_scc(e.src, e.dst)
        for b in self.counters[e.dst]:
            if not same:
                parts.append(self.d[b] == 0)
            elif e.kind is EdgeKind.RETRY and b == e.src and self.exact:
                parts.append(self.d[b] == self.c[b] + 1)
            else:
                parts.append(self.d[b] == self.c[b])
        return Clause(str(e), self.body(e.src), enc.conj(parts),
                      self.atom(e.dst, enc.nxt, self.d))

    def variables(self) -> list[z3.ExprRef]:
        return (list(self.enc.cur) + list(self.enc.nxt) + list(self.c.values())
                + list(self.d.values()))
