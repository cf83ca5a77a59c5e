"""The demo's report.html in a real browser: it loads from its folder with no console error
and no missing or outside resource, and one scrubber moves the table highlight, the state
panel, the map marker and the video together. Screenshots at three scrubber positions are
saved in the test's output directory (the path is printed).

Slow tier: the demo report needs a MuJoCo run (~40 s), made once per session.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from browser_helpers import PageLog, page_data, wait_for_video

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``aprim run --out DIR`` once, as a user runs it (the demo's command)."""
    out = tmp_path_factory.mktemp("demo") / "run"
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    r = subprocess.run([sys.executable, "-m", "aprim", "run", "--out", str(out)],
                       capture_output=True, text=True, env=env, timeout=900, cwd=out.parent)
    assert r.returncode == 0, r.stderr[-2000:]
    return out


def _trace_steps(run: Path) -> list[dict[str, Any]]:
    lines = [json.loads(x) for x in (run / "trace.jsonl").read_text().splitlines()]
    return [x for x in lines if x.get("record") == "step"]


def test_the_run_directory_holds_a_small_real_video(demo_run: Path) -> None:
    video = demo_run / "run.mp4"
    head = video.read_bytes()[:64]
    assert b"ftyp" in head  # an MP4 container
    assert video.stat().st_size < 2_000_000, video.stat().st_size


def test_report_loads_cleanly_and_every_view_follows_the_scrubber(
        demo_run: Path, browser_page: tuple[Any, PageLog],
        tmp_path_factory: pytest.TempPathFactory) -> None:
    page, log = browser_page
    outside: list[str] = []

    def only_local(route: Any) -> None:
        if route.request.url.startswith("file://"):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    page.route("**/*", only_local)
    page.goto((demo_run / "report.html").as_uri())
    page.wait_for_load_state("load")
    wait_for_video(page)
    broken = page.evaluate("() => [...document.images].filter(i => !i.complete || "
                           "i.naturalWidth === 0).map(i => i.getAttribute('src'))")
    assert broken == []
    assert page.evaluate("() => document.getElementById('run-video').error") is None
    steps = _trace_steps(demo_run)
    data = page_data(page)
    shots = tmp_path_factory.mktemp("report-screenshots")
    positions = [1, len(steps) // 2, len(steps) - 1]
    times = []
    for k in positions:
        page.locator("#scrub").fill(str(k))  # the range input, as a user drags it
        wait_for_video(page)
        s = steps[k]
        current = page.evaluate("() => [...document.querySelectorAll('svg.table-graph "
                                ".row.current')].map(g => g.id)")
        assert current == [f"row-{s['row']}"], (k, current)
        panel = page.locator("#state-panel")
        assert panel.get_attribute("data-step") == str(s["i"])
        text = panel.inner_text()
        for name, value in s["after"].items():
            assert name in text and json.dumps(value).strip('"') in text
        t = page.evaluate("() => document.getElementById('run-video').currentTime")
        frame = int(page.evaluate("() => document.getElementById('run-video').dataset.frame"))
        shown = data["timing"]["frame_times"][frame]
        step = data["steps"][k]
        assert step["t0"] - 0.5 <= shown <= step["t1"] + 0.5, (k, shown, step["t0"], step["t1"])
        assert abs(t - (frame + 0.5) / data["timing"]["fps"]) < 0.05
        times.append(t)
        page.screenshot(path=str(shots / f"report_step_{k:02d}.png"))
    assert times == sorted(times) and len(set(times)) == 3  # the video moved with the scrubber
    print(f"screenshots: {shots}")
    # a row of the table shows its contract and its runs when clicked
    page.locator("#row-2").click()
    detail = page.locator("#row-detail").inner_text()
    assert "row 2" in detail and "pre:" in detail and "step " in detail
    assert outside == [] and log.problems == []


def test_the_browser_check_catches_a_missing_resource(
        demo_run: Path, browser_page: tuple[Any, PageLog], tmp_path: Path) -> None:
    """Control: the same report with its video removed is caught by the checks above."""
    broken = tmp_path / "broken"
    broken.mkdir()
    for f in demo_run.iterdir():
        if f.name != "run.mp4":
            (broken / f.name).write_bytes(f.read_bytes())
    page, log = browser_page
    page.goto((broken / "report.html").as_uri())
    page.wait_for_load_state("load")
    page.wait_for_timeout(500)
    assert any("run.mp4" in p for p in log.problems), log.problems


def test_campaign_page_loads_cleanly(browser_page: tuple[Any, PageLog], tmp_path: Path) -> None:
    """campaign.html of an abstract campaign: no console error, nothing from outside, the
    table drawn with the edges the runs took."""
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    r = subprocess.run([sys.executable, "-m", "aprim", "campaign", "book_fetch", "--runs", "200",
                        "--out", "c"], capture_output=True, text=True, env=env, timeout=300,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    page, log = browser_page
    outside: list[str] = []
    page.route("**/*", lambda route: route.continue_() if route.request.url.startswith(
        "file://") else (outside.append(route.request.url), route.abort()))
    page.goto((tmp_path / "c" / "campaign.html").as_uri())
    page.wait_for_load_state("load")
    taken = page.locator("svg.table-graph path.edge.taken").count()
    assert taken >= 10
    assert "GOAL rate" in page.inner_text("body")
    page.screenshot(path=str(tmp_path / "campaign.png"), full_page=True)
    assert outside == [] and log.problems == []


def test_playing_the_video_moves_the_scrubber(demo_run: Path,
                                              browser_page: tuple[Any, PageLog]) -> None:
    page, log = browser_page
    page.goto((demo_run / "report.html").as_uri())
    page.wait_for_load_state("load")
    wait_for_video(page)
    page.evaluate("() => { const v = document.getElementById('run-video'); "
                  "v.currentTime = 15.0; v.playbackRate = 1; return v.play(); }")
    page.wait_for_function("() => Number(document.getElementById('scrub').value) >= 6",
                           timeout=15_000)
    step = int(page.locator("#scrub").input_value())
    row = page.evaluate("() => [...document.querySelectorAll('svg.table-graph .row.current')]"
                        ".map(g => g.dataset.row)")
    data = page_data(page)
    assert row == [str(data["steps"][step]["row"])]
    assert log.problems == []
