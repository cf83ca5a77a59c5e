"""report.html from a run directory: verdicts, timeline, pictures; a bad trace is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from backends.abstract_run import run_abstract
from proofs import check
from proofs.report import report_json
from reports.run_report import ReportInputs, write_run_report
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
    assert page.count("<tr id='tl-row-") == run.result.steps  # one step-table row per step
    assert page.count("<rect class='bar ") == run.result.steps  # one timeline bar per step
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


def _graph(page: str) -> str:
    return page.split("<svg xmlns='http://www.w3.org/2000/svg' class='table-graph'")[1].split(
        "</svg>")[0]


def test_table_graph_draws_the_runs_path(tmp_path: Path) -> None:
    """Every row is drawn; the rows the run visited, the edges it took (with counts) and the
    rows where a primitive failed are marked from the trace; rows it never reached are not."""
    mission = load_mission("spec/missions/book_fetch.yaml")
    run = run_abstract(mission, seed=3, trace_path=tmp_path / "trace.jsonl")
    graph = _graph(write_run_report(tmp_path, ReportInputs(mission=mission)).read_text())
    recs = run.result.records
    for r in mission.rows:
        assert f"id='row-{r.id}'" in graph
    visited = {rec.row for rec in recs}
    failed = {rec.row for rec in recs if rec.outcome.value == "fail"}
    assert failed, "seed 3 has a Fail (the control below needs one)"
    for r in mission.rows:
        head = graph.split(f"id='row-{r.id}'")[0].rsplit("<g class='", 1)[1]
        assert ("visited" in head) == (r.id in visited), r.id
        assert ("failed" in head) == (r.id in failed), r.id
    for rec in recs:
        if rec.next_row is not None:
            kind = "exhausted" if rec.exhausted else rec.outcome.value
            n = sum(1 for x in recs if (x.row, x.next_row, x.exhausted, x.outcome) ==
                    (rec.row, rec.next_row, rec.exhausted, rec.outcome))
            edge = graph.split(f"id='edge-{rec.row}-{rec.next_row}-{kind}'")[0].rsplit("<path", 1)[1]
            assert "taken" in edge
            assert f"taken {n}×" in graph.split(f"id='edge-{rec.row}-{rec.next_row}-{kind}'")[1]


def test_scrubber_data_holds_every_step_with_its_state(tmp_path: Path) -> None:
    import json

    mission = load_mission("spec/missions/book_fetch.yaml")
    run = run_abstract(mission, seed=3, trace_path=tmp_path / "trace.jsonl")
    page = write_run_report(tmp_path, ReportInputs(mission=mission, plan=(1, 2, 3))).read_text()
    data = json.loads(page.split('id="run-data">')[1].split("</script>")[0])
    assert [s["i"] for s in data["steps"]] == [r.index for r in run.result.records]
    assert data["steps"][1]["after"].keys() == {v.name for v in mission.variables}
    assert data["plan"] == {"rows": [1, 2, 3]}
    assert {r["id"] for r in data["rows"]} == {r.id for r in mission.rows}
    assert "http://" not in page.replace("http://www.w3.org/2000/svg", "")
    assert "https://" not in page
