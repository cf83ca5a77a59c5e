"""Certificates from value sets: per-row invariants as unions of cubes, and ranking functions.

The invariant of row r is the set of values the counter-free value graph reaches there,
written as a disjunction of *cubes* (a set of allowed values per variable; the greedy merge
below keeps the formulas small). The verification conditions, each negated in a QF_LIA script
that a fresh solver must find ``unsat``:

* ``init``: the initial values satisfy ``Inv_start``;
* for every edge ``e = s -k-> d`` of the row graph: ``Inv_s(v) and T_e(v, v') => Inv_d(v')``
  (budgeted Fail edges without their counter guards: the counter-free abstraction; a retry
  edge of a row with ``retries: 0`` is never taken and has no condition);
* per obligation, ``Inv_r(v) => not bad_r(v)``;
* for termination, per suffix SCC whose value subgraph is acyclic, a rank per (row, values):
  ``Inv_s(v) and T_e(v, v') and Inv_d(v') => rank_d(v') < rank_s(v)`` for its edges.

Rows whose invariant is ``false`` (never reached) make their conditions vacuous; they are
left out, which the notes say.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from proofs.model.smt_text import SmtText, conj, disj, neg
from proofs.model.structure import Edge, EdgeKind, RowGraph, contract_signature
from spec.expr import Value
from spec.model import Mission, Outcome

__all__ = ["ValueCertificates", "chunked", "merge_cubes"]

Cube = tuple[frozenset[Value] | None, ...]  # None: any value of the variable's domain

#: Distinct verification conditions per script.
CONDITIONS_PER_SCRIPT = 64


def chunked(title: str, items: Sequence[tuple[int, str]]
            ) -> list[tuple[str, list[str]]]:
    """``items`` (row, negated condition) as (title, conditions) per script: each distinct
    condition text once (a table of repeated blocks repeats the same conditions row after
    row: the same text is the same formula, unsat once is unsat everywhere), ``false`` left
    out, in order, :data:`CONDITIONS_PER_SCRIPT` to a script, titled with its rows."""
    seen: set[str] = set()
    out: list[tuple[str, list[str]]] = []
    rows: list[int] = []
    formulas: list[str] = []
    for row, f in items:
        if f == "false" or f in seen:
            continue
        seen.add(f)
        rows.append(row)
        formulas.append(f)
        if len(formulas) == CONDITIONS_PER_SCRIPT:
            out.append((f"{title}: rows {min(rows)}..{max(rows)}", formulas))
            rows, formulas = [], []
    if formulas:
        out.append((f"{title}: rows {min(rows)}..{max(rows)}", formulas))
    return out


def merge_cubes(points: Sequence[tuple[Value, ...]], domains: Sequence[Sequence[Value]]
                ) -> list[Cube]:
    """A union of cubes with exactly ``points`` as its members (greedy, one pass per var)."""
    cubes: list[Cube] = [tuple(frozenset((x,)) for x in p) for p in points]
    for _ in range(2):
        for i, dom in enumerate(domains):
            groups: dict[Cube, set[Value]] = {}
            order: list[Cube] = []
            rest: list[Cube] = []
            for c in cubes:
                part = c[i]
                if part is None:
                    rest.append(c)
                    continue
                key = c[:i] + c[i + 1:]
                if key not in groups:
                    groups[key] = set()
                    order.append(key)
                groups[key] |= part
            merged: list[Cube] = []
            for key in order:
                vals = groups[key]
                full = None if len(vals) == len(dom) else frozenset(vals)
                merged.append(key[:i] + (full,) + key[i:])
            cubes = list(dict.fromkeys(merged + rest))
    return cubes


class ValueCertificates:
    """Builds the scripts for one mission's value sets (inductiveness shared by all)."""

    def __init__(self, mission: Mission, graph: RowGraph,
                 sets: Mapping[int, Sequence[tuple[Value, ...]]]) -> None:
        self.mission, self.graph, self.sets = mission, graph, sets
        self.text = SmtText(mission)
        self.domains = [v.domain() for v in mission.variables]
        self._inv: dict[tuple[int, bool], str] = {}
        self._effects: dict[tuple[int, Outcome], str] = {}
        self._inductive: tuple[str, ...] | None = None
        # Rows alike share one text object (a table of repeated blocks has few distinct
        # value sets and contracts): building and comparing conditions then costs per
        # distinct text, not per row.
        self._by_points: dict[tuple[tuple[Value, ...], ...], tuple[str, str]] = {}
        self._by_contract: dict[tuple[str, ...], str] = {}
        self._ranks: dict[int, str] = {}
        self._rank_text: dict[tuple[int, bool], str] = {}

    def inv(self, row: int, nxt: bool = False) -> str:
        """``Inv_row`` over the current (or next) state."""
        key = (row, nxt)
        got = self._inv.get(key)
        if got is None:
            points = tuple(self.sets.get(row, ()))
            pair = self._by_points.get(points)
            if pair is None:
                cubes = merge_cubes(points, self.domains)
                pair = (self._formula(cubes, False), self._formula(cubes, True))
                self._by_points[points] = pair
            got = pair[nxt]
            self._inv[key] = got
        return got

    def _formula(self, cubes: Sequence[Cube], nxt: bool) -> str:
        t = self.text
        disjuncts = []
        for cube in cubes:
            parts = []
            for i, allowed in enumerate(cube):
                if allowed is None:
                    parts.append(t.bound(i, nxt))
                else:
                    parts.append(t.member(i, allowed, nxt))
            disjuncts.append(conj(parts))
        return disj(disjuncts)

    def claims(self) -> tuple[tuple[int, str], ...]:
        """``Inv_row`` of every row, for a stand-alone certificate (unreached rows: false)."""
        return tuple((r.id, self.inv(r.id)) for r in self.mission.rows)

    def ranking_claims(self) -> tuple[tuple[int, str], ...]:
        """The ranks :meth:`ranking` was given, per row, as Int terms over the variables."""
        return tuple(sorted(self._ranks.items()))

    def effect(self, row: int, outcome: Outcome) -> str:
        key = (row, outcome)
        got = self._effects.get(key)
        if got is None:
            r = self.mission.row(row)
            shape = contract_signature(r, outcome)  # what the effect depends on
            got = self._by_contract.get(shape)
            if got is None:
                got = self._by_contract[shape] = self.text.effect(r, outcome)
            self._effects[key] = got
        return got

    def _edges(self) -> list[Edge]:
        out = []
        for e in self.graph.edges:
            if e.dst is None or not self.sets.get(e.src):
                continue
            if e.kind is EdgeKind.RETRY and self.mission.row(e.src).retries == 0:
                continue
            out.append(e)
        return out

    def _scripts(self, title: str, items: Sequence[tuple[int, str]]) -> tuple[str, ...]:
        return tuple(self.text.script(t, fs) for t, fs in chunked(title, items))

    def inductive(self) -> tuple[str, ...]:
        """init => Inv_start, and Inv_s and T_e => Inv_d' for every edge (negated)."""
        if self._inductive is None:
            t = self.text
            start = self.mission.start.id
            init = conj([t.equals(i, v.init) for i, v in enumerate(self.mission.variables)])
            items = [(start, conj([init, neg(self.inv(start))]))]
            seen: set[tuple[str, ...]] = set()
            for e in self._edges():
                assert e.dst is not None
                parts = (self.inv(e.src), self.effect(e.src, e.kind.outcome),
                         self.inv(e.dst, nxt=True))
                if parts not in seen:  # the same condition as an earlier edge's
                    seen.add(parts)
                    items.append((e.src, conj([parts[0], parts[1], neg(parts[2])])))
            self._inductive = self._scripts("value invariant is inductive", items)
        return self._inductive

    def bad(self, title: str, bad: Mapping[int, str]) -> tuple[str, ...]:
        """Inv_r => not bad_r for each row of ``bad`` (negated)."""
        return self._scripts(title, [(r, conj([self.inv(r), f])) for r, f in bad.items()
                                     if self.sets.get(r)])

    def ranking(self, title: str, edges: Sequence[Edge], rank: Mapping[int, Mapping[
            tuple[Value, ...], int]]) -> tuple[str, ...]:
        """The rank decreases along every edge of ``edges`` between reachable values."""
        items = []
        for row, ranks in rank.items():
            if ranks:
                self._ranks[row] = self._rank_of(row, ranks, False)
        seen: set[tuple[str, ...]] = set()
        for e in edges:
            assert e.dst is not None
            if not self.sets.get(e.src) or not self.sets.get(e.dst):
                continue
            parts = (self.inv(e.src), self.effect(e.src, e.kind.outcome),
                     self.inv(e.dst, nxt=True), self._rank_of(e.dst, rank[e.dst], True),
                     self._rank_of(e.src, rank[e.src], False))
            if parts in seen:
                continue
            seen.add(parts)
            down = f"(< {parts[3]} {parts[4]})"
            items.append((e.src, conj([parts[0], parts[1], parts[2], neg(down)])))
        return self._scripts(title, items)

    def _rank_of(self, row: int, ranks: Mapping[tuple[Value, ...], int], nxt: bool) -> str:
        key = (row, nxt)
        got = self._rank_text.get(key)
        if got is None:
            got = self._rank_text[key] = self._rank(ranks, nxt)
        return got

    def _rank(self, ranks: Mapping[tuple[Value, ...], int], nxt: bool) -> str:
        items = sorted(ranks.items(), key=lambda kv: kv[1])
        term = str(items[-1][1])
        for values, k in reversed(items[:-1]):
            cond = conj([self.text.equals(i, x, nxt) for i, x in enumerate(values)])
            term = f"(ite {cond} {k} {term})"
        return term
