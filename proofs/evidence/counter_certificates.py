"""Certificates for proofs found on a budget-refined value graph (:mod:`proofs.engines.refinement`).

The invariant of row r is the set of (values, tracked counters) pairs the refined graph
reaches there, as a union of cubes over the variables and the *tracked* budget counters of
r's own SCC (``spent_b``, each in ``0..retries_b``); untracked counters are not mentioned (they
are abstracted, so their guards are left out of the conditions, which only makes them
stronger). Verification conditions, each negated in a QF_LIA script that must be ``unsat``:

* ``init``: the initial values, with the start SCC's tracked counters at 0, satisfy
  ``Inv_start``;
* for every edge ``s -k-> d`` of the row graph: ``Inv_s(v, c) and T_e(v, v') and
  guard_e(c) and update_e(c, c') => Inv_d(v', c')``, where a retry of a tracked row needs
  ``spent_s < retries`` and adds one, its exhausted edge needs ``spent_s >= retries``, and an
  edge into another SCC sets that SCC's tracked counters to 0;
* per obligation, ``Inv_r(v, c) => not bad_r(v)``.

Printed as text with :class:`proofs.model.smt_text.SmtText` (the encoding every value certificate
uses), so large tables cost string work, not solver-API calls.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from proofs.evidence.value_certificates import chunked, merge_cubes
from proofs.model.smt_text import SmtText, conj, disj, in_ranges, neg
from proofs.model.structure import EdgeKind, RowGraph, contract_signature
from proofs.model.valuesets import ValueGraph
from proofs.verdict import Certificate
from spec.expr import Value
from spec.model import Mission, Outcome, Row

__all__ = ["CounterCertificates"]


def _spent(b: int, nxt: bool = False) -> str:
    return f"|spent{b}'|" if nxt else f"spent{b}"


class CounterCertificates:
    """The scripts for one refined graph (inductiveness shared by every obligation)."""

    def __init__(self, mission: Mission, graph: RowGraph, vg: ValueGraph) -> None:
        self.mission, self.graph, self.vg = mission, graph, vg
        self.text = SmtText(mission)
        self.tracked = vg.tracked
        self.domains: list[Sequence[Value]] = [v.domain() for v in mission.variables]
        self._inv: dict[tuple[int, bool, bool], str] = {}
        self._effects: dict[tuple[int, Outcome], str] = {}
        self._by_points: dict[tuple[object, ...], str] = {}
        self._by_contract: dict[tuple[str, ...], str] = {}

    def counters(self, row: int) -> tuple[int, ...]:
        """The tracked budgets of ``row``'s SCC (the ones its invariant mentions)."""
        scc = self.graph.scc_of[row]
        return tuple(b for b in self.tracked if self.graph.scc_of[b] == scc)

    def claims(self) -> tuple[tuple[int, str], ...]:
        """``Inv_row`` of every row in the vocabulary of ``Certificate.invariant`` (budgets as
        ``|spent@<row>|``; untracked ones not mentioned, hence unconstrained; unreached rows:
        false), for a stand-alone certificate."""
        return tuple((r.id, self.inv(r.id, claim=True)) for r in self.mission.rows)

    def inv(self, row: int, nxt: bool = False, claim: bool = False) -> str:
        key = (row, nxt, claim)
        got = self._inv.get(key)
        if got is not None:
            return got
        counters = self.counters(row)
        points = tuple(dict.fromkeys(
            self.vg.nodes[i][1] + tuple(self.vg.known_spent(i)[b] for b in counters)
            for i in self.vg.by_row.get(row, ())))
        shared = (points, counters, nxt, claim)  # rows alike share one text
        got = self._by_points.get(shared)
        if got is None:
            got = self._by_points[shared] = self._formula(points, counters, nxt, claim)
        self._inv[key] = got
        return got

    def _formula(self, points: Sequence[tuple[Value, ...]], counters: Sequence[int],
                 nxt: bool, claim: bool) -> str:
        n = len(self.domains)
        domains = self.domains + [list(range((self.mission.row(b).retries or 0) + 1))
                                  for b in counters]
        t = self.text
        disjuncts = []
        for cube in merge_cubes(points, domains):
            parts = []
            for i, allowed in enumerate(cube):
                if i < n:
                    if allowed is None:
                        parts.append(t.bound(i, nxt))
                    else:
                        parts.append(t.member(i, allowed, nxt))
                else:
                    name = f"|spent@{counters[i - n]}|" if claim \
                        else _spent(counters[i - n], nxt)
                    top = self.mission.row(counters[i - n]).retries or 0
                    if allowed is None:
                        parts.append(f"(and (>= {name} 0) (<= {name} {top}))")
                    else:
                        parts.append(in_ranges(name, (int(x) for x in allowed)))
            disjuncts.append(conj(parts))
        return disj(disjuncts)

    def _effect(self, row: int, outcome: Outcome) -> str:
        key = (row, outcome)
        got = self._effects.get(key)
        if got is None:
            r = self.mission.row(row)
            shape = contract_signature(r, outcome)
            got = self._by_contract.get(shape)
            if got is None:
                got = self._by_contract[shape] = self.text.effect(r, outcome)
            self._effects[key] = got
        return got

    def _script(self, title: str, formulas: Sequence[str]) -> str:
        decls = "".join(f"(declare-fun {_spent(b, nxt)} () Int)\n" for b in self.tracked
                        for nxt in (False, True))
        safe = title.replace("\n", " ")
        return (f"; {safe}\n(set-logic QF_LIA)\n{self.text.declarations()}{decls}"
                f"(assert {disj(list(formulas))})\n(check-sat)\n")

    def _scripts(self, title: str, items: Sequence[tuple[int, str]]) -> tuple[str, ...]:
        return tuple(self._script(t, fs) for t, fs in chunked(title, items))

    def inductive(self) -> tuple[str, ...]:
        t = self.text
        start = self.mission.start.id
        init = conj([t.equals(i, v.init) for i, v in enumerate(self.mission.variables)]
                    + [f"(= {_spent(b)} 0)" for b in self.counters(start)])
        items = [(start, conj([init, neg(self.inv(start))]))]
        seen: set[tuple[str, ...]] = set()
        for e in self.graph.edges:
            if e.dst is None or not self.vg.by_row.get(e.src):
                continue
            src = self.mission.row(e.src)
            if e.kind is EdgeKind.RETRY and src.retries == 0:
                continue
            parts = [self.inv(e.src), self._effect(e.src, e.kind.outcome)]
            if e.src in self.tracked and e.kind in (EdgeKind.RETRY, EdgeKind.EXHAUSTED):
                op = "<" if e.kind is EdgeKind.RETRY else ">="
                parts.append(f"({op} {_spent(e.src)} {src.retries})")
            same = self.graph.same_scc(e.src, e.dst)
            for b in self.counters(e.dst):
                if not same:
                    parts.append(f"(= {_spent(b, True)} 0)")
                elif b == e.src and e.kind is EdgeKind.RETRY:
                    parts.append(f"(= {_spent(b, True)} (+ {_spent(b)} 1))")
                else:
                    parts.append(f"(= {_spent(b, True)} {_spent(b)})")
            parts.append(neg(self.inv(e.dst, nxt=True)))
            key = tuple(parts)
            if key not in seen:  # the same condition as an earlier edge's
                seen.add(key)
                items.append((e.src, conj(parts)))
        return self._scripts("refined invariant is inductive", items)

    def certificate(self, bad_text: Callable[[Row], str], rows: Sequence[Row],
                    title: str, extra: Sequence[str] = ()) -> Certificate:
        bad = [(r.id, conj([self.inv(r.id), bad_text(r)])) for r in rows
               if self.vg.by_row.get(r.id)]
        scripts = self.inductive() + self._scripts(f"{title}: Inv => property", bad)
        scripts += tuple(extra)
        return Certificate("inductive-invariant", scripts, (
            f"{title}: one invariant per row over the values and the budget counters of rows "
            f"{list(self.tracked)} (tracked exactly inside their SCCs, reset on entry; other "
            "budgets abstracted away); each script is init => Inv, Inv and step => Inv', or "
            "Inv => property, negated",), invariant=self.claims())
