"""The transition table drawn as an SVG graph, with one run's path on it (for ``report.html``).

Rows are laid out in columns by their distance from START (breadth first over the OK, Fail and
exhausted edges), rows the search never reaches in a last column. Each row is a box
``<g class="row" id="row-<id>" data-row="<id>">`` showing its id, primitive and parameter; each
table edge is a path ``<path class="edge ok|fail|exhausted" id="edge-<src>-<dst>-<kind>">``:
OK green, Fail red dashed, exhausted purple dotted. The run is drawn on top: an edge the run
took is thicker, with ``×n``; a row it visited is shaded with ``n×``; a row where a primitive
failed has a red border, one where the executor re-planned a ``↻`` badge. The page's script
adds and removes the class ``current`` to show the step the scrubber is on.
"""

from __future__ import annotations

import html
import math
from collections import Counter, deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from spec.model import Mission, Row

__all__ = ["EDGE_KINDS", "GraphCounts", "counts_svg", "edge_id", "layout_rows", "step_counts",
           "table_svg"]

EDGE_KINDS = ("ok", "fail", "exhausted")
_W, _H = 112, 44          # a row's box
_DX, _DY = 150, 78        # column and lane pitch
_PAD = 26


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def edge_id(src: int, dst: int, kind: str) -> str:
    return f"edge-{src}-{dst}-{kind}"


def _successors(row: Row) -> list[tuple[str, int]]:
    out = [(kind, getattr(row, kind)) for kind in EDGE_KINDS]
    return [(k, d) for k, d in out if d is not None]


def layout_rows(mission: Mission) -> dict[int, tuple[int, int]]:
    """Row id → (column, lane): breadth first from START; unreachable rows last."""
    rows = {r.id: r for r in mission.rows}
    start = next((r.id for r in mission.rows if r.kind.value == "start"), mission.rows[0].id)
    depth = {start: 0}
    queue = deque([start])
    while queue:
        rid = queue.popleft()
        for _, dst in _successors(rows[rid]):
            if dst in rows and dst not in depth:
                depth[dst] = depth[rid] + 1
                queue.append(dst)
    last = max(depth.values(), default=0) + 1
    for r in mission.rows:
        depth.setdefault(r.id, last)
    lanes: Counter[int] = Counter()
    place = {}
    for rid in sorted(rows, key=lambda i: (depth[i], i)):
        place[rid] = (depth[rid], lanes[depth[rid]])
        lanes[depth[rid]] += 1
    return place


def _edge_path(a: tuple[float, float], b: tuple[float, float], kind: str, same: bool) -> str:
    (x1, y1), (x2, y2) = a, b
    if same:  # a self-loop over the box
        return (f"M{x1 - 16:.0f},{y1 - _H / 2:.0f} C{x1 - 30:.0f},{y1 - _H / 2 - 40:.0f} "
                f"{x1 + 30:.0f},{y1 - _H / 2 - 40:.0f} {x1 + 16:.0f},{y1 - _H / 2:.0f}")
    if x2 > x1:  # forward: right side to left side
        sx, ex = x1 + _W / 2, x2 - _W / 2
        bend = 0 if kind == "ok" else 10
        return (f"M{sx:.0f},{y1 + bend:.0f} C{sx + 40:.0f},{y1 + bend:.0f} "
                f"{ex - 40:.0f},{y2 + bend:.0f} {ex:.0f},{y2 + bend:.0f}")
    # backward or within a column: an arc under the boxes
    drop = 34 + 0.18 * abs(x1 - x2) + (12 if kind == "fail" else 0)
    low = max(y1, y2) + _H / 2
    return (f"M{x1:.0f},{y1 + _H / 2:.0f} C{x1:.0f},{low + drop:.0f} "
            f"{x2:.0f},{low + drop:.0f} {x2:.0f},{y2 + _H / 2:.0f}")


def _midpoint(d: str) -> tuple[float, float]:
    nums = [float(v) for v in d.replace("M", " ").replace("C", " ").replace(",", " ").split()]
    x0, y0, x1, y1, x2, y2, x3, y3 = nums
    return ((x0 + 3 * x1 + 3 * x2 + x3) / 8, (y0 + 3 * y1 + 3 * y2 + y3) / 8)


def step_counts(steps: Sequence[Mapping[str, Any]]) -> GraphCounts:
    """Visits, Fails, re-plans and edges taken, counted over trace step records."""
    taken: Counter[tuple[int, int, str]] = Counter()
    for s in steps:
        if s.get("next") is not None:
            kind = "exhausted" if s.get("exhausted") else str(s.get("outcome"))
            taken[(int(s["row"]), int(s["next"]), kind)] += 1
    return GraphCounts(Counter(int(s["row"]) for s in steps),
                       Counter(int(s["row"]) for s in steps if s.get("outcome") == "fail"),
                       Counter(int(s["row"]) for s in steps if s.get("replan")), taken)


@dataclass(frozen=True, slots=True)
class GraphCounts:
    """What is drawn on the table: per row visits, Fails and re-plans; per edge
    (source, target, kind) how often it was taken."""

    visits: Counter[int]
    fails: Counter[int]
    replans: Counter[int]
    taken: Counter[tuple[int, int, str]]


def table_svg(mission: Mission, steps: Sequence[Mapping[str, Any]]) -> str:
    """The table as an inline ``<svg>`` with ``steps`` (trace step records) drawn on it."""
    return counts_svg(mission, step_counts(steps))


def counts_svg(mission: Mission, counts: GraphCounts, what: str = "times",
               legend: str = "thick: taken ×n · n×: times visited · red border: a Fail · "
                             "↻: re-planned · orange: the current step") -> str:
    """The table as an inline ``<svg>`` with ``counts`` drawn on it; ``what`` names the unit
    in tooltips (``times`` for one run, ``runs`` for a campaign)."""
    place = layout_rows(mission)
    cols = max(c for c, _ in place.values()) + 1
    lanes = max(lane for _, lane in place.values()) + 1
    width = _PAD * 2 + (cols - 1) * _DX + _W
    height = _PAD * 2 + (lanes - 1) * _DY + _H + 90

    def centre(rid: int) -> tuple[float, float]:
        c, lane = place[rid]
        return (_PAD + _W / 2 + c * _DX, _PAD + 40 + _H / 2 + lane * _DY)

    visits, fails, replans, taken = counts.visits, counts.fails, counts.replans, counts.taken
    parts = [f"<svg xmlns='http://www.w3.org/2000/svg' class='table-graph' id='table-graph' "
             f"viewBox='0 0 {width} {height}' width='{width}' height='{height}' role='img' "
             f"aria-label='the transition table of {_e(mission.name)} with the run drawn on it'>",
             "<defs>"]
    for kind in EDGE_KINDS:
        parts.append(f"<marker id='arrow-{kind}' viewBox='0 0 10 10' refX='9' refY='5' "
                     f"markerWidth='9' markerHeight='9' markerUnits='userSpaceOnUse' orient='auto-start-reverse'>"
                     f"<path d='M0,0 L10,5 L0,10 z' class='arrowhead {kind}'/></marker>")
    parts.append("</defs>")
    rows = {r.id: r for r in mission.rows}
    for r in mission.rows:
        for kind, dst in _successors(r):
            if dst not in rows:
                continue
            d = _edge_path(centre(r.id), centre(dst), kind, r.id == dst)
            n = taken.get((r.id, dst, kind), 0)
            cls = f"edge {kind}" + (" taken" if n else "")
            width_px = 1.5 + min(1.0 + math.log2(n), 6.0) if n else 1.5
            parts.append(f"<path class='{cls}' id='{edge_id(r.id, dst, kind)}' d='{d}' "
                         f"style='stroke-width:{width_px:.1f}' marker-end='url(#arrow-{kind})'>"
                         f"<title>row {r.id} {kind} → row {dst}"
                         f"{f': taken {n}×' if n else ' (never taken)'}</title></path>")
            if n:
                mx, my = _midpoint(d)
                parts.append(f"<text class='edge-count {kind}' x='{mx:.0f}' y='{my - 4:.0f}'>"
                             f"×{n}</text>")
    for r in mission.rows:
        x, y = centre(r.id)
        classes = ["row", r.kind.value]
        if visits[r.id]:
            classes.append("visited")
        if fails[r.id]:
            classes.append("failed")
        label = r.primitive + (f"({r.param})" if r.param else "")
        small = label if len(label) <= 16 else label[:15] + "…"
        parts.append(
            f"<g class='{' '.join(classes)}' id='row-{r.id}' data-row='{r.id}' tabindex='0'>"
            f"<title>row {r.id} ({_e(label)}): visited {visits[r.id]} {what}, "
            f"{fails[r.id]} Fail(s)</title>"
            f"<rect x='{x - _W / 2:.0f}' y='{y - _H / 2:.0f}' width='{_W}' height='{_H}' rx='6'/>"
            f"<text class='rid' x='{x - _W / 2 + 6:.0f}' y='{y - 6:.0f}'>{r.id}</text>"
            f"<text class='prim' x='{x:.0f}' y='{y + 12:.0f}'>{_e(small)}</text>")
        if visits[r.id]:
            parts.append(f"<text class='visits' x='{x + _W / 2 - 5:.0f}' y='{y - 7:.0f}'>"
                         f"{visits[r.id]}×</text>")
        if replans[r.id]:
            parts.append(f"<text class='replan' x='{x - _W / 2 + 24:.0f}' y='{y - 5:.0f}'>"
                         f"↻{replans[r.id] if replans[r.id] > 1 else ''}</text>")
        parts.append("</g>")
    parts.append(f"<g class='legend' transform='translate({_PAD},{16})'>"
                 "<path class='edge ok' d='M0,0 h26'/><text x='32' y='4'>OK</text>"
                 "<path class='edge fail' d='M70,0 h26'/><text x='102' y='4'>Fail</text>"
                 "<path class='edge exhausted' d='M146,0 h26'/><text x='178' y='4'>"
                 "exhausted</text>"
                 f"<text x='260' y='4'>{_e(legend)}</text></g>")
    parts.append("</svg>")
    return "".join(parts)
