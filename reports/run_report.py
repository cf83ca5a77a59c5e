"""``report.html`` for a run directory: one page, offline, every view on one step scrubber.

Pure presentation over files a run leaves behind (the trace, the check report as JSON, pictures
and the video the backend wrote, and their timing); it imports no simulator. The page holds
its style, script and data inline and links pictures by relative path, so the run directory can
be moved or zipped as a whole and opened from its folder without a network.

What it shows (issue 17): the verdicts; the transition table drawn as a graph with the run's
path on it (:mod:`reports.table_svg`), clickable (a row shows its contract and its runs);
a scrubber that moves the table highlight, the timeline marker, the robot on the map, the state
panel (every variable before and after, budgets spent, the plan in force) and the video frame
together; a timeline with a time axis and a label on every bar; the map; SEARCH frames beside
the template they were matched against.
"""

from __future__ import annotations

import html
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.trace import read_trace
from reports.assets import REPORT_CSS, REPORT_JS
from reports.table_svg import table_svg
from spec.atomic_file import write_text_atomic
from spec.model import Mission

__all__ = ["ReportInputs", "report_steps", "write_run_report"]

_STATUS_COLOURS = {"proved": "#2e7d32", "refuted": "#c62828", "unknown": "#ef6c00"}


@dataclass(frozen=True, slots=True)
class ReportInputs:
    """What a run directory holds, by path relative to it.

    ``pictures`` maps a caption to an image (the map with RGVG and paths, snapshots);
    ``frames`` are hand-camera frames with detection boxes (and the template), captioned;
    ``video`` is the recording. ``timing`` is what the scrubber needs to move the video and
    the map marker (see :class:`sim.run_media.RunMedia`); ``mission`` draws the table (when
    None the trace's mission file is loaded, and the graph is left out if that fails);
    ``plan`` is the rows of the plan the run started with.
    """

    trace: str = "trace.jsonl"
    check: Mapping[str, Any] | None = None
    pictures: Sequence[tuple[str, str]] = ()
    frames: Sequence[tuple[str, str]] = ()
    video: str | None = None
    notes: Sequence[str] = field(default_factory=tuple)
    #: the run's verdict when it differs from the trace's end status (e.g. the executor ended
    #: in GOAL but the run was not a path of the model): the header shows this one
    status: str | None = None
    timing: Mapping[str, Any] | None = None
    mission: Mission | None = None
    plan: Sequence[int] | None = None


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _label(s: Mapping[str, Any]) -> str:
    return str(s["primitive"]) + (f"({s['param']})" if s.get("param") else "")


def report_steps(steps: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The trace's steps with ``t0``/``t1``: simulated start and end (the backend's measured
    start where it noted one, else the end of the step before)."""
    out, clock = [], 0.0
    for s in steps:
        notes = s.get("notes") or {}
        t0 = float(notes.get("sim_start", clock)) if isinstance(notes, dict) else clock
        t1 = t0 + max(float(s.get("sim_time", 0.0)), 0.0)
        out.append({**s, "t0": round(t0, 3), "t1": round(t1, 3)})
        clock = t1
    return out


def _verdicts(check: Mapping[str, Any] | None) -> str:
    if not check:
        return "<p>No check report (run with <code>--unverified</code>).</p>"
    rows = []
    for v in check.get("verdicts", []):
        colour = _STATUS_COLOURS.get(v["status"], "#000")
        traces = "".join(f"<div class='trace'>{_e(t['text'])}</div>" for t in v.get("traces", []))
        rows.append(
            f"<tr><td style='color:{colour};font-weight:bold'>{_e(v['status'].upper())}</td>"
            f"<td>{_e(v['obligation'])}</td><td>{v['seconds'] * 1000:.1f} ms</td>"
            f"<td>{_e(v['message'])}{traces}</td></tr>")
    return ("<table><tr><th>verdict</th><th>obligation</th><th>time</th><th>detail</th></tr>"
            + "".join(rows) + "</table>")


def _ticks(total: float) -> float:
    for step in (1, 2, 5, 10, 20, 30, 60, 120, 300, 600, 1800, 3600):
        if total / step <= 12:
            return float(step)
    return total / 10


def _timeline_svg(steps: Sequence[Mapping[str, Any]]) -> tuple[str, dict[str, float]]:
    """Bars on a time axis (seconds), a label under every bar in two staggered lanes."""
    total = max((float(s["t1"]) for s in steps), default=0.0)
    zero = total <= 0.0
    width, x0 = 1200.0, 10.0
    span = width - 2 * x0
    scale = span / (total if not zero else max(len(steps), 1))
    parts = [f"<svg xmlns='http://www.w3.org/2000/svg' class='timeline' id='timeline' "
             f"viewBox='0 0 {width:.0f} 118' width='{width:.0f}' height='118'>"]
    for k, s in enumerate(steps):
        a = float(s["t0"]) if not zero else float(k)
        b = float(s["t1"]) if not zero else float(k + 1)
        x, w = x0 + a * scale, max((b - a) * scale, 3.0)
        outcome = str(s.get("outcome", "none"))
        parts.append(f"<rect class='bar {outcome if outcome in ('ok', 'fail', 'giveup') else 'none'}'"
                     f" data-step='{s['i']}' x='{x:.1f}' y='8' width='{w:.1f}' height='26'>"
                     f"<title>step {s['i']}: row {s['row']} {_e(_label(s))} {_e(outcome)}, "
                     f"{b - a:.1f} s</title></rect>")
        lane = 50 + 14 * (k % 3)
        parts.append(f"<text data-step='{s['i']}' x='{x + 1:.1f}' y='{lane}'>{s['i']}: "
                     f"{_e(s['primitive'])}</text>")
    parts.append(f"<g class='axis'><line x1='{x0}' y1='{90}' x2='{x0 + span}' y2='90'/>")
    if not zero:
        tick = _ticks(total)
        t = 0.0
        while t <= total + 1e-9:
            x = x0 + t * scale
            anchor = "end" if x > width - 30 else "middle"
            parts.append(f"<line x1='{x:.1f}' y1='86' x2='{x:.1f}' y2='94'/>"
                         f"<text x='{x:.1f}' y='107' text-anchor='{anchor}'>{t:g}</text>")
            t += tick
        parts.append(f"<text x='{x0 + span:.0f}' y='80' text-anchor='end'>simulated time [s]"
                     "</text>")
    else:
        parts.append(f"<text x='{x0 + span:.0f}' y='80' text-anchor='end'>steps (no simulated "
                     "time)</text>")
    parts.append(f"</g><line id='time-marker' x1='{x0}' y1='2' x2='{x0}' y2='96'/></svg>")
    return "".join(parts), {"x0": x0, "scale": scale if not zero else 0.0}


def _steps_table(steps: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for k, s in enumerate(steps):
        failed = [c for c in s.get("monitor", []) if not c.get("passed", True)]
        monitor = "all passed" if not failed else "; ".join(
            f"{c['check']}: {c['message']}" for c in failed)
        outcome = _e(s["outcome"])
        rows.append(
            f"<tr id='tl-row-{k}' data-step='{s['i']}'><td>{s['i']}</td><td>{s['t0']:.1f}</td>"
            f"<td>{s['t1'] - s['t0']:.1f}</td><td>{s['row']}</td><td>{_e(_label(s))}</td>"
            f"<td class='{outcome}' style='font-weight:bold'>{outcome}</td>"
            f"<td>{_e(s.get('next'))}</td><td>{_e(monitor)}</td>"
            f"<td>{_e(s.get('message', ''))}</td></tr>")
    return ("<table><tr><th>step</th><th>start [s]</th><th>duration [s]</th><th>row</th>"
            "<th>primitive</th><th>outcome</th><th>next</th><th>contract monitor</th>"
            "<th>message</th></tr>" + "".join(rows) + "</table>")


def _figures(items: Sequence[tuple[str, str]], css: str) -> str:
    return "".join(
        f"<figure class='{css}'><img src='{_e(path)}' alt='{_e(caption)}'>"
        f"<figcaption>{_e(caption)}</figcaption></figure>" for caption, path in items)


def _rows_json(mission: Mission) -> list[dict[str, Any]]:
    return [{"id": r.id, "label": r.label, "kind": r.kind.value, "primitive": r.primitive,
             "param": r.param, "ok": r.ok, "fail": r.fail, "exhausted": r.exhausted,
             "retries": r.retries,
             "pre": r.pre.text if r.pre else None, "post": r.post.text if r.post else None,
             "on_fail": r.on_fail.text if r.on_fail else None} for r in mission.rows]


def _mission_for(inputs: ReportInputs, head: Mapping[str, Any]) -> Mission | None:
    if inputs.mission is not None:
        return inputs.mission
    from spec.errors import MissionError
    from spec.loader import load_mission

    try:
        return load_mission(str(head.get("mission_file", "")))
    except (MissionError, OSError):
        return None


def _json_script(data: Any) -> str:
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return text.replace("</", "<\\/")


def _map_box(inputs: ReportInputs) -> str:
    timing = inputs.timing or {}
    src = (timing.get("map") or {}).get("src")
    others = [(c, p) for c, p in inputs.pictures if p != src]
    caption = next((c for c, p in inputs.pictures if p == src), "")
    box = ""
    if src:
        box = (f"<figure><div class='map-box'><img id='map-img' src='{_e(src)}' "
               f"alt='{_e(caption)}'><div id='map-robot' style='display:none' "
               f"title='the robot at the current step'></div></div>"
               f"<figcaption>{_e(caption)}; orange disc: the robot at the current step"
               f"</figcaption></figure>")
    return box + _figures(others, "pic") if (box or others) else "<p>No pictures.</p>"


def write_run_report(run_dir: str | Path, inputs: ReportInputs) -> Path:
    """Write ``run_dir/report.html`` (atomically) and return its path.

    Raises :class:`spec.errors.SpecError` when the trace in the run directory is bad.
    """
    root = Path(run_dir)
    trace = read_trace(root / inputs.trace)
    head, end = trace.header, trace.end
    status = inputs.status or str(end.get("status", "?"))
    colour = "#2e7d32" if status == "goal" else "#c62828"
    verified = "verified" if head.get("verified") else "UNVERIFIED"
    steps = report_steps(trace.steps)
    mission = _mission_for(inputs, head)
    timeline, tl = _timeline_svg(steps)
    video = "<p>No recording.</p>"
    if inputs.video:
        if inputs.video.endswith((".mp4", ".webm")):
            video = (f"<video id='run-video' controls muted preload='auto' "
                     f"src='{_e(inputs.video)}'></video><p>Left: a camera that follows the "
                     f"robot; right: the fixed overview. The banner on every frame gives the "
                     f"step, row and simulated time; the scrubber moves the video.</p>")
        else:
            video = f"<img src='{_e(inputs.video)}' width='640' alt='the run'>"
    data = {"steps": steps, "rows": _rows_json(mission) if mission else [],
            "plan": {"rows": list(inputs.plan)} if inputs.plan is not None else None,
            "timing": dict(inputs.timing or {"fps": 10, "frame_times": []}), "tl": tl}
    graph = table_svg(mission, steps) if mission else "<p>The mission file could not be read.</p>"
    notes = "".join(f"<li>{_e(n)}</li>" for n in inputs.notes)
    last = max(len(steps) - 1, 0)
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>aprim run: {_e(head.get('mission'))} (seed {_e(head.get('seed'))})</title>
<style>{REPORT_CSS}</style></head><body>
<h1>{_e(head.get('mission'))}: <span style="color:{colour}">{_e(status.upper())}</span></h1>
<p>{_e(end.get('reason', ''))} &middot; {_e(end.get('steps', len(trace.steps)))} primitive runs
&middot; seed {_e(head.get('seed'))} &middot; backend {_e(head.get('backend'))} &middot; {verified}
&middot; aprim {_e(head.get('aprim_version', ''))}</p>
<ul>{notes}</ul>
<div id="scrubber"><button id="prev-step" title="previous step (←)">&#9664;</button>
<input type="range" id="scrub" min="0" max="{last}" value="0" step="1"
 aria-label="step of the run">
<button id="next-step" title="next step (→)">&#9654;</button><span id="step-label"></span></div>
<h2>The table and the path this run took</h2>
<div class="views"><div class="graph-box">{graph}</div>
<div id="row-detail"><p>Click a row of the table to see its contract and its runs.</p></div></div>
<h2>Timeline</h2>{timeline}
<div class="views"><div><h2>The run</h2><div class="video-box">{video}</div></div>
<div><h2>Map</h2>{_map_box(inputs)}</div>
<div><h2>State</h2><div id="state-panel"></div></div></div>
<h2>SEARCH: the template and what the hand camera saw</h2>
{_figures(inputs.frames, 'frame') or '<p>No frames.</p>'}
<h2>Steps</h2>{_steps_table(steps)}
<h2>Verdicts</h2>{_verdicts(inputs.check)}
<script type="application/json" id="run-data">{_json_script(data)}</script>
<script>{REPORT_JS}</script>
</body></html>
"""
    out = root / "report.html"
    write_text_atomic(out, page)
    return out
