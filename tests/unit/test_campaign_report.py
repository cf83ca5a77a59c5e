"""``aprim campaign --out DIR`` (abstract): campaign.json and campaign.html with outcome
counts, the GOAL rate beside the Markov prediction and the edge coverage drawn on the table;
progress lines for a log that is not a terminal."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import time
from pathlib import Path

from aprim.progress import PlainProgress

ROOT = Path(__file__).resolve().parents[2]


def test_abstract_campaign_out_writes_the_page_and_the_summary(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    r = subprocess.run([sys.executable, "-m", "aprim", "campaign", "book_fetch", "--runs", "120",
                        "--out", "c"], capture_output=True, text=True, cwd=tmp_path, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "c" / "campaign.json").read_text())
    assert summary["runs"] == 120
    assert 0.0 < summary["predicted_goal_rate"] < 1.0
    page = (tmp_path / "c" / "campaign.html").read_text()
    lo, hi = summary["goal_rate_95"]
    assert f"{summary['goal_rate']:.3f}" in page and f"{lo:.3f}" in page and f"{hi:.3f}" in page
    assert f"{summary['predicted_goal_rate']:.3f}" in page
    for k, v in summary["outcomes"].items():
        assert f"<td class='{k}'>{k}</td><td>{v}</td>" in page
    taken = [e for e in summary["edges"] if e["runs"] > 0]
    never = [e for e in summary["edges"] if e["runs"] == 0 and e["target"] is not None]
    for e in taken:
        assert f"class='edge {e['kind']} taken' id='edge-{e['row']}-{e['target']}-{e['kind']}'" \
            in page
    for e in never:  # the control: an edge no run took is drawn, but not as taken
        assert f"class='edge {e['kind']}' id='edge-{e['row']}-{e['target']}-{e['kind']}'" in page
    assert "https://" not in page


def test_a_file_where_the_campaign_directory_should_be_is_refused(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    (tmp_path / "c").write_text("mine")
    r = subprocess.run([sys.executable, "-m", "aprim", "campaign", "--runs", "5", "--out", "c"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert r.returncode == 2 and "--out" in r.stderr and len(r.stderr.splitlines()) == 1
    assert (tmp_path / "c").read_text() == "mine"


def test_plain_progress_prints_lines_while_nothing_finishes() -> None:
    out = io.StringIO()
    p = PlainProgress(4, "sim campaign", out, every=0.05)
    time.sleep(0.3)  # no run finished yet: the heartbeat still reports
    p(1, 4)
    time.sleep(0.2)
    p(4, 4)
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert lines[0].startswith("sim campaign: 0/4 runs (0%)")
    assert any(line.startswith("sim campaign: 1/4 runs (25%)") and " left" in line
               for line in lines)
    assert lines[-1].startswith("sim campaign: 4/4 runs (100%)") and "left" not in lines[-1]
    n = len(lines)
    time.sleep(0.2)
    assert len(out.getvalue().splitlines()) == n  # finished: no more lines
