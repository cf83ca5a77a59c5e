"""Budget refinement on hard tables (issue #20): the budgets that block every graph path tried
are made exact in their SCC, instead of one exact whole-table Spacer query.

Planted bug and control: ``budget-refuted`` (3 counted Fails, invariant ``n <= 2`` violated)
and ``budget-proved`` (2 counted Fails, it holds) differ in one budget; only exact counters
tell them apart. Both must be decided with no exact z3 fallback at all, the refutation by a
replayed trace, the proof by a certificate over the tracked counters that a fresh z3 accepts.
The slow tier compares z3 and the explicit engine on many small hard tables, and checks that
``timeout`` bounds the whole check on a 1,000-row table, also on the old exact-query path.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import proofs.engines.refinement as refinement
from proofs import VerdictStatus, check, recheck
from proofs.engines.safety import SafetyChecker
from proofs.evidence.traces import replay
from proofs.verdict import CheckReport, Verdict
from spec.loader import load_mission_text

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from hard_tables import CASES, hard_mission_text  # noqa: E402


def _verdict(report: CheckReport, name: str) -> Verdict:
    return next(v for v in report.verdicts if v.obligation == name)


def _no_fallback(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*_a: object, **_k: object) -> None:
        raise AssertionError("the exact whole-table z3 query was asked")
    monkeypatch.setattr(SafetyChecker, "check_exact", refuse)


def test_budget_refuted_is_a_replayed_trace_without_exact_queries(
        monkeypatch: pytest.MonkeyPatch) -> None:
    _no_fallback(monkeypatch)
    mission = load_mission_text(hard_mission_text(100, 7, "budget-refuted"), "h.yaml")
    report = check(mission)
    inv = _verdict(report, "invariant:few_fails")
    assert inv.status is VerdictStatus.REFUTED, inv.message
    (trace,) = inv.traces
    assert replay(mission, trace) is None
    assert dict(trace.steps[-1].values)["n"] == 3
    assert all(v.status is VerdictStatus.PROVED for v in report.verdicts
               if v.obligation != "invariant:few_fails"), \
        [(v.obligation, v.message) for v in report.verdicts]


def test_budget_proved_has_a_counter_certificate_without_exact_queries(
        monkeypatch: pytest.MonkeyPatch) -> None:
    _no_fallback(monkeypatch)
    mission = load_mission_text(hard_mission_text(100, 7, "budget-proved"), "h.yaml")
    report = check(mission)
    assert report.all_proved, [(v.obligation, v.message) for v in report.verdicts]
    cert = _verdict(report, "invariant:few_fails").certificate
    assert cert is not None and recheck(cert)
    assert any("tracked exactly" in n for n in cert.notes), cert.notes
    assert any("spent" in s for s in cert.smtlib)
    # handed out for stand-alone certificates too: per row, over values and tracked budgets
    assert any("|spent@" in term for _row, term in cert.invariant), cert.invariant[:3]
    # the counter is what the proof needs: without its guard the invariant is not inductive
    broken = [s.replace("(< spent", "(<= spent") for s in cert.smtlib]
    assert not recheck(type(cert)(cert.kind, tuple(broken), cert.notes))


@pytest.mark.slow
@pytest.mark.parametrize(("rows", "seeds", "max_retries"), [(15, range(6), 3),
                                                            (21, range(2), 1)])
def test_z3_agrees_with_explicit_on_hard_tables(rows: int, seeds: range,
                                                max_retries: int) -> None:
    """Every case type, many seeds: z3 is never UNKNOWN and never disagrees with a verdict
    the explicit engine decides (it runs out of time on some budget products: those are not
    compared, but it must decide most of them, or the test would say nothing)."""
    decided = compared = 0
    for seed in seeds:
        for case in CASES:
            mission = load_mission_text(hard_mission_text(rows, seed, case, max_retries),
                                        "h.yaml")
            z = check(mission)
            e = check(mission, engine="explicit", timeout=5)
            for zv, ev in zip(z.verdicts, e.verdicts, strict=True):
                assert zv.status is not VerdictStatus.UNKNOWN, (case, seed, zv.obligation, zv.message)
                for t in zv.traces:
                    assert replay(mission, t) is None, (case, seed, zv.obligation)
                compared += 1
                if ev.status is VerdictStatus.UNKNOWN:
                    continue
                decided += 1
                assert zv.status is ev.status, (case, seed, zv.obligation, zv.message,
                                                ev.message)
    assert decided >= 0.8 * compared, (decided, compared)


@pytest.mark.slow
def test_timeout_bounds_the_exact_fallback_on_a_hard_table(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """With refinement switched off, the 999-row budget table goes to the exact whole-table
    query that used to run 200+ s past a 5 s timeout: it must now end UNKNOWN (exit 3)."""
    mission = load_mission_text(hard_mission_text(1000, 7, "budget-refuted"), "h.yaml")
    monkeypatch.setattr(refinement, "MAX_ROUNDS", 0)
    report = check(mission, timeout=3)
    assert report.exit_code() == 3
    inv = _verdict(report, "invariant:few_fails")
    assert inv.status is VerdictStatus.UNKNOWN and "timeout" in inv.message, inv.message
