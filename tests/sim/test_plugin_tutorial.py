"""The plug-in tutorial (docs/plugins.md), run as written: its files are the example's, byte for
byte, and the mission they make reaches GOAL in MuJoCo with the user's primitive — also after a
forced Fail, which the primitive must restore for real."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from backends.mujoco_run import run_in_sim
from sim.injection import ForcedPattern
from sim.world import World
from spec.loader import load_mission

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "plugins.md"
EXAMPLE = ROOT / "examples" / "turn_around"


def _doc_files() -> dict[str, str]:
    text = DOC.read_text()
    blocks = re.findall(r"<!-- file: (\S+) -->\n```\w*\n(.*?)```", text, re.S)
    return dict(blocks)


def test_the_tutorial_shows_the_example_files_as_they_are() -> None:
    files = _doc_files()
    assert sorted(files) == ["turn_around.binding.yaml", "turn_around.yaml", "turn_plugin.py"]
    for name, body in files.items():
        assert body == (EXAMPLE / name).read_text(), name


def _tutorial_in(tmp_path: Path) -> Path:
    for name, body in _doc_files().items():
        (tmp_path / name).write_text(body)
    return tmp_path / "turn_around.yaml"


def test_the_tutorials_code_reaches_goal(tmp_path: Path, office: World) -> None:
    run = run_in_sim(load_mission(_tutorial_in(tmp_path)), office, seed=0, record_every=None)
    assert run.status == "goal" and run.conformance.ok, run.conformance.summary()
    assert [m.primitive for m in run.measures] == ["TURN"]
    assert run.measures[0].yaw_error_deg > 170   # it really turned round


def test_a_forced_fail_of_the_plug_in_is_restored_then_retried(tmp_path: Path,
                                                                office: World) -> None:
    mission = load_mission(_tutorial_in(tmp_path))
    run = run_in_sim(mission, office, seed=1, record_every=None,
                     pattern=ForcedPattern(("fail", "ok"), after=1.5))
    assert run.status == "goal" and run.conformance.ok, run.conformance.summary()
    first, second = run.measures
    assert first.outcome == "fail" and first.restored, first
    assert first.yaw_error_deg < 3.0 and second.outcome == "ok"


@pytest.mark.slow
def test_aprim_run_of_the_example_writes_a_report(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "aprim", "run",
                           str(EXAMPLE / "turn_around.yaml"), "--out", str(out)],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "the run is a path of the model" in done.stdout
    assert (out / "report.html").stat().st_size > 1000
    assert json.loads((out / "run.json").read_text())["status"] == "goal"
