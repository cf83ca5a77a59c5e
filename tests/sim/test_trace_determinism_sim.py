"""Same seed → byte-identical MuJoCo ``trace.jsonl`` (issue 15): a short run (one MOVE_TO),
twice, in two processes, plus a control with another seed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(out: Path, seed: int) -> bytes:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run([sys.executable, "-m", "aprim", "run", "--step-limit", "1", "--seed",
                           str(seed), "--out", str(out)], capture_output=True, text=True,
                          env=env, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    return (out / "trace.jsonl").read_bytes()


@pytest.mark.slow
def test_same_seed_same_mujoco_trace(tmp_path: Path) -> None:
    a = _run(tmp_path / "a", 4)
    b = _run(tmp_path / "b", 4)
    assert a == b
    c = _run(tmp_path / "c", 5)
    assert a.splitlines()[0] != c.splitlines()[0]  # the control: the seed is in the header
    assert b"wall" not in a
