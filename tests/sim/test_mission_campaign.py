"""Issue 8, "Must show": a simulated campaign of 50 runs with random worlds and faults.

Every run ends in GOAL or GIVEUP, no contract violation, every trace a path of the proved
model, every Fail restored within 5 cm / 3° / 1° per joint, every GOAL with the book on the
goal desk, no book left on the floor; the GOAL rate with its interval, the GOAL rate over the
runs where GOAL was possible (target not vanished, no forced Give up fired) and the table's
prediction from the observed outcome rates are printed. A two-run smoke test runs in the
default tier.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from backends.mujoco_campaign import run_sim_campaign
from planner.verification import verify
from proofs.analysis.markov import analyze
from proofs.analysis.rates import load_rates
from sim.world import World
from spec.bundled import resolve_mission_path
from spec.loader import load_mission

ROOT = Path(__file__).resolve().parents[2]


def _campaign(office: World, runs: int, seed: int, workers: int):  # type: ignore[no-untyped-def]
    mission = load_mission(resolve_mission_path("book_fetch"))
    return run_sim_campaign(mission, office, runs, seed, verification=verify(mission),
                            workers=workers)


def _assert_clean(result) -> None:  # type: ignore[no-untyped-def]
    print(result.summary_text())
    for r in result.runs:
        assert r.status in ("goal", "giveup"), (r.index, r.status, r.reason, r.faults)
        assert r.conformant, (r.index, r.reason)
        assert r.restored_ok, (r.index, r.restores)
        if r.status == "goal":
            assert r.delivered, (r.index, "GOAL without the book on the desk")
        assert not r.dropped, (r.index, "books left on no support", r.dropped)
    assert result.violations == 0 and not result.failures
    k, n, lo, hi = result.possible_goal_rate()  # the fidelity figure, printed beside the rate
    assert 0.0 <= lo <= (k / n if n else 0.0) <= hi <= 1.0
    lo, hi = result.goal_interval
    assert 0.0 <= lo <= result.goal_rate <= hi <= 1.0
    assert result.predicted_goal is not None


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_sim_campaign_smoke(office: World, tmp_path: Path) -> None:
    # two workers after this process has rendered (other tests): the pool must not fork a
    # process that holds an EGL context (it hangs); it spawns
    result = _campaign(office, 2, seed=3, workers=2)
    _assert_clean(result)
    # the measured rates, as the rates file --rates-out writes, give the same prediction
    path = tmp_path / "measured.yaml"
    path.write_text(result.rates.rates_yaml(result.mission, "test"))
    mission = load_mission(resolve_mission_path("book_fetch"))
    analysis = analyze(mission, load_rates(path))
    assert analysis.p_goal == pytest.approx(result.predicted_goal, abs=1e-12)
    assert analysis.expected_time is not None and analysis.expected_time > 0


@pytest.mark.slow
def test_campaign_rates_out_feeds_analyze(tmp_path: Path) -> None:
    """The command-line path: aprim campaign --backend sim --rates-out, then aprim analyze."""
    rates = tmp_path / "measured.yaml"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    camp = subprocess.run([sys.executable, "-m", "aprim", "campaign", "book_fetch", "--backend",
                           "sim", "--runs", "2", "--seed", "5", "--rates-out", str(rates)],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=1200)
    assert camp.returncode in (0, 1), camp.stderr
    assert f"written to {rates}" in camp.stdout
    ana = subprocess.run([sys.executable, "-m", "aprim", "analyze", "book_fetch", "--rates",
                          str(rates), "--json"], capture_output=True, text=True, cwd=tmp_path,
                         env=env, timeout=300)
    assert ana.returncode == 0, ana.stderr
    got = json.loads(ana.stdout)
    predicted = float(camp.stdout.split("the table predicts ")[1].split()[0])
    assert got["p_goal"] == pytest.approx(predicted, abs=5e-4)   # printed with 3 decimals
    # a mean duration for every primitive the runs reached; a row whose primitive no run
    # reached has none (its time is then n/a, not invented)
    measured = dict(load_rates(rates).durations)
    mission = load_mission(resolve_mission_path("book_fetch"))
    assert all(mission.row(r).primitive not in measured for r in got["missing_durations"])
    assert got["expected_time"] is not None or got["missing_durations"]
    assert measured and all(d > 0 for d in measured.values())


@pytest.mark.slow
def test_sim_campaign_of_50_runs_with_random_faults(office: World) -> None:
    result = _campaign(office, 50, seed=8, workers=2)
    _assert_clean(result)
    assert len(result.fails) > 0  # the faults did make primitives fail (and restore)
    assert result.count("goal") > 0 and result.count("giveup") > 0
