"""Fixtures for the MuJoCo tests: the default world, loaded once, and robots built from it."""

from __future__ import annotations

import os
from collections.abc import Iterator

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede importing mujoco

import pytest

from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.world import World
from sim.world_loader import DEFAULT_WORLD, load_world


@pytest.fixture(scope="session")
def office() -> World:
    return load_world(DEFAULT_WORLD)


@pytest.fixture
def ideal_robot(office: World) -> Iterator[MujocoRobot]:
    """A robot whose sensors report the simulated world exactly (no slip, no noise)."""
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    yield robot
    robot.close()
