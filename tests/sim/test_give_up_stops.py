"""After a Give up all motion stops, whatever primitive ran: the MuJoCo backend stops the base.

A user's plug-in that gives up while it turns the base, and never zeroes its twist, is the
case the backend is for (``SimMission.stop_motion`` after every Give up, forced or not). The
control runs the same primitive without the backend around it: the base goes on turning.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from backends.bound import bind
from backends.mujoco_mission import SimMission
from primitives.base import Call
from sim.injection import ForcedPattern
from sim.world import World
from spec.loader import load_mission
from spec.model import Outcome

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "turn_around"

GIVES_UP = '''

class GivesUpTurning(TurnInPlace):
    """Gives up 1 s into the turn and leaves its twist commanded: a careless plug-in."""

    def step(self) -> Status:
        if self.robot.time - self.t0 > 1.0:
            self.message = "giving up (base still commanded)"
            return Status.GIVEUP
        return super().step()
'''


def _mission(tmp_path: Path, office: World, cls: str) -> SimMission:
    for name in ("turn_around.yaml", "turn_around.binding.yaml", "turn_plugin.py"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    plugin = tmp_path / "turn_plugin.py"
    plugin.write_text(plugin.read_text() + GIVES_UP)
    binding = tmp_path / "turn_around.binding.yaml"
    binding.write_text(binding.read_text().replace("turn_plugin:TurnInPlace", cls))
    mission = load_mission(tmp_path / "turn_around.yaml")
    return SimMission(office, bind(mission, office, binding), seed=0, record_every=None)


def _turn_after(sm: SimMission, seconds: float) -> float:
    """How far the true base heading turns in ``seconds`` with nobody commanding it."""
    yaw0 = sm.robot.true_pose().yaw
    sm.robot.step(seconds)
    d = sm.robot.true_pose().yaw - yaw0
    return abs(math.atan2(math.sin(d), math.cos(d)))


CALL = Call(1, "TURN", "HALF")


CASES = [
    ("turn_plugin:GivesUpTurning", None),                               # its own Give up
    ("turn_plugin:TurnInPlace", ForcedPattern(("giveup",), after=1.0)),  # a forced one
]


def _give_up(tmp_path: Path, office: World, cls: str, pattern: ForcedPattern | None,
             backend: bool) -> float:
    sm = _mission(tmp_path, office, cls)
    try:
        if pattern is not None:
            sm.injector.pattern = pattern
        measured = sm.primitives["TURN"]
        # without the backend: the Injected wrapper alone, as the executor would call it
        result = measured.run(CALL) if backend else measured.inner.run(CALL)
        assert result.outcome is Outcome.GIVEUP, result
        return _turn_after(sm, 1.0)
    finally:
        sm.close()


@pytest.mark.parametrize(("cls", "pattern"), CASES)
def test_the_backend_stops_the_base_after_a_give_up(tmp_path: Path, office: World, cls: str,
                                                    pattern: ForcedPattern | None) -> None:
    assert _give_up(tmp_path, office, cls, pattern, True) < 0.2  # braking only (0.01 rad)


@pytest.mark.parametrize(("cls", "pattern"), CASES)
def test_control_without_the_backend_the_base_turns_on(tmp_path: Path, office: World, cls: str,
                                                       pattern: ForcedPattern | None) -> None:
    assert _give_up(tmp_path, office, cls, pattern, False) > 0.8  # 1.2 rad/s for 1 s
