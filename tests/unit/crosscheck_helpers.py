"""Shared pieces of the cross-check tests: shipped missions, verdict lookup, random rates."""

from __future__ import annotations

from pathlib import Path

from hypothesis import strategies as st

from proofs import CheckReport, VerdictStatus
from proofs.analysis.rates import Rates
from spec.bundled import bundled_missions
from spec.loader import load_mission
from spec.model import Mission, OutcomeRates

__all__ = ["PRIMITIVES", "proved", "rates_for", "shipped"]

PRIMITIVES = ("START", "MOVE_TO", "SEARCH", "APPROACH", "PICK_OUT", "RELEASE", "CHANGE")


def shipped() -> list[Mission]:
    return [load_mission(Path(p)) for _, p in sorted(bundled_missions().items())]


def proved(report: CheckReport, obligation: str) -> bool:
    (v,) = [v for v in report.verdicts if v.obligation == obligation]
    assert v.status is not VerdictStatus.UNKNOWN, (obligation, v.message)
    return v.status is VerdictStatus.PROVED


_P = st.sampled_from((0.0, 0.05, 0.1, 0.25, 0.3, 0.5, 0.7, 0.9, 1.0))


@st.composite
def outcome_rates(draw: st.DrawFn) -> OutcomeRates:
    ok = draw(_P)
    fail = draw(st.sampled_from([p for p in (0.0, 0.05, 0.1, 0.25, 0.3, 0.5, 0.7, 0.9, 1.0)
                                 if p <= 1.0 - ok + 1e-12]))
    return OutcomeRates(ok, fail, max(0.0, 1.0 - ok - fail))


@st.composite
def rates_for(draw: st.DrawFn, mission: Mission) -> Rates:
    """Rates for every primitive of ``mission`` (zeros included) and a duration for each."""
    names = sorted({r.primitive for r in mission.rows if not r.terminal})
    prims = tuple((n, draw(outcome_rates())) for n in names)
    durations = tuple((n, float(draw(st.integers(0, 40)))) for n in names)
    return Rates(default=None, primitives=prims, durations=durations)
