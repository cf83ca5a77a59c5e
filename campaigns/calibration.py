"""Outcome rates a campaign measured, and what the table predicts from them.

A simulated campaign records, for every primitive run, its row, primitive, outcome and
simulated duration. :func:`estimate_rates` counts them into :class:`ObservedRates`, which
turns into

* a :class:`proofs.analysis.rates.Rates` (:meth:`ObservedRates.to_rates`): per row and per primitive
  the observed outcome frequencies, per row and per primitive the mean simulated duration, so
  that :func:`proofs.analysis.markov.analyze` computes P(GOAL), P(GIVEUP), the expected number of runs
  and the expected time from what the simulator actually did;
* a rates file (:meth:`ObservedRates.rates_yaml`, written by ``aprim campaign --backend sim
  --rates-out FILE``) that ``aprim analyze MISSION --rates FILE`` reads back;
* the campaign's calibration line (:func:`predicted_goal_rate`): the GOAL probability of that
  analysis, next to the observed GOAL rate.

Rows a campaign never ran take their primitive's observed rates, then the mission's own, then
"always ok" (the ``default`` of the rates): an action row nobody saw fail is assumed not to.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from proofs.analysis.markov import analyze
from proofs.analysis.rates import Rates
from spec.model import Mission, OutcomeRates

__all__ = ["ObservedRates", "estimate_rates", "predicted_goal_rate"]

_ALWAYS_OK = OutcomeRates(1.0, 0.0, 0.0)


def _frequencies(counts: Mapping[str, int]) -> OutcomeRates:
    n = sum(counts.values())
    ok, fail = counts.get("ok", 0) / n, counts.get("fail", 0) / n
    return OutcomeRates(ok, fail, max(0.0, 1.0 - ok - fail))


@dataclass(frozen=True, slots=True)
class ObservedRates:
    """Observed outcome counts and simulated seconds, per row and per primitive name."""

    by_row: Mapping[int, Mapping[str, int]]
    by_primitive: Mapping[str, Mapping[str, int]]
    seconds_by_row: Mapping[int, float]
    seconds_by_primitive: Mapping[str, float]

    def table(self) -> list[tuple[str, int, float, float, float]]:
        """(primitive, runs, ok, fail, giveup) per primitive name, sorted by name."""
        out = []
        for name in sorted(self.by_primitive):
            c = self.by_primitive[name]
            r = _frequencies(c)
            out.append((name, sum(c.values()), r.ok, r.fail, r.giveup))
        return out

    def to_rates(self) -> Rates:
        """The observed frequencies and mean durations as rates (see the module docstring)."""
        rows = tuple((rid, _frequencies(c)) for rid, c in sorted(self.by_row.items()) if c)
        prims = tuple((p, _frequencies(c)) for p, c in sorted(self.by_primitive.items()) if c)
        seconds_row, seconds_prim = self.seconds_by_row, self.seconds_by_primitive
        row_durations = tuple((rid, seconds_row[rid] / sum(c.values()))
                              for rid, c in sorted(self.by_row.items())
                              if c and rid in seconds_row)
        durations = tuple((p, seconds_prim[p] / sum(c.values()))
                          for p, c in sorted(self.by_primitive.items())
                          if c and p in seconds_prim)
        return Rates(default=_ALWAYS_OK, primitives=prims, rows=rows, durations=durations,
                     row_durations=row_durations)

    def rates_yaml(self, mission: str, source: str) -> str:
        """A rates file (:mod:`proofs.analysis.rates`) of :meth:`to_rates`, with the counts as comments."""
        rates = self.to_rates()

        def line(key: str, r: OutcomeRates, counts: Mapping[str, int]) -> str:
            n = sum(counts.values())
            seen = ", ".join(f"{o} {counts.get(o, 0)}" for o in ("ok", "fail", "giveup"))
            return (f"  {key}: {{ok: {_num(r.ok)}, fail: {_num(r.fail)}, "
                    f"giveup: {_num(r.giveup)}}}  # {n} runs: {seen}")

        out = [f"# outcome rates of mission {mission} as a campaign measured them",
               f"# {source}",
               "# rows the campaign never ran: their primitive's rates, the mission's, then",
               "# 'default' (always ok).",
               "kind: rates",
               "default: {ok: 1.0, fail: 0.0, giveup: 0.0}"]
        if rates.primitives:
            out.append("primitives:")
            out += [line(p, r, self.by_primitive[p]) for p, r in rates.primitives]
        if rates.rows:
            out.append("rows:")
            out += [line(str(rid), r, self.by_row[rid]) for rid, r in rates.rows]
        if rates.durations:
            out.append("durations:   # mean simulated seconds per run")
            out += [f"  {p}: {_num(d)}" for p, d in rates.durations]
        if rates.row_durations:
            out.append("row_durations:")
            out += [f"  {rid}: {_num(d)}" for rid, d in rates.row_durations]
        return "\n".join(out) + "\n"


def _num(x: float) -> str:
    """A rate or duration as a person writes it: 0 for a rounding residue (``1 - 0.9 - 0.1``
    is 5.55e-17), else at most 15 significant digits."""
    if abs(x) < 1e-12:
        return "0.0"
    text = f"{x:.15g}"
    return text if any(c in text for c in ".en") else text + ".0"


def estimate_rates(outcomes: Iterable[tuple[int, str, str, float]]) -> ObservedRates:
    """Rates from (row, primitive, outcome, simulated seconds) of every primitive run."""
    by_row: dict[int, Counter[str]] = {}
    by_prim: dict[str, Counter[str]] = {}
    sec_row: dict[int, float] = {}
    sec_prim: dict[str, float] = {}
    for row, prim, outcome, seconds in outcomes:
        by_row.setdefault(row, Counter())[outcome] += 1
        by_prim.setdefault(prim, Counter())[outcome] += 1
        sec_row[row] = sec_row.get(row, 0.0) + seconds
        sec_prim[prim] = sec_prim.get(prim, 0.0) + seconds
    return ObservedRates({r: dict(c) for r, c in by_row.items()},
                         {p: dict(c) for p, c in by_prim.items()}, sec_row, sec_prim)


def predicted_goal_rate(mission: Mission, rates: ObservedRates) -> float:
    """P(the run ends in a GOAL row) under ``rates``: :func:`proofs.analysis.markov.analyze` of
    :meth:`ObservedRates.to_rates`.

    Raises:
        proofs.analysis.markov.StateSpaceTooLarge: the model has too many reachable states.
    """
    return analyze(mission, rates.to_rates()).p_goal
