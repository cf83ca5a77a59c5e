"""``--run-index I --faults FILE`` replays run I of a ``--faults FILE`` campaign exactly: the
same trace bytes as the campaign kept for that run. The control: the same replay without
``--faults`` draws the built-in ranges' faults (a forced Fail the fidelity file has not) and
its trace differs. drive_to_desk (one MOVE_TO, ~15 s simulated) keeps it short.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from campaigns.chunk_runs import run_seeds
from sim.campaign_faults import CampaignFaultRanges, draw_run
from sim.campaign_ranges_file import load_campaign_ranges
from sim.injection import ForcedFailure
from sim.world import World

ROOT = Path(__file__).resolve().parents[2]
DESK = ROOT / "examples" / "drive_to_desk" / "drive_to_desk.yaml"
FIDELITY = ROOT / "examples" / "campaigns" / "fidelity.yaml"
SEED = 9   # run 0's built-in draw has a forced Fail at 11.3 s, inside the ~13 s drive


def _campaign(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT),
           "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run([sys.executable, "-m", "aprim", "campaign", str(DESK), "--backend",
                           "sim", "--seed", str(SEED), "--workers", "1", "-q", *args],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


@pytest.mark.slow
def test_run_index_with_faults_replays_the_campaigns_run_byte_for_byte(office: World,
                                                                        tmp_path: Path) -> None:
    seed0 = run_seeds(SEED, 0, 1)[0]
    built_in = draw_run(office, seed0, replace(CampaignFaultRanges(), horizon=20.0))[1]
    fidelity = draw_run(office, seed0, replace(load_campaign_ranges(FIDELITY), horizon=20.0))[1]
    assert any(isinstance(x, ForcedFailure) for x in built_in)       # what the control needs
    assert not any(isinstance(x, ForcedFailure) for x in fidelity)

    _campaign(tmp_path, "--faults", str(FIDELITY), "--runs", "1", "--out", "c")
    summary = json.loads((tmp_path / "c" / "campaign.json").read_text())
    assert summary["fault_ranges_file"] == str(FIDELITY)
    assert summary["fault_ranges"]["max_forced"] == 0 and summary["fault_ranges"]["horizon"] == 20
    kept = (tmp_path / "c" / "runs" / "run-0000" / "trace.jsonl").read_bytes()

    _campaign(tmp_path, "--faults", str(FIDELITY), "--run-index", "0", "--out", "r")
    assert (tmp_path / "r" / "trace.jsonl").read_bytes() == kept

    _campaign(tmp_path, "--run-index", "0", "--out", "r2")   # the control: no --faults
    control = (tmp_path / "r2" / "trace.jsonl").read_bytes()
    assert control != kept

    def forced(trace: bytes) -> list[object]:
        return list(json.loads(trace.splitlines()[0])["fault_plan"]["forced"])

    assert forced(kept) == [] and forced(control)   # the built-in draw's forced Fail
