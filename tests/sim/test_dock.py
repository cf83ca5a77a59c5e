"""DOCK (issue 13): onto a charging dock in front of a wall marker, on odometry fixed by that
marker in the rendered base camera; the alignment it reports is checked against ground truth,
and a forced Fail is restored for real (measured)."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from backends.bound import bind
from backends.mujoco_mission import SimMission
from backends.mujoco_run import run_in_sim, sim_backend
from planner.executor import Executor
from sim.injection import ForcedPattern
from sim.world import dock_pose
from sim.world_loader import load_world
from spec.loader import load_mission

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "spec" / "missions"
WORLD = EXAMPLE / "worlds" / "office_dock.yaml"


@pytest.mark.slow
def test_dock_reaches_the_plate_and_reports_its_alignment() -> None:
    mission = load_mission(EXAMPLE / "dock_charge.yaml")
    world = load_world(WORLD)
    sm = SimMission(world, bind(mission, world), seed=0, record_every=None)
    try:
        result = Executor(mission).run(sim_backend(sm), seed=0, record=True)
        assert result.status.value == "goal", result.reason
        truth, dock = sm.robot.true_pose(), dock_pose(world, world.docks[0])
        message = result.records[-1].message
    finally:
        sm.close()
    c, s = math.cos(dock.yaw), math.sin(dock.yaw)
    dx, dy = truth.x - dock.x, truth.y - dock.y
    along, side = c * dx + s * dy, -s * dx + c * dy
    yaw = math.degrees(math.atan2(math.sin(truth.yaw - dock.yaw), math.cos(truth.yaw - dock.yaw)))
    # docked for real: within 3 cm and 1.5 degrees of the plate's pose (ground truth)
    assert math.hypot(along, side) < 0.03 and abs(yaw) < 1.5, (along, side, yaw)
    # and the reported alignment is within 2 cm / 1 degree of the truth
    got = re.search(r"([-+]\d+\.\d) cm along, ([-+]\d+\.\d) cm sideways, ([-+]\d+\.\d+) deg",
                    message)
    assert got is not None, message
    assert abs(float(got[1]) / 100 - along) < 0.02 and abs(float(got[2]) / 100 - side) < 0.02
    assert abs(float(got[3]) - yaw) < 1.0


@pytest.mark.slow
def test_a_forced_fail_of_dock_is_restored_then_retried() -> None:
    mission = load_mission(EXAMPLE / "dock_charge.yaml")
    world = load_world(WORLD)
    run = run_in_sim(mission, world, seed=1, record_every=None,
                     pattern=ForcedPattern(("ok", "fail", "ok"), after=2.0))
    assert run.status == "goal" and run.conformance.ok, run.conformance.summary()
    fails = [m for m in run.measures if m.outcome == "fail"]
    assert [m.primitive for m in fails] == ["DOCK"] and all(m.restored for m in fails), fails


@pytest.mark.slow
def test_aprim_run_dock_charge_by_name(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "aprim", "run",
                           "dock_charge", "--out", str(out)],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "the run is a path of the model" in done.stdout and "docked on dock_1" in done.stderr
    assert (out / "report.html").stat().st_size > 1000
