"""report.html from a run directory: verdicts, timeline, pictures; a bad trace is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.abstract_run import run_abstract
from planner.run_report import ReportInputs, write_run_report
from proofs import check
from proofs.report import report_json
from spec.errors import SpecError
from spec.loader import load_mission


def test_report_shows_verdicts_and_timeline(tmp_path: Path) -> None:
    mission = load_mission("spec/missions/book_fetch.yaml")
    report = check(mission)
    run = run_abstract(mission, seed=3, report=report, trace_path=tmp_path / "trace.jsonl")
    out = write_run_report(tmp_path, ReportInputs(check=report_json(report),
                                                  pictures=(("map", "map.png"),),
                                                  frames=(("SEARCH frame 1", "f1.png"),),
                                                  video="run.gif"))
    page = out.read_text()
    assert run.result.status.value.upper() in page
    assert page.count("PROVED") == len(report.verdicts)
    assert page.count("<tr><td>") >= run.result.steps  # one timeline row per step
    for name in ("map.png", "f1.png", "run.gif"):
        assert f"src='{name}'" in page
    assert "MOVE_TO(TARGET_POS)" in page


def test_report_refuses_a_bad_trace(tmp_path: Path) -> None:
    (tmp_path / "trace.jsonl").write_text('{"record": "header"\n')
    with pytest.raises(SpecError):
        write_run_report(tmp_path, ReportInputs())
    assert not (tmp_path / "report.html").exists()


def test_header_shows_the_runs_verdict_over_the_traces_status(tmp_path: Path) -> None:
    """A run the executor ended in GOAL but that was not a path of the model is a violation:
    the header says so, not GOAL."""
    mission = load_mission("spec/missions/book_fetch.yaml")
    run_abstract(mission, seed=0, trace_path=tmp_path / "trace.jsonl")
    page = write_run_report(tmp_path, ReportInputs(status="violation")).read_text()
    header = page.split("<h1>")[1].split("</h1>")[0]
    assert "VIOLATION" in header and "GOAL" not in header
    plain = write_run_report(tmp_path, ReportInputs()).read_text()
    assert "GOAL" in plain.split("<h1>")[1].split("</h1>")[0]
