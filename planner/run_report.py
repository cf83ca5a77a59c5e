"""``report.html`` for a run directory: verdicts, pictures, a timeline of primitives, frames.

Pure presentation over files a run leaves behind (the trace, the check report as JSON, pictures
the backend wrote); it imports no simulator. Pictures are linked by relative path, so the run
directory can be moved or zipped as a whole.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.trace import read_trace, write_atomic

__all__ = ["ReportInputs", "write_run_report"]

_COLOURS = {"ok": "#2e7d32", "fail": "#c62828", "giveup": "#6a1b9a"}
_STATUS_COLOURS = {"proved": "#2e7d32", "refuted": "#c62828", "unknown": "#ef6c00"}


@dataclass(frozen=True, slots=True)
class ReportInputs:
    """What a run directory holds, by path relative to it.

    ``pictures`` maps a caption to an image (the map with RGVG and paths, snapshots);
    ``frames`` are hand-camera frames with detection boxes, captioned; ``video`` is an animated
    image or video of the run.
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


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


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


def _timeline(steps: Sequence[Mapping[str, Any]]) -> str:
    if not steps:
        return "<p>No steps.</p>"
    total = sum(max(float(s.get("sim_time", 0.0)), 0.0) for s in steps) or 1.0
    bars, rows = [], []
    t = 0.0
    for s in steps:
        dur = max(float(s.get("sim_time", 0.0)), 0.0)
        label = s["primitive"] + (f"({s['param']})" if s.get("param") else "")
        colour = _COLOURS.get(s["outcome"], "#555")
        width = max(100.0 * dur / total, 0.4)
        bars.append(f"<div class='bar' style='width:{width:.3f}%;background:{colour}' "
                    f"title='{_e(label)}: {_e(s['outcome'])}, {dur:.1f} s'></div>")
        failed = [c for c in s.get("monitor", []) if not c.get("passed", True)]
        monitor = "all passed" if not failed else "; ".join(
            f"{c['check']}: {c['message']}" for c in failed)
        rows.append(
            f"<tr><td>{s['i']}</td><td>{t:.1f}</td><td>{dur:.1f}</td><td>{s['row']}</td>"
            f"<td>{_e(label)}</td><td style='color:{colour};font-weight:bold'>{_e(s['outcome'])}"
            f"</td><td>{_e(s.get('next'))}</td><td>{_e(monitor)}</td>"
            f"<td>{_e(s.get('message', ''))}</td></tr>")
        t += dur
    legend = " ".join(f"<span style='color:{c}'>&#9632; {k}</span>" for k, c in _COLOURS.items())
    return (f"<div class='timeline'>{''.join(bars)}</div><p>{legend}</p>"
            "<table><tr><th>step</th><th>start [s]</th><th>duration [s]</th><th>row</th>"
            "<th>primitive</th><th>outcome</th><th>next</th><th>contract monitor</th>"
            "<th>message</th></tr>" + "".join(rows) + "</table>")


def _figures(items: Sequence[tuple[str, str]], css: str) -> str:
    return "".join(
        f"<figure class='{css}'><img src='{_e(path)}' alt='{_e(caption)}'>"
        f"<figcaption>{_e(caption)}</figcaption></figure>" for caption, path in items)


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
    video = ""
    if inputs.video:
        if inputs.video.endswith((".mp4", ".webm")):
            video = f"<video controls src='{_e(inputs.video)}' width='640'></video>"
        else:
            video = f"<img src='{_e(inputs.video)}' width='640' alt='the run'>"
    notes = "".join(f"<li>{_e(n)}</li>" for n in inputs.notes)
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>aprim run: {_e(head.get('mission'))} (seed {_e(head.get('seed'))})</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em; max-width: 1200px; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }}
td, th {{ border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }}
.timeline {{ display: flex; height: 28px; border: 1px solid #999; margin: 0.5em 0; }}
.bar {{ height: 100%; border-right: 1px solid #fff; }}
.trace {{ font-family: monospace; font-size: 0.85em; color: #444; margin-top: 3px; }}
figure {{ display: inline-block; margin: 0 1em 1em 0; }}
figure.pic img {{ max-width: 560px; border: 1px solid #ccc; }}
figure.frame img {{ width: 320px; border: 1px solid #ccc; }}
figcaption {{ font-size: 0.85em; color: #333; }}
</style></head><body>
<h1>{_e(head.get('mission'))}: <span style="color:{colour}">{_e(status.upper())}</span></h1>
<p>{_e(end.get('reason', ''))} &middot; {_e(end.get('steps', len(trace.steps)))} primitive runs
&middot; seed {_e(head.get('seed'))} &middot; backend {_e(head.get('backend'))} &middot; {verified}
&middot; aprim {_e(head.get('aprim_version', ''))}</p>
<ul>{notes}</ul>
<h2>Verdicts</h2>{_verdicts(inputs.check)}
<h2>Map</h2>{_figures(inputs.pictures, 'pic') or '<p>No pictures.</p>'}
<h2>Timeline</h2>{_timeline(trace.steps)}
<h2>Hand camera</h2>{_figures(inputs.frames, 'frame') or '<p>No frames.</p>'}
<h2>The run</h2>{video or '<p>No recording.</p>'}
</body></html>
"""
    out = root / "report.html"
    write_atomic(out, page)
    return out
