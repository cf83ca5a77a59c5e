"""The book is held by contact and friction alone: no equality constraint, no mocap, no
teleport binds a book to the robot at any time in a run, and no code writes a book's pose
outside world building and the documented faults."""

from __future__ import annotations

import ast
from pathlib import Path

import mujoco
import numpy as np

from primitives.base import Call
from primitives.manipulation.pick_out import PickOut
from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.world import World
from tests.sim.grasp_setup import at_pregrasp

ROOT = Path(__file__).resolve().parents[2]

# Every function in primitives/ and sim/ that writes joint or mocap state by hand, audited:
# none of them moves a book except at construction and in the documented TargetFault.
ALLOWED_STATE_WRITERS = {
    ("sim/mujoco_robot.py", "__init__"): "the start state (books as the world file places them)",
    ("sim/mujoco_robot.py", "_teleport_out"): "TargetFault('absent')",
    ("sim/mujoco_robot.py", "_swap_target"): "TargetFault('moved')",
    ("sim/mujoco_robot.py", "_wake"): "wakes a book teleported by a TargetFault",
    ("sim/mujoco_robot.py", "_place_obstacle"): "ObstacleAppears (mocap obstacle, not a book)",
    ("sim/arm_pose.py", "place_base"): "test/snapshot tool: base joints only",
    ("sim/mujoco_robot.py", "place_arm"):
        "test/snapshot tool: arm joints only, its drives' set-points with them",
    ("sim/vision_bench_views.py", "_pose_camera"):
        "detection-benchmark views: base and arm joints only, never a book",
    ("sim/vision_bench_views.py", "_set_arm_velocity"):
        "detection-benchmark views: arm joint velocities for motion blur, never a book",
}


def _book_bodies(robot: MujocoRobot) -> list[int]:
    m = robot.model
    return [b for b in range(m.nbody) if m.body(b).name.startswith("book_")]


def test_books_are_free_bodies_with_nothing_attached(ideal_robot: MujocoRobot) -> None:
    m = ideal_robot.model
    assert m.neq == 0, "an equality constraint exists"
    books = _book_bodies(ideal_robot)
    assert len(books) == 36
    for b in books:
        assert m.body_mocapid[b] == -1, f"{m.body(b).name} is a mocap body"
        assert m.body_jntnum[b] == 1
        assert m.jnt_type[m.body_jntadr[b]] == mujoco.mjtJoint.mjJNT_FREE
        assert m.body_parentid[b] == 0, f"{m.body(b).name} hangs off another body"
        assert m.body_weldid[b] == b  # its own kinematic tree, welded to nothing


def test_a_pick_and_carry_never_binds_the_book(office: World) -> None:
    """Step through a whole PICK_OUT and a carry, checking the constraint state every tick:
    no equality rows, and the held book's motion is only what contact forces explain (its
    qvel is integrated by MuJoCo; nothing writes its qpos)."""
    scene = at_pregrasp(office, seed=5)
    r, body = scene.robot, scene.body
    m, d = r.model, r.data
    adr = m.jnt_qposadr[m.body_jntadr[body]]
    seen_contact = [False]
    original_step = r.step

    def checked_step(dt: float) -> None:
        before = d.qpos[adr:adr + 7].copy()
        vel = d.qvel[m.jnt_dofadr[m.body_jntadr[body]]:][:6].copy()
        original_step(dt)
        assert m.neq == 0 and d.eq_active.size == 0, "an equality constraint exists"
        assert not np.any(d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        jump = float(np.linalg.norm(d.qpos[adr:adr + 3] - before[:3]))
        # Physics can move a body at most as fast as its velocities say (plus what forces
        # add within dt): a teleport would jump far beyond.
        bound = (float(np.linalg.norm(vel[:3])) + 2.0) * dt + 1e-4
        assert jump <= bound, f"the book jumped {jump:.4f} m in {dt} s"
        if any(int(c.geom1) in fingers or int(c.geom2) in fingers for c in d.contact[:d.ncon]
               if body in (int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2]))):
            seen_contact[0] = True

    fingers = {g for g in range(m.ngeom) if m.geom(g).name.endswith(("_pad", "_link"))
               and m.geom(g).name.split("_")[0] in ("thumb", "index", "middle")}
    r.step = checked_step  # type: ignore[method-assign]
    result = PickOut(r, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "ok", result.message
    r.set_base_twist(0.5, 0.0, 0.4)
    for _ in range(100):
        r.step(0.02)
    r.set_base_twist(0.0, 0.0, 0.0)
    r.step(0.5)
    assert seen_contact[0], "the fingers never touched the book"
    assert d.xpos[body][2] > 0.3, "the book is not up in the hand"


def _qpos_writes(path: Path) -> list[tuple[str, int]]:
    """Functions of ``path`` that assign into ``*.qpos[...]`` or ``*.qvel[...]`` or call
    ``mj_setState``: every place that could move a free body by hand."""
    tree = ast.parse(path.read_text())
    out: list[tuple[str, int]] = []
    for fn in ast.walk(tree):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(fn):
            targets: list[ast.expr] = []
            if isinstance(node, ast.Assign):
                targets = list(node.targets)
            elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
                targets = [node.target]
            for t in targets:
                for sub in ast.walk(t):
                    if isinstance(sub, ast.Subscript) and isinstance(sub.value, ast.Attribute) \
                            and sub.value.attr in ("qpos", "qvel", "mocap_pos", "mocap_quat"):
                        out.append((fn.name, node.lineno))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and \
                    node.func.attr in ("mj_setState", "mj_resetData", "mj_resetDataKeyframe"):
                out.append((fn.name, node.lineno))
    return out


def test_no_code_writes_book_state_outside_world_building_and_faults() -> None:
    found = []
    for folder in ("primitives", "sim"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            for fn, line in _qpos_writes(path):
                if (rel, fn) not in ALLOWED_STATE_WRITERS:
                    found.append(f"{rel}:{line} in {fn}()")
    assert not found, "state written outside the allowed places: " + ", ".join(found)
    # The primitives write nothing of the kind, anywhere.
    assert not any(_qpos_writes(p) for p in (ROOT / "primitives").rglob("*.py"))


def test_the_scan_finds_a_planted_teleport(tmp_path: Path) -> None:
    bad = tmp_path / "cheat.py"
    bad.write_text("def hold(robot, adr, pose):\n    robot.data.qpos[adr:adr + 7] = pose\n")
    assert _qpos_writes(bad) == [("hold", 2)]


def test_the_model_has_no_equality_even_with_faults(office: World) -> None:
    r = MujocoRobot(office, seed=1, faults=WorldFaults())
    assert r.model.neq == 0 and r.model.nmocap == sum(o.hidden for o in office.obstacles)
