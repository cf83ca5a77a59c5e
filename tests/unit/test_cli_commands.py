"""The command line as a user runs it: campaign, run, replay, export, analyze."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {"PYTHONPATH": str(ROOT), "PATH": os.environ.get("PATH", os.defpath),
           "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)


def test_campaign_json_and_junit(tmp_path: Path) -> None:
    r = _aprim("campaign", "book_fetch", "--runs", "300", "--seed", "4", "--json",
               "--junit", str(tmp_path / "junit.xml"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["runs"] == 300
    assert (tmp_path / "junit.xml").read_text().startswith("<?xml")


def test_campaign_refuses_an_unproved_mission(tmp_path: Path) -> None:
    r = _aprim("campaign", "book_fetch_table1", "--runs", "10", cwd=tmp_path)
    assert r.returncode == 1
    assert "no-stuck" in r.stdout + r.stderr


def test_abstract_run_and_replay(tmp_path: Path) -> None:
    r = _aprim("run", "book_fetch", "--backend", "abstract", "--seed", "3", "--out",
               str(tmp_path / "run"), cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    trace = tmp_path / "run" / "trace.jsonl"
    assert trace.exists()
    again = _aprim("replay", str(trace), cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert again.stdout.startswith("replay identical")


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_export_dot_and_png(tmp_path: Path) -> None:
    r = _aprim("export", "book_fetch_table1", "--to", "dot", "--highlight", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.lstrip().startswith("digraph")
    png = tmp_path / "t1.png"
    r = _aprim("export", "book_fetch_table1", "--to", "png", "--out", str(png), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = _aprim("export", "book_fetch", "--to", "png", cwd=tmp_path)
    assert r.returncode == 2 and "--out" in r.stderr


def test_analyze_with_rates(tmp_path: Path) -> None:
    rates = ROOT / "spec" / "missions" / "rates" / "book_fetch.yaml"
    r = _aprim("analyze", "book_fetch", "--rates", str(rates), "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    p_goal = result.get("p_goal", result.get("P(GOAL)"))
    assert p_goal is not None and 0.0 < float(p_goal) < 1.0


def test_analyze_bad_rates_file(tmp_path: Path) -> None:
    bad = tmp_path / "rates.yaml"
    bad.write_text("default: {ok: 0.5, fail: 0.2}\n")
    r = _aprim("analyze", "book_fetch", "--rates", str(bad), cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(str(bad) + ":"), r.stderr
