"""``campaign.html``: one page, offline, for a campaign written with ``aprim campaign --out``.

It shows the outcome counts, the GOAL rate with its 95 % interval beside the Markov chain's
prediction (when the campaign has one), the edge coverage drawn on the transition table
(:func:`reports.table_svg.counts_svg`: how many times each edge was taken, edges never
taken faint), each violation's shrunk schedule or fault list with the command that replays
it, and, for sim campaigns, every run with a link to its trace (and its report when kept).
Pure presentation over the campaign's JSON summary; it imports no simulator.
"""

from __future__ import annotations

import html
import json
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.trace import read_trace
from reports.table_svg import GraphCounts, counts_svg, step_counts
from spec.atomic_file import write_text_atomic
from spec.model import Mission

__all__ = ["CampaignRunLink", "abstract_edge_counts", "trace_counts", "write_campaign_report"]

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em 2em; max-width: 1500px; color: #222; }
table { border-collapse: collapse; margin: 0.4em 0 1em; font-size: 0.88em; }
td, th { border: 1px solid #ccc; padding: 2px 7px; text-align: left; vertical-align: top; }
code, pre { background: #f3f3f3; padding: 1px 4px; }
pre { white-space: pre-wrap; }
.rate { font-size: 1.3em; } .bar { display: inline-block; height: 14px; background: #2e7d32; }
.graph-box { border: 1px solid #ddd; } .graph-box svg { width: 100%; height: auto; }
svg.table-graph text { font-size: 12px; font-family: system-ui, sans-serif; }
svg.table-graph .row rect { fill: #f6f6f6; stroke: #777; stroke-width: 1.2; }
svg.table-graph .row.visited rect { fill: #dcecff; }
svg.table-graph .row.failed rect { stroke: #c62828; stroke-width: 2.5; }
svg.table-graph .row.goal rect { fill: #e3f5e1; } svg.table-graph .row.giveup rect { fill: #f3e5f5; }
svg.table-graph .rid { font-weight: bold; } svg.table-graph .prim { text-anchor: middle; }
svg.table-graph .visits { text-anchor: end; fill: #1565c0; font-weight: bold; }
svg.table-graph .replan { fill: #ef6c00; font-weight: bold; }
svg.table-graph .edge { fill: none; stroke-opacity: 0.8; }
svg.table-graph .edge.ok { stroke: #2e7d32; } svg.table-graph .edge.fail { stroke: #c62828;
  stroke-dasharray: 6 3; } svg.table-graph .edge.exhausted { stroke: #6a1b9a; stroke-dasharray: 2 3; }
svg.table-graph .edge:not(.taken) { stroke-opacity: 0.25; }
svg.table-graph .arrowhead.ok { fill: #2e7d32; } svg.table-graph .arrowhead.fail { fill: #c62828; }
svg.table-graph .arrowhead.exhausted { fill: #6a1b9a; }
svg.table-graph .edge-count { font-size: 11px; text-anchor: middle; font-weight: bold; }
svg.table-graph .edge-count.ok { fill: #2e7d32; } svg.table-graph .edge-count.fail { fill: #c62828; }
.goal { color: #2e7d32; } .giveup { color: #6a1b9a; } .bad { color: #c62828; font-weight: bold; }
"""


@dataclass(frozen=True, slots=True)
class CampaignRunLink:
    """One kept run of a sim campaign: where its trace (and report) are, relative to the page."""

    index: int
    trace: str
    report: str | None = None


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def abstract_edge_counts(summary: Mapping[str, Any]) -> GraphCounts:
    """Edge coverage of an abstract campaign (``edges``: how many runs took each edge)."""
    taken: Counter[tuple[int, int, str]] = Counter()
    visits: Counter[int] = Counter()
    fails: Counter[int] = Counter()
    for e in summary.get("edges", []):
        n = int(e["runs"])
        if n <= 0 or e.get("target") is None:
            continue
        taken[(int(e["row"]), int(e["target"]), str(e["kind"]))] += n
        visits[int(e["row"])] += n
        if e["kind"] == "fail":
            fails[int(e["row"])] += n
    return GraphCounts(visits, fails, Counter(), taken)


def trace_counts(root: Path, links: Sequence[CampaignRunLink]) -> GraphCounts:
    """Edge coverage of a sim campaign, counted over the traces it kept."""
    total = GraphCounts(Counter(), Counter(), Counter(), Counter())
    for link in links:
        c = step_counts(read_trace(root / link.trace).steps)
        total.visits.update(c.visits)
        total.fails.update(c.fails)
        total.replans.update(c.replans)
        total.taken.update(c.taken)
    return total


def _rate(summary: Mapping[str, Any]) -> str:
    lo, hi = summary.get("goal_rate_95", [0.0, 0.0])
    rate = float(summary.get("goal_rate", 0.0))
    pred = summary.get("predicted_goal_rate")
    pred_text = ("" if pred is None else
                 f" &middot; the Markov chain predicts <b>{float(pred):.3f}</b> from the "
                 "observed outcome rates" + (" (inside the interval)" if lo <= pred <= hi else
                                             " (<span class='bad'>outside the interval</span>)"))
    return (f"<p class='rate'>GOAL rate <b>{rate:.3f}</b> (95% interval {lo:.3f}–{hi:.3f})"
            f"{pred_text}</p><div><span class='bar' style='width:{400 * rate:.0f}px'></span>"
            "</div>")


def _outcomes(summary: Mapping[str, Any]) -> str:
    counts = summary.get("outcomes", {})
    total = sum(int(v) for v in counts.values()) or 1
    rows = "".join(f"<tr><td class='{_e(k)}'>{_e(k)}</td><td>{int(v)}</td>"
                   f"<td>{100 * int(v) / total:.1f}%</td></tr>"
                   for k, v in sorted(counts.items(), key=lambda kv: -int(kv[1])))
    return f"<table><tr><th>outcome</th><th>runs</th><th>share</th></tr>{rows}</table>"


def _violations(summary: Mapping[str, Any]) -> str:
    items = []
    for f in summary.get("failures", []) if summary.get("backend") != "sim" else []:
        row = f"row {f['row']}" if f.get("row") is not None else "the run"
        items.append(f"<li><span class='bad'>{_e(f.get('status', 'failure'))} "
                     f"{_e(f.get('check', ''))}</span> at {_e(row)} ({int(f.get('count', 1))} "
                     f"run(s), first run {_e(f.get('first_run', '?'))}): {_e(f.get('reason', ''))}"
                     f"<br>shrunk schedule ({_e(f.get('steps', '?'))} of "
                     f"{_e(f.get('original_steps', '?'))} steps): <code>"
                     f"{_e(f.get('schedule', ''))}</code><br>replay: <code>"
                     f"{_e(f.get('command', ''))}</code></li>")
    for s in summary.get("shrunk", []):
        items.append(f"<li><span class='bad'>{_e(' '.join(s['signature']))}</span> (run "
                     f"{s['run']}, seed {s['seed']}): {_e(s['reason'])}<br>shrunk to "
                     f"{len(s['keep'])} fault(s): <code>{_e(json.dumps(s['faults']))}</code>"
                     f"<br>replay: <code>{_e(s['command'])}</code></li>")
    return f"<ul>{''.join(items)}</ul>" if items else "<p>No violation found.</p>"


def _runs(summary: Mapping[str, Any], links: Sequence[CampaignRunLink]) -> str:
    by_index = {link.index: link for link in links}
    rows = []
    for r in summary.get("run_list", []):
        link = by_index.get(int(r["index"]))
        files = "" if link is None else (
            f"<a href='{_e(link.trace)}'>trace</a>"
            + (f" &middot; <a href='{_e(link.report)}'>report</a>" if link.report else ""))
        cls = "goal" if r["status"] == "goal" else ("giveup" if r["status"] == "giveup" else "bad")
        rows.append(f"<tr><td>{r['index']}</td><td>{r['seed']}</td><td class='{cls}'>"
                    f"{_e(r['status'])}</td><td>{_e(r.get('world', ''))}</td><td>{r['steps']}"
                    f"</td><td>{float(r['sim_seconds']):.1f}</td><td>{len(r['faults'])}</td>"
                    f"<td>{_e(r['reason'])}</td><td>{files}</td></tr>")
    if not rows:
        return ""
    return ("<h2>Runs</h2><table><tr><th>run</th><th>seed</th><th>status</th><th>world</th>"
            "<th>steps</th><th>simulated [s]</th><th>faults</th><th>reason</th><th>files</th>"
            "</tr>" + "".join(rows) + "</table>")


def write_campaign_report(out_dir: Path, summary: Mapping[str, Any], mission: Mission | None,
                          counts: GraphCounts | None,
                          links: Sequence[CampaignRunLink] = ()) -> Path:
    """Write ``out_dir/campaign.html`` (atomically) and return its path."""
    graph = (counts_svg(mission, counts, "steps", "thick: taken ×n over all runs · n×: "
                        "primitive runs of the row · red border: a row that failed")
             if mission is not None and counts is not None
             else "<p>No edge coverage.</p>")
    backend = summary.get("backend", "abstract")
    head = (f"{_e(summary.get('runs'))} runs &middot; seed {_e(summary.get('seed'))} &middot; "
            f"backend {_e(backend)} &middot; {_e(summary.get('workers', 1))} worker(s) &middot; "
            f"{float(summary.get('seconds', 0.0)):.1f} s wall")
    uncovered = summary.get("uncovered_edges") or []
    data = json.dumps(summary, allow_nan=False).replace("</", "<\\/")
    unc = (f"<p>Edges no run took: {_e(', '.join(uncovered))}</p>" if uncovered else "")
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>aprim campaign: {_e(summary.get('mission'))}</title>
<style>{_CSS}</style></head><body>
<h1>campaign {_e(summary.get('mission'))}</h1>
<p>{head}</p>
{_rate(summary)}
<h2>Outcomes</h2>{_outcomes(summary)}
<h2>Edge coverage on the table</h2>
<p>Thick: the edge was taken (&times;n: how often over all runs); faint: never taken.</p>
<div class="graph-box">{graph}</div>{unc}
<h2>Violations, shrunk</h2>{_violations(summary)}
{_runs(summary, links)}
<script type="application/json" id="campaign-data">{data}</script>
</body></html>
"""
    out = Path(out_dir) / "campaign.html"
    write_text_atomic(out, page)
    return out
