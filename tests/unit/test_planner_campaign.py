"""Campaigns: determinism across workers and engines, summaries, outputs, refusal."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from planner_helpers import book, book_without_budget, oracle_checker
from tiers import examples

from backends.abstract_campaign import run_campaign
from campaigns.chunk_runs import run_seeds
from campaigns.fault_plans import Rates
from campaigns.runners import chunk_ranges, ray_available
from campaigns.summary import wilson
from planner.executor import RunStatus
from spec.model import Outcome


def _same(a: dict, b: dict) -> None:  # type: ignore[type-arg]
    for key in ("seconds", "runs_per_second", "workers", "engine"):
        a.pop(key), b.pop(key)
    assert a == b


def test_seeds_do_not_depend_on_chunking() -> None:
    whole = run_seeds(42, 0, 3000)
    parts = run_seeds(42, 0, 1000) + run_seeds(42, 1000, 2500) + run_seeds(42, 2500, 3000)
    assert whole == parts and len(set(whole)) == 3000
    assert run_seeds(43, 0, 10) != whole[:10]


def test_chunk_ranges_cover_exactly() -> None:
    for runs, workers in ((1, 1), (10, 3), (10_000, 2), (7, 8)):
        chunks = chunk_ranges(runs, workers)
        assert chunks[0][0] == 0 and chunks[-1][1] == runs
        assert all(a[1] == b[0] for a, b in zip(chunks, chunks[1:]))


@pytest.mark.parametrize("runs", examples(fast=240, full=1200))
def test_one_and_two_workers_agree(runs: int) -> None:
    m = book()
    one = run_campaign(m, runs, seed=9, workers=1, checker=oracle_checker)
    two = run_campaign(m, runs, seed=9, workers=2, checker=oracle_checker)
    assert one.runs == runs and one.verified
    _same(one.to_dict(), two.to_dict())


@pytest.mark.parametrize("runs", examples(fast=200, full=800))
def test_summary_and_outputs(runs: int) -> None:
    m = book()
    r = run_campaign(m, runs, seed=1, checker=oracle_checker,
                     fault_plan=Rates.failure(0.3, 0.02))
    assert r.count(RunStatus.GOAL) + r.count(RunStatus.GIVEUP) == runs
    lo, hi = r.goal_interval
    assert lo < r.goal_rate < hi
    text = r.summary_text()
    assert "GOAL rate" in text and "95% CI" in text and "edges covered" in text
    data = json.loads(r.to_json())
    assert data["outcomes"]["goal"] == r.count(RunStatus.GOAL) and data["failures"] == []
    suite = ET.fromstring(r.to_junit())
    assert suite.tag == "testsuite" and suite.get("failures") == "0"
    progress: list[tuple[int, int]] = []
    run_campaign(m, 100, seed=1, checker=oracle_checker, progress=lambda d, t:
                 progress.append((d, t)))
    assert progress[-1] == (100, 100)


def test_refused_campaign() -> None:
    m = book_without_budget(1)
    r = run_campaign(m, 100, seed=1, checker=oracle_checker)
    assert r.refused and r.runs == 0 and r.exit_code() == 1
    assert "termination" in r.summary_text()
    suite = ET.fromstring(r.to_junit())
    assert suite.get("failures") == "1"


def test_wilson_interval() -> None:
    lo, hi = wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-3) and hi == pytest.approx(0.5962, abs=1e-3)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == pytest.approx(1.0)
    assert wilson(0, 0) == (0.0, 1.0)


@pytest.mark.slow
@pytest.mark.xdist_group("ray")  # one Ray cluster at a time under `make test`'s two workers
@pytest.mark.skipif(not ray_available(), reason="ray is not installed (aprim[ray])")
def test_ray_engine_agrees_with_local() -> None:
    m = book()
    local = run_campaign(m, 2000, seed=3, workers=2, checker=oracle_checker)
    ray_result = run_campaign(m, 2000, seed=3, workers=2, engine="ray", checker=oracle_checker)
    _same(local.to_dict(), ray_result.to_dict())


@pytest.mark.slow
def test_book_campaign_10000_runs_30_percent_failure() -> None:
    m = book()
    r = run_campaign(m, 10_000, seed=2026, workers=2, checker=oracle_checker,
                     fault_plan=Rates.failure(0.3))
    print("\n" + r.summary_text())
    assert r.runs == 10_000 and r.verified
    assert r.violations == 0 and r.count(RunStatus.VIOLATION) == 0
    assert r.uncovered == (), r.uncovered
    lo, hi = r.goal_interval
    assert 0.0 < lo <= r.goal_rate <= hi < 1.0
    assert r.longest[0] <= r.step_limit


def test_replay_schedule_writes_a_replayable_trace(tmp_path) -> None:  # type: ignore
    from backends.abstract_campaign import replay_schedule
    from backends.abstract_run import replay
    from planner.replay import ReplayStatus
    from spec.errors import SpecError

    m = book()
    trace = tmp_path / "r.jsonl"
    run = replay_schedule(m, "ok,fail", 77, checker=oracle_checker, trace_path=str(trace))
    # the choice points take the schedule's outcomes in order, cycling (every one is possible
    # in the book mission: its rows can all succeed and fail)
    cycle = (Outcome.OK, Outcome.FAIL)
    assert run.result.verified and len(run.choices) >= 3
    assert run.choices == tuple(cycle[i % 2] for i in range(len(run.choices)))
    assert replay(trace).status is ReplayStatus.IDENTICAL
    with pytest.raises(SpecError, match="unknown outcome"):
        replay_schedule(m, "ok,nope", 1, unverified=True)
