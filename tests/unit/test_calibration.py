"""A campaign's measured outcome rates as rates for ``aprim analyze``: counting, the rates file
round trip, and the GOAL prediction on cases whose answer is known."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from campaigns.calibration import estimate_rates, predicted_goal_rate
from proofs.analysis.markov import analyze
from proofs.analysis.rates import parse_rates
from spec.bundled import resolve_mission_path
from spec.loader import load_mission
from spec.model import Mission

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def book() -> Mission:
    return load_mission(resolve_mission_path("book_fetch"))


# (row, primitive, outcome, simulated seconds) as a sim campaign records them
RUNS = [(1, "MOVE_TO", "ok", 14.0), (1, "MOVE_TO", "fail", 6.0), (1, "MOVE_TO", "ok", 13.0),
        (2, "SEARCH", "fail", 12.0), (2, "SEARCH", "ok", 11.0), (3, "APPROACH", "ok", 4.0),
        (4, "PICK_OUT", "ok", 13.0), (5, "MOVE_TO", "ok", 12.0), (6, "RELEASE", "giveup", 9.0),
        (9, "MOVE_TO", "ok", 10.0)]


def test_counts_frequencies_and_mean_durations() -> None:
    obs = estimate_rates(RUNS)
    rates = obs.to_rates()
    assert dict(rates.rows)[1].ok == pytest.approx(2 / 3)
    assert dict(rates.rows)[1].fail == pytest.approx(1 / 3)
    assert dict(rates.rows)[6].giveup == 1.0
    assert dict(rates.primitives)["MOVE_TO"].ok == pytest.approx(4 / 5)
    assert dict(rates.row_durations)[1] == pytest.approx(11.0)
    assert dict(rates.durations)["MOVE_TO"] == pytest.approx(55.0 / 5)
    assert ("MOVE_TO", 5, pytest.approx(0.8), pytest.approx(0.2), 0.0) in obs.table()


def test_rates_file_round_trip_gives_the_same_analysis(book: Mission) -> None:
    obs = estimate_rates(RUNS)
    text = obs.rates_yaml(book.name, "measured by: a unit test")
    parsed = parse_rates(text, "measured.yaml")
    direct = analyze(book, obs.to_rates())
    again = analyze(book, parsed)
    assert (again.p_goal, again.p_giveup, again.expected_runs, again.expected_time) == \
        pytest.approx((direct.p_goal, direct.p_giveup, direct.expected_runs,
                       direct.expected_time), abs=1e-12)
    assert direct.expected_time is not None and math.isfinite(direct.expected_time)
    assert predicted_goal_rate(book, obs) == pytest.approx(direct.p_goal, abs=1e-12)


def test_predictions_with_known_answers(book: Mission) -> None:
    always_ok = estimate_rates([(r, p, "ok", 1.0) for r, p, _, _ in RUNS])
    assert predicted_goal_rate(book, always_ok) == pytest.approx(1.0)
    # RELEASE measured as always giving up: no run reaches GOAL
    never = estimate_rates([*RUNS[:-2], (6, "RELEASE", "giveup", 9.0)])
    assert predicted_goal_rate(book, never) == pytest.approx(0.0)
    # SEARCH always fails: every shelf is tried, then GIVEUP
    blind = estimate_rates([(2, "SEARCH", "fail", 12.0)])
    assert predicted_goal_rate(book, blind) == pytest.approx(0.0)
    # only RELEASE is uncertain (ok half the time, else Give up): P(GOAL) = 1/2
    half = estimate_rates([(6, "RELEASE", "ok", 9.0), (6, "RELEASE", "giveup", 9.0)])
    assert predicted_goal_rate(book, half) == pytest.approx(0.5)


def test_rates_out_needs_the_sim_backend(tmp_path: Path) -> None:
    out = tmp_path / "rates.yaml"
    proc = subprocess.run([sys.executable, "-m", "aprim", "campaign", "book_fetch", "--runs", "2",
                           "--rates-out", str(out)], capture_output=True, text=True, cwd=ROOT,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "--rates-out" in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


def test_rates_file_writes_zero_for_zero() -> None:
    """A rounding residue (1 - 0.9 - 0.1 = 5.55e-17) is written as 0, and no number in the
    file is in exponent notation."""
    runs = [(2, "SEARCH", "ok", 1.0)] * 9 + [(2, "SEARCH", "fail", 1.0)]
    runs += [(1, "MOVE_TO", "ok", 1.0)] * 7 + [(1, "MOVE_TO", "fail", 1.0)] * 3
    text = estimate_rates(runs).rates_yaml("book_fetch", "a unit test")
    assert "giveup: 0.0" in text
    body = "\n".join(line.split("#")[0] for line in text.splitlines())
    assert "e-" not in body, text
    parse_rates(text, "measured.yaml")
