"""`aprim view`: PNG snapshots of the default world; a bad world file is one located line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import cv2

ROOT = Path(__file__).resolve().parents[2]


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl",
           "HOME": os.environ.get("HOME", "/tmp")}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)


def test_view_writes_snapshots(tmp_path: Path) -> None:
    result = _aprim("view", "office", "--out", str(tmp_path / "snap"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in (tmp_path / "snap").iterdir()
                   if p.name != ".aprim-output.json")  # the manifest marking aprim's output
    assert names == ["base_camera.png", "hand_camera.png", "overview.png", "topdown.png"]
    overview = cv2.imread(str(tmp_path / "snap" / "overview.png"))
    assert overview is not None and overview.shape[0] >= 480
    assert float(overview.std()) > 20  # a picture, not a blank frame


def test_view_bad_world(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nroom: {width: -3}\n")
    result = _aprim("view", str(bad), "--out", str(tmp_path / "snap"), cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(str(bad) + ":"), result.stderr
    assert not (tmp_path / "snap").exists()


def test_plan_path_writes_a_picture(tmp_path: Path) -> None:
    out = tmp_path / "map.png"
    result = _aprim("plan-path", "office", "--from", "start", "--to", "shelf_b", "--out", str(out),
                    cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ok: ")
    picture = cv2.imread(str(out))
    assert picture is not None and picture.shape[0] > 200


def test_plan_path_bad_place(tmp_path: Path) -> None:
    result = _aprim("plan-path", "--to", "1,2,3,4", "--out", str(tmp_path / "m.png"), cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.startswith("--to: unknown place '1,2,3,4'")
    assert not (tmp_path / "m.png").exists()
