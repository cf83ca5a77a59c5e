"""The hinged door and PASS_DOOR (issue 13): the base really pushes the panel open against its
spring (the hinge angle, read from the physics, goes past 60 degrees), the spring closes it
behind the robot, door_open reads it; and a door that does not give — planted: the same door
locked — stalls PASS_DOOR, whose Fail backs out within the restore tolerance."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from backends.binding import PredicateRef
from backends.bound import bind
from backends.mujoco_mission import SimMission
from backends.mujoco_run import sim_backend
from backends.world_predicates import compile_predicate
from planner.executor import Executor
from sim.world import World
from sim.world_loader import load_world
from spec.errors import Location
from spec.expr import BoolType
from spec.loader import load_mission
from spec.model import Variable
from spec.yaml_source import parse_yaml

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "spec" / "missions"
WORLD = EXAMPLE / "worlds" / "two_rooms.yaml"


def _run(world: World) -> tuple[object, list[float], list[bool]]:
    mission = load_mission(EXAMPLE / "deliver_through_door.yaml")
    sm = SimMission(world, bind(mission, world), seed=0, record_every=None)
    args = parse_yaml("{door: door_1}", "<test>")
    ref = PredicateRef("door_open", args, Location("<test>"), "door_open")  # type: ignore[arg-type]
    door_open = compile_predicate(ref, Variable("d", BoolType(), False, True, Location("t")),
                                  world)
    angles: list[float] = []
    opened: list[bool] = []
    m, d = sm.robot.model, sm.robot.data
    adr = m.joint("door_door_1_hinge").qposadr[0]
    step = sm.robot.step

    def watched(dt: float) -> None:
        step(dt)
        angles.append(float(d.qpos[adr]))
        if len(angles) % 50 == 0:
            opened.append(bool(door_open(sm.robot)))

    sm.robot.step = watched  # type: ignore[method-assign]
    try:
        result = Executor(mission).run(sim_backend(sm), seed=0, record=True)
    finally:
        sm.close()
    return result, angles, opened


@pytest.mark.slow
def test_the_base_pushes_the_door_open_and_the_spring_closes_it() -> None:
    result, angles, opened = _run(load_world(WORLD))
    assert result.status.value == "goal", result.reason  # type: ignore[attr-defined]
    assert max(angles) > 1.05, max(angles)          # > 60 degrees: pushed open for real
    assert abs(angles[-1]) < 0.05, angles[-1]       # the spring closed it again
    assert True in opened and opened[0] is False and opened[-1] is False


@pytest.mark.slow
def test_a_door_that_does_not_give_stalls_pass_door_and_is_backed_out_of() -> None:
    world = load_world(WORLD)
    (door,) = world.hinged_doors
    locked = replace(world, hinged_doors=(replace(door, locked=True),))
    result, angles, _ = _run(locked)
    assert max(angles) < 0.02
    records = result.records  # type: ignore[attr-defined]
    passes = [r for r in records if r.primitive == "PASS_DOOR"]
    assert passes and all(r.outcome.value == "fail" for r in passes), [
        (r.outcome.value, r.message) for r in passes]
    assert "does not give" in passes[0].message
    assert result.status.value == "giveup"  # type: ignore[attr-defined]
    for r in passes:
        assert r.notes["restored"] is True, r.notes
        # backed out to within 1 cm of the start estimate (the 3 cm of the way through
        # would use most of a restore's 5 cm before any drift)
        assert r.notes["base_error_m"] < 0.025, r.notes
