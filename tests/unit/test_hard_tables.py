"""Hard tables (bench/hard_tables.py): each planted case gets its verdict from the z3 engine,
in agreement with the explicit oracle, every trace replayed and every certificate re-checked
(issue #20). The small default-tier run covers each case once; the slow one more seeds."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from proofs import VerdictStatus, check, recheck
from proofs.evidence.traces import replay
from spec.loader import load_mission_text

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from hard_tables import CASES, hard_mission_text  # noqa: E402

#: the obligations each planted case must refute (all others PROVED)
REFUTED = {
    "proved": set(),
    "stuck": {"no-stuck", "termination"},
    "livelock": {"termination"},
    "budget-refuted": {"invariant:few_fails"},
    "budget-proved": set(),
}


def _decide(case: str, rows: int, seed: int) -> None:
    mission = load_mission_text(hard_mission_text(rows, seed, case), "hard.yaml")
    z = check(mission)
    e = check(mission, engine="explicit", timeout=120)
    got = {v.obligation for v in z.verdicts if v.status is VerdictStatus.REFUTED}
    assert all(v.status is not VerdictStatus.UNKNOWN for v in z.verdicts), \
        [(v.obligation, v.message) for v in z.verdicts]
    assert got == REFUTED[case], (case, got)
    for zv, ev in zip(z.verdicts, e.verdicts, strict=True):
        assert ev.status is VerdictStatus.UNKNOWN or ev.status is zv.status, \
            (case, zv.obligation, zv.message, ev.message)
        for t in zv.traces:
            assert replay(mission, t) is None, (case, zv.obligation, t.render())
        if zv.status is VerdictStatus.PROVED and zv.certificate is not None:
            assert recheck(zv.certificate), (case, zv.obligation)


@pytest.mark.parametrize("case", CASES)
def test_each_hard_case_is_decided(case: str) -> None:
    _decide(case, 15, 1)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4])
@pytest.mark.parametrize("case", CASES)
def test_hard_cases_on_more_seeds(case: str, seed: int) -> None:
    _decide(case, 21, seed)
