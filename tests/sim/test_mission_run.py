"""Issue 8: the verified book mission end to end in MuJoCo.

``aprim run`` with no arguments reaches GOAL with the book on the desk after SEARCH fails on
the first shelf and CHANGE TARGET sends the robot on; the run directory holds the trace, the
check report, the pictures and report.html. Short smoke tests cover forced outcomes, Give up
mid-room, counterexample replay and bad input.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from aprim.sim_run import run_in_sim
from planner.executor import Executor, RunStatus
from planner.trace import read_trace
from sim.injection import ForcedPattern
from sim.world import World
from spec.bundled import resolve_mission_path
from spec.loader import load_mission

ROOT = Path(__file__).resolve().parents[2]


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=900)


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_aprim_run_without_arguments_fetches_the_book(tmp_path: Path) -> None:
    done = _aprim("run", cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    out = tmp_path / "runs" / "latest"
    trace = read_trace(out / "trace.jsonl")
    assert trace.end["status"] == "goal"
    path = [(s["row"], s["primitive"], s["outcome"]) for s in trace.steps]
    # SEARCH fails on the first shelf, CHANGE TARGET sends the robot to the next one.
    assert path[:5] == [(0, "START", "ok"), (1, "MOVE_TO", "ok"), (2, "SEARCH", "fail"),
                        (10, "CHANGE", "ok"), (1, "MOVE_TO", "ok")], path
    assert ("SEARCH", "ok") in [(p, o) for _, p, o in path[5:]]
    assert path[-1] == (6, "RELEASE", "ok")
    assert trace.steps[2]["message"].startswith("no match on shelf_a")
    assert "at shelf_b" in trace.steps[4]["message"]
    # Every primitive step carries the simulator's measurements; every monitor check passed.
    assert all(c["passed"] for s in trace.steps for c in s["monitor"])
    assert all("notes" in s for s in trace.steps if s["primitive"] not in ("START", "CHANGE"))
    run = json.loads((out / "run.json").read_text())
    assert run["truth"]["done"] is True and run["truth"]["holding"] is False
    assert run["conformance"]["ok"] is True
    assert "done in the world (on_surface(object=target, surface=desk)): True" in done.stdout
    html = (out / "report.html").read_text()
    for name in ("map.png", "hand_01_shelf_a.png", "hand_03_shelf_b.png", "run.gif"):
        assert (out / name).stat().st_size > 1000, name
        assert f"src='{name}'" in html, name
    assert "PROVED" in html and "SEARCH" in html and "RELEASE" in html
    assert json.loads((out / "check.json").read_text())["verdicts"]
    # The progress display: one line per primitive on stderr with the simulated time.
    assert "row  2 SEARCH(TARGET) -> fail" in done.stderr


def test_forced_giveup_mid_room_is_recorded_not_flagged(office: World) -> None:
    mission = load_mission(resolve_mission_path("book_fetch"))
    run = run_in_sim(mission, office, seed=2, pattern=ForcedPattern(("giveup",), after=3.0),
                     record_every=None)
    r = run.result
    assert r.status is RunStatus.GIVEUP, r.reason
    step = r.records[1]
    assert step.after[0] == "elsewhere"  # stopped mid-room, 3 s into the first leg
    giveup = next(c for c in step.checks if c.name == "giveup")
    assert giveup.passed and "elsewhere" in giveup.message
    assert run.conformance.ok, run.conformance.summary()


def test_replayed_lasso_fails_move_to_for_real_until_the_step_limit(office: World) -> None:
    """Table 1's row 1 retries itself forever on Fail: each forced Fail drives back for real."""
    mission = load_mission(resolve_mission_path("book_fetch_table1"))
    ex = Executor(mission, unverified=True, step_limit=4)
    run = run_in_sim(mission, office, seed=1, pattern=ForcedPattern(("fail",), 0, after=2.0),
                     executor=ex, record_every=None)
    assert run.result.status is RunStatus.STEP_LIMIT
    fails = [m for m in run.measures if m.outcome == "fail"]
    assert len(fails) == 3 and all(m.restored for m in fails), fails
    assert all(m.sim_seconds > 2.0 for m in fails)  # it moved, then came back


@pytest.mark.parametrize(("content", "fragment"), [
    ("kind: sim-faults\nslip: {ratio: lots}\n", "slip.ratio: expected a number"),
    ("kind: sim-faults\nforced: [{at: 3, outcome: maybe}]\n", "forced[0].outcome"),
    ("kind: sim-faults\nobstacles: [{name: sofa, at: 3}]\n", "no hidden obstacle 'sofa'"),
    ("kind: sim-faults\nslipp: {}\n", "unknown field"),
])
def test_bad_fault_plan_is_one_line_and_writes_nothing(tmp_path: Path, content: str,
                                                       fragment: str) -> None:
    plan = tmp_path / "plan.yaml"
    plan.write_text(content)
    done = _aprim("run", "--faults", str(plan), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], done.stderr
    assert not (tmp_path / "out").exists()


def test_bad_counterexample_is_one_line(tmp_path: Path) -> None:
    cex = tmp_path / "cex.json"
    cex.write_text('{"mission": "book_fetch", "source": "book_fetch", "obligation": "x", '
                   '"trace": {"steps": [{"row": 99, "outcome": "ok"}]}}')
    done = _aprim("run", "--replay", str(cex), "--unverified", "--out", str(tmp_path / "o"),
                  cwd=tmp_path)
    assert done.returncode == 2
    assert "trace.steps[0].row" in done.stderr and len(done.stderr.strip().splitlines()) == 1
