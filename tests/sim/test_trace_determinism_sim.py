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


def _rechain(trace: Path, edit: dict[str, object]) -> Path:
    """The trace with step 0 edited and its digests recomputed (a trace that *claims* a
    different run, as a planted bug for the replay)."""
    import json

    from planner.trace import _canonical, _digest

    lines, prev = [], ""
    for line in trace.read_text().splitlines():
        rec = json.loads(line)
        rec.pop("digest")
        if rec["record"] == "step" and rec["i"] == 0:
            rec.update(edit)
        prev = _digest(prev, _canonical(rec))
        lines.append(json.dumps({**rec, "digest": prev}))
    out = trace.with_name("edited.jsonl")
    out.write_text("\n".join(lines) + "\n")
    return out


@pytest.mark.slow
def test_replay_of_a_mujoco_trace_reruns_it_and_finds_a_planted_divergence(tmp_path: Path
                                                                          ) -> None:
    _run(tmp_path / "a", 2)
    trace = tmp_path / "a" / "trace.jsonl"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}

    def replay(path: Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "aprim", "replay", str(path)],
                              capture_output=True, text=True, env=env, timeout=600)

    same = replay(trace)
    assert same.returncode == 0 and same.stdout.startswith("replay identical: 1 steps"), same
    bad = replay(_rechain(trace, {"sim_time": 0.5}))
    assert bad.returncode == 1, bad
    assert "diverged at step 0, field 'sim_time'" in bad.stdout
