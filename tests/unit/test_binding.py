"""Bindings (issue 13): checked at load with one located line, before anything runs or is written.

Planted-bug style: each bad binding or mission is the shipped good one with one thing broken,
and the good one (the control) binds cleanly.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from backends.binding import load_binding
from backends.bound import bind
from sim.world import World
from sim.world_loader import DEFAULT_WORLD, load_world
from spec.bundled import bundled_missions
from spec.errors import SpecError
from spec.loader import load_mission

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "spec" / "missions" / "book_fetch.yaml"
BOOK_BINDING = (ROOT / "spec" / "missions" / "book_fetch.binding.yaml").read_text()

MOVE_ONLY = """\
mission: drive
vars:
  at: {type: enum, values: [start, goal], init: start, physical: true}
goal: at == goal
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: GOAL, post: at == goal, ok: 2, fail: 1, retries: 2}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
"""
MOVE_BINDING = """\
binding: drive
primitives:
  MOVE_TO: move_to
variables:
  at: {robot_place: {places: {start: start, goal: desk}}}
"""


@pytest.fixture(scope="module")
def office() -> World:
    return load_world(DEFAULT_WORLD)


def _pair(tmp: Path, mission: str, binding: str, name: str = "m") -> Path:
    (tmp / f"{name}.yaml").write_text(mission)
    (tmp / f"{name}.binding.yaml").write_text(binding)
    return tmp / f"{name}.yaml"


def _bind_error(tmp: Path, office: World, mission: str, binding: str) -> SpecError:
    path = _pair(tmp, mission, binding)
    with pytest.raises(SpecError) as err:
        bind(load_mission(path), office)
    return err.value


def test_the_book_binding_binds_and_names_what_it_reads(office: World) -> None:
    bound = bind(load_mission(BOOK), office)
    assert [n for n, _ in bound.readers] == ["at", "holding", "near"]
    assert sorted(bound.implementations()) == ["APPROACH", "MOVE_TO", "PICK_OUT", "RELEASE",
                                               "SEARCH"]
    assert bound.done_text == "on_surface(object=target, surface=desk)"


def test_binding_files_are_not_bundled_missions() -> None:
    names = bundled_missions()
    assert "book_fetch" in names and not any(n.endswith(".binding") for n in names)


def test_a_move_only_mission_binds_without_any_book(tmp_path: Path, office: World) -> None:
    bound = bind(load_mission(_pair(tmp_path, MOVE_ONLY, MOVE_BINDING)), office)
    assert bound.done == () and [n for n, _ in bound.readers] == ["at"]


@pytest.mark.parametrize(
    ("mission", "binding", "where", "fragment"),
    [
        # an action primitive the binding has no implementation for (issue 13's OPEN)
        (MOVE_ONLY.replace("MOVE_TO, param: GOAL", "OPEN, param: GOAL"), MOVE_BINDING,
         "m.yaml:7:", "no implementation of primitive OPEN(GOAL) in the binding"),
        # a physical variable without a predicate (the variable renamed in the mission)
        (MOVE_ONLY.replace("at", "place"), MOVE_BINDING, "m.binding.yaml:5:",
         "the mission has no variable 'at'"),
        # a place the world lacks
        (MOVE_ONLY, MOVE_BINDING.replace("goal: desk", "goal: kitchen"), "m.binding.yaml:5:",
         "world office has no place 'kitchen'"),
        # an unknown predicate
        (MOVE_ONLY, MOVE_BINDING.replace("robot_place", "robot_spot"), "m.binding.yaml:5:",
         "unknown world predicate 'robot_spot'"),
        # predicate values that do not fit the variable's type
        (MOVE_ONLY, MOVE_BINDING.replace("{robot_place: {places: {start: start, goal: desk}}}",
                                         "{holding: {object: target}}"),
         "m.binding.yaml:5:", "holding gives a bool value but 'at' is enum"),
        (MOVE_ONLY, MOVE_BINDING.replace("goal: desk", "home: desk"), "m.binding.yaml:5:",
         "'home' is not a value of 'at'"),
        # an object the world lacks
        (MOVE_ONLY.replace("vars:\n", "vars:\n  held: {type: bool, init: false, physical: true}\n"),
         MOVE_BINDING + "  held: {holding: {object: z99}}\n", "m.binding.yaml:6:",
         "world office has no object 'z99'"),
        # an implementation that is neither built in, nor module:Class, nor an entry point
        (MOVE_ONLY, MOVE_BINDING.replace("move_to", "drive_there"), "m.binding.yaml:3:",
         "unknown implementation 'drive_there'"),
        (MOVE_ONLY, MOVE_BINDING.replace("move_to", "no_such_module_13:Drive"),
         "m.binding.yaml:3:", "cannot import module 'no_such_module_13'"),
        (MOVE_ONLY, MOVE_BINDING.replace("move_to", "math:Drive"), "m.binding.yaml:3:",
         "module 'math' has no 'Drive'"),
        (MOVE_ONLY, MOVE_BINDING.replace("move_to", "math:pi"), "m.binding.yaml:3:",
         "'math:pi' is not an ActionPrimitive subclass"),
        # a binding of another mission
        (MOVE_ONLY, MOVE_BINDING.replace("binding: drive", "binding: fly"), "m.binding.yaml:1:",
         "this binding is for mission 'fly', not 'drive'"),
    ],
)
def test_a_binding_that_cannot_serve_the_mission_is_a_located_error(
        tmp_path: Path, office: World, mission: str, binding: str, where: str,
        fragment: str) -> None:
    err = _bind_error(tmp_path, office, mission, binding)
    line = str(err)
    assert Path(line.split(":")[0]).name + ":" + line.split(":")[1] + ":" == where, line
    assert fragment in line, line


def test_a_missing_binding_names_the_file_it_looked_for(tmp_path: Path, office: World) -> None:
    (tmp_path / "m.yaml").write_text(MOVE_ONLY)
    with pytest.raises(SpecError, match=r"expected .*m\.binding\.yaml"):
        bind(load_mission(tmp_path / "m.yaml"), office)


def test_a_plug_in_module_that_raises_is_named(tmp_path: Path, office: World) -> None:
    (tmp_path / "broken_plugin_13.py").write_text("raise RuntimeError('no motors')\n")
    err = _bind_error(tmp_path, office, MOVE_ONLY,
                      MOVE_BINDING.replace("move_to", "broken_plugin_13:Drive"))
    assert "cannot import module 'broken_plugin_13': RuntimeError: no motors" in str(err)


def test_an_entry_point_of_aprim_primitives_is_found(tmp_path: Path, office: World,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """A real installed distribution (a .dist-info on sys.path) registering a plug-in."""
    (tmp_path / "ep_turn_13.py").write_text(
        (ROOT / "examples" / "turn_around" / "turn_plugin.py").read_text())
    info = tmp_path / "ep_turn_13-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: ep-turn-13\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[aprim.primitives]\nturn13 = ep_turn_13:TurnInPlace\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    mission = (ROOT / "examples" / "turn_around" / "turn_around.yaml").read_text()
    binding = (ROOT / "examples" / "turn_around" / "turn_around.binding.yaml").read_text()
    sub = tmp_path / "m"
    sub.mkdir()
    (sub / "turn_plugin.py").write_text(
        (ROOT / "examples" / "turn_around" / "turn_plugin.py").read_text())
    path = _pair(sub, mission, binding.replace("turn_plugin:TurnInPlace", "turn13"))
    bound = bind(load_mission(path), office)
    (resolved,) = bound.resolved
    assert resolved.plugin is not None and resolved.plugin.__name__ == "TurnInPlace"
    assert resolved.plugin.__module__ == "ep_turn_13"


def test_binding_fields_are_checked(tmp_path: Path) -> None:
    (tmp_path / "b.yaml").write_text("binding: x\nprimitive: {}\n")
    with pytest.raises(SpecError, match="b.yaml:2:1: primitive: unknown field"):
        load_binding(tmp_path / "b.yaml")


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


@pytest.mark.parametrize("command", ["run", "campaign"])
def test_aprim_run_and_campaign_refuse_an_unservable_mission(tmp_path: Path,
                                                            command: str) -> None:
    path = _pair(tmp_path, MOVE_ONLY.replace("MOVE_TO, param: GOAL", "OPEN, param: GOAL"),
                 MOVE_BINDING)
    extra = ["--out", str(tmp_path / "out")] if command == "run" else ["--backend", "sim",
                                                                     "--runs", "2"]
    result = _aprim(command, str(path), *extra, cwd=tmp_path)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert lines[0].startswith(f"{path}:7:") and "OPEN(GOAL)" in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.binding.yaml", "m.yaml"]


def test_binding_help_is_in_run(tmp_path: Path) -> None:
    text = textwrap.dedent(_aprim("run", "--help", cwd=tmp_path).stdout)
    assert "--binding" in text


def test_a_world_place_serves_robot_place(tmp_path: Path) -> None:
    from sim.world_loader import parse_world

    text = (ROOT / "sim" / "worlds" / "office.yaml").read_text()
    world = parse_world(text + "places:\n  - {name: corridor, x: 6.5, y: 1.0, yaw: 1.57}\n")
    assert dict(world.places)["corridor"].x == 6.5
    mission = MOVE_ONLY.replace("[start, goal]", "[start, goal, hall]")
    binding = MOVE_BINDING.replace("goal: desk", "goal: desk, hall: corridor")
    bind(load_mission(_pair(tmp_path, mission, binding)), world)
    with pytest.raises(SpecError, match="world office has no place 'corridor'"):
        bind(load_mission(tmp_path / "m.yaml"), load_world(DEFAULT_WORLD))
    with pytest.raises(SpecError, match=r"places\[0\]\.name: place name 'desk' is already"):
        parse_world(text + "places:\n  - {name: desk, x: 6.5, y: 1.0}\n")


def test_a_dock_needs_a_landmark_of_the_world() -> None:
    from sim.world_loader import parse_world

    text = (ROOT / "sim" / "worlds" / "office.yaml").read_text()
    with pytest.raises(SpecError, match=r"docks\[0\]\.landmark: no landmark 'nowhere'"):
        parse_world(text + "docks:\n  - {name: d, landmark: nowhere, distance: 1.0}\n")
    world = parse_world(text + "docks:\n  - {name: d, landmark: west_south, distance: 1.0}\n")
    from sim.world import dock_pose

    p = dock_pose(world, world.docks[0])
    assert (round(p.x, 6), round(p.y, 6), round(abs(p.yaw), 4)) == (1.0, 1.8, 3.1416)
