"""Missions other than the book one, in MuJoCo through their bindings (issue 13, "Must show").

- ``examples/drive_to_desk``: only MOVE_TO(GOAL) and a ``robot_place`` predicate — reaches GOAL,
  and is not marked VIOLATION for a book it never had to carry;
- ``examples/turn_around``: the user's plug-in primitive under a 20-run sim campaign with random
  faults: every run ends in GOAL or GIVEUP, 0 contract violations (read through the binding's
  predicate), every Fail restored within tolerance, GOAL rate and interval next to the Markov
  prediction. This is the small one CI runs (~15 s wall).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import aprim

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


@pytest.mark.slow
def test_aprim_run_of_a_move_only_mission_reaches_goal(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "aprim", "run",
                           str(EXAMPLES / "drive_to_desk" / "drive_to_desk.yaml"), "--out",
                           str(out)], capture_output=True, text=True, cwd=tmp_path, env=env,
                          timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("goal:") and "the run is a path of the model" in done.stdout
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "goal" and run["truth"] == {"place": "desk", "done": None}
    assert (out / "report.html").stat().st_size > 1000


@pytest.mark.slow
def test_a_20_run_sim_campaign_of_the_plug_in_mission() -> None:
    result = aprim.campaign(EXAMPLES / "turn_around" / "turn_around.yaml", runs=20, seed=3)
    text = result.summary_text()
    print(text)
    assert len(result.runs) == 20
    for r in result.runs:
        assert r.status in ("goal", "giveup"), (r.index, r.status, r.reason, r.faults)
        assert r.conformant and r.restored_ok, (r.index, r.reason, r.restores)
    assert result.violations == 0 and not result.failures
    assert result.fails, "the campaign forced no Fail: it tested no restore"
    assert all(f.get("restored") for f in result.fails)
    lo, hi = result.goal_interval
    assert 0.0 <= lo <= result.goal_rate <= hi <= 1.0 and result.predicted_goal is not None
    assert "GOAL rate" in text and "the table predicts" in text


@pytest.mark.slow
@pytest.mark.parametrize("name", ["dock_charge", "deliver_through_door"])
def test_a_sim_campaign_of_a_shipped_mission(name: str) -> None:
    """8 runs each here to keep the slow tier's budget (docs/mission.md has the 20-run
    campaigns, same seed, run with ``aprim campaign NAME --backend sim --runs 20``)."""
    result = aprim.campaign(name, runs=8, seed=3)
    print(result.summary_text())
    for r in result.runs:
        assert r.status in ("goal", "giveup"), (r.index, r.status, r.reason, r.faults)
        assert r.conformant and r.restored_ok, (r.index, r.reason, r.restores)
    assert result.violations == 0 and not result.failures
    assert result.predicted_goal is not None


@pytest.mark.slow
@pytest.mark.parametrize(("name", "done"), [
    ("fetch_two", "on_surface(object=target, surface=desk) and on_surface(object=c09, "
                  "surface=desk)): True"),
    ("deliver_through_door", ""),
    ("book_return", "on_surface(object=target, surface=shelf_b, board=1)): True"),
])
def test_aprim_run_of_a_shipped_mission_by_name(tmp_path: Path, name: str, done: str) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    out = tmp_path / "run"
    run = subprocess.run([sys.executable, "-m", "aprim", "run", name, "--out", str(out)],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("goal:") and "the run is a path of the model" in run.stdout
    assert done in run.stdout
    assert (out / "report.html").stat().st_size > 1000
