"""The style sheet and the script of ``report.html``, inlined so that the page needs nothing
from outside its folder.

The script reads the run from ``<script type="application/json" id="run-data">`` and moves
every view to the step the scrubber (``#scrub``) is on: the table graph's current row and edge,
the timeline marker, the robot on the map, the state panel and the video. Clicking a row of the
graph shows its contract and its runs; clicking a run, a timeline bar or a step in the state
panel moves the scrubber; playing the video moves the scrubber with it.
"""

from __future__ import annotations

__all__ = ["REPORT_CSS", "REPORT_JS"]

REPORT_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em 2em; max-width: 1500px; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin: 1.2em 0 0.4em; }
table { border-collapse: collapse; margin: 0.4em 0 1em; font-size: 0.88em; }
td, th { border: 1px solid #ccc; padding: 2px 7px; text-align: left; vertical-align: top; }
.trace { font-family: monospace; font-size: 0.85em; color: #444; margin-top: 3px; }
figure { display: inline-block; margin: 0 1em 1em 0; vertical-align: top; }
figure.frame img { height: 240px; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; color: #333; max-width: 420px; }
#scrubber { position: sticky; top: 0; background: #fff; z-index: 5; padding: 0.5em 0;
  border-bottom: 1px solid #ddd; display: flex; gap: 1em; align-items: center; }
#scrub { flex: 1; } #step-label { font-family: monospace; min-width: 32em; }
button { font-size: 1em; }
.views { display: flex; gap: 1.5em; flex-wrap: wrap; align-items: flex-start; }
.graph-box { flex: 1 1 900px; min-width: 600px; border: 1px solid #ddd; }
.graph-box svg { width: 100%; height: auto; display: block; }
svg.table-graph text { font-size: 12px; font-family: system-ui, sans-serif; }
svg.table-graph .row rect { fill: #f6f6f6; stroke: #777; stroke-width: 1.2; }
svg.table-graph .row.visited rect { fill: #dcecff; }
svg.table-graph .row.failed rect { stroke: #c62828; stroke-width: 2.5; }
svg.table-graph .row.goal rect { fill: #e3f5e1; } svg.table-graph .row.giveup rect { fill: #f3e5f5; }
svg.table-graph .row.current rect { stroke: #ff8f00; stroke-width: 5; }
svg.table-graph .row.selected rect { stroke-dasharray: 4 2; }
svg.table-graph .row { cursor: pointer; }
svg.table-graph .rid { font-weight: bold; } svg.table-graph .prim { text-anchor: middle; }
svg.table-graph .visits { text-anchor: end; fill: #1565c0; font-weight: bold; }
svg.table-graph .replan { fill: #ef6c00; font-weight: bold; }
svg.table-graph .edge { fill: none; stroke-opacity: 0.8; }
svg.table-graph .edge.ok { stroke: #2e7d32; } svg.table-graph .edge.fail { stroke: #c62828;
  stroke-dasharray: 6 3; } svg.table-graph .edge.exhausted { stroke: #6a1b9a; stroke-dasharray: 2 3; }
svg.table-graph .edge:not(.taken) { stroke-opacity: 0.35; }
svg.table-graph .edge.current { stroke: #ff8f00 !important; stroke-opacity: 1; }
svg.table-graph .arrowhead.ok { fill: #2e7d32; } svg.table-graph .arrowhead.fail { fill: #c62828; }
svg.table-graph .arrowhead.exhausted { fill: #6a1b9a; }
svg.table-graph .edge-count { font-size: 11px; text-anchor: middle; font-weight: bold; }
svg.table-graph .edge-count.ok { fill: #2e7d32; } svg.table-graph .edge-count.fail { fill: #c62828; }
#row-detail { flex: 0 0 300px; font-size: 0.85em; }
#row-detail h3 { margin-top: 0; }
#row-detail code { background: #f3f3f3; padding: 0 3px; }
#state-panel { width: 330px; font-size: 0.82em; }
.views > div { min-width: 0; }
#state-panel .changed { background: #fff3c4; font-weight: bold; }
.video-box video { width: 600px; max-width: 100%; border: 1px solid #ccc; }
.map-box { position: relative; display: inline-block; width: 420px; max-width: 100%; }
.map-box img { width: 100%; border: 1px solid #ccc; display: block; }
#map-robot { position: absolute; width: 18px; height: 18px; margin: -9px 0 0 -9px;
  border-radius: 50%; background: #ff8f00; border: 2px solid #000; pointer-events: none; }
#map-robot::after { content: ''; position: absolute; left: 7px; top: -14px; width: 3px;
  height: 16px; background: #000; transform-origin: 1px 23px; }
.video-box p { max-width: 600px; font-size: 0.85em; }
svg.timeline text { font-size: 11px; font-family: system-ui, sans-serif; }
svg.timeline .bar { cursor: pointer; stroke: #fff; stroke-width: 1; }
svg.timeline .bar.ok { fill: #2e7d32; } svg.timeline .bar.fail { fill: #c62828; }
svg.timeline .bar.giveup { fill: #6a1b9a; } svg.timeline .bar.none { fill: #777; }
svg.timeline .axis line { stroke: #555; } svg.timeline #time-marker { stroke: #ff8f00;
  stroke-width: 3; }
tr.current-step td { background: #fff3c4; }
.ok { color: #2e7d32; } .fail { color: #c62828; } .giveup { color: #6a1b9a; }
"""

REPORT_JS = r"""
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('run-data').textContent);
  const steps = D.steps;
  const scrub = document.getElementById('scrub');
  const video = document.getElementById('run-video');
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({'&': '&amp;', '<': '&lt;',
    '>': '&gt;', '"': '&quot;', "'": '&#39;'}[c]));
  const label = (s) => s.primitive + (s.param ? '(' + s.param + ')' : '');
  const rowById = {};
  D.rows.forEach((r) => { rowById[r.id] = r; });

  function planAt(k) {
    let plan = D.plan;
    for (let j = 0; j < k; j++) { if (steps[j].replan) plan = steps[j].replan; }
    return plan;
  }
  function frameFor(t) {
    const ft = D.timing.frame_times || [];
    if (!ft.length) return -1;
    let best = 0;
    for (let i = 0; i < ft.length; i++) {
      if (Math.abs(ft[i] - t) < Math.abs(ft[best] - t)) best = i;
    }
    return best;
  }
  function poseAt(t) {
    const ps = D.timing.poses || [];
    let p = null;
    for (let i = 0; i < ps.length; i++) { if (ps[i][0] <= t + 1e-6) p = ps[i]; else break; }
    return p;
  }
  function stateTable(s) {
    const rows = Object.keys(s.before).map((name) => {
      const b = s.before[name], a = s.after[name];
      const cls = JSON.stringify(a) !== JSON.stringify(b) ? " class='changed'" : '';
      return '<tr><td>' + esc(name) + '</td><td>' + esc(b) + '</td><td' + cls + '>' + esc(a) +
        '</td></tr>';
    }).join('');
    const budgets = Object.keys(s.spent_after).map((rid) => {
      const r = rowById[rid];
      const cap = r && r.retries !== null ? r.retries : '?';
      return '<tr><td>row ' + esc(rid) + ' (' + esc(r ? r.label : '?') + ')</td><td>' +
        esc(s.spent_before[rid]) + '</td><td>' + esc(s.spent_after[rid]) + ' of ' + esc(cap) +
        '</td></tr>';
    }).join('');
    const plan = planAt(s.i);
    const planText = plan && plan.rows ? plan.rows.map((r) => 'row ' + r).join(' → ') +
      (plan.probability !== undefined && plan.probability !== null ?
        ' (P = ' + Number(plan.probability).toFixed(3) + ')' : '') : 'none';
    const failed = (s.monitor || []).filter((c) => !c.passed);
    const monitor = failed.length ? failed.map((c) => esc(c.check + ': ' + c.message)).join('; ')
      : 'all ' + (s.monitor || []).length + ' checks passed';
    return '<p><b>step ' + s.i + '</b>: row ' + s.row + ' ' + esc(label(s)) + ' → <span class="' +
      esc(s.outcome) + '">' + esc(s.outcome) + '</span>' +
      (s.next !== null ? ', next row ' + s.next : '') + (s.exhausted ? ' (budget exhausted)' : '') +
      '<br>t = ' + s.t0.toFixed(1) + '–' + s.t1.toFixed(1) + ' s · ' + esc(s.message || '') + '</p>' +
      '<table><tr><th>variable</th><th>before</th><th>after</th></tr>' + rows + '</table>' +
      (budgets ? '<table><tr><th>budget</th><th>spent before</th><th>spent after</th></tr>' +
        budgets + '</table>' : '<p>No retry budgets.</p>') +
      '<p><b>plan in force</b>: <span id="plan-in-force">' + esc(planText) + '</span>' +
      (s.replan ? '<br><b>re-planned after this Fail</b>: ' +
        esc((s.replan.rows || []).map((r) => 'row ' + r).join(' → ')) : '') + '</p>' +
      '<p><b>contract monitor</b>: ' + monitor + '</p>';
  }
  function show(k, fromVideo) {
    k = Math.max(0, Math.min(steps.length - 1, k));
    const s = steps[k];
    scrub.value = k;
    document.getElementById('step-label').textContent = 'step ' + s.i + ' of ' +
      (steps.length - 1) + ' · row ' + s.row + ' (' + label(s) + ') · ' + s.outcome + ' · t = ' +
      s.t0.toFixed(1) + ' s';
    document.querySelectorAll('.current').forEach((e) => e.classList.remove('current'));
    const node = document.getElementById('row-' + s.row);
    if (node) node.classList.add('current');
    if (s.next !== null) {
      const kind = s.exhausted ? 'exhausted' : s.outcome;
      const edge = document.getElementById('edge-' + s.row + '-' + s.next + '-' + kind);
      if (edge) edge.classList.add('current');
    }
    const tr = document.getElementById('tl-row-' + k);
    if (tr) tr.classList.add('current');
    const mark = document.getElementById('time-marker');
    if (mark) {
      const x = D.tl.x0 + D.tl.scale * s.t0;
      mark.setAttribute('x1', x); mark.setAttribute('x2', x);
    }
    document.getElementById('state-panel').innerHTML = stateTable(s);
    document.getElementById('state-panel').dataset.step = String(s.i);
    const robot = document.getElementById('map-robot');
    const p = poseAt((s.t0 + s.t1) / 2);
    if (robot && p && D.timing.map) {
      const m = D.timing.map;
      robot.style.left = (100 * (p[1] - m.x0) * m.px_per_m / m.width) + '%';
      robot.style.top = (100 * (m.y1 - p[2]) * m.px_per_m / m.height) + '%';
      robot.style.transform = 'rotate(' + (90 - p[3] * 180 / Math.PI) + 'deg)';
      robot.style.display = 'block';
    }
    if (video && !fromVideo) {
      const f = frameFor((s.t0 + s.t1) / 2);
      if (f >= 0) {
        video.pause();
        video.currentTime = (f + 0.5) / D.timing.fps;
        video.dataset.frame = String(f);
      }
    }
  }
  function showRow(rid) {
    const r = rowById[rid];
    if (!r) return;
    document.querySelectorAll('.row.selected').forEach((e) => e.classList.remove('selected'));
    const node = document.getElementById('row-' + rid);
    if (node) node.classList.add('selected');
    const runs = steps.filter((s) => s.row === r.id);
    const succ = ['ok', 'fail', 'exhausted'].filter((k) => r[k] !== null)
      .map((k) => k + ' → row ' + r[k]).join(', ') || 'none (terminal)';
    const c = (name) => r[name] ? '<br>' + name + ': <code>' + esc(r[name]) + '</code>' : '';
    document.getElementById('row-detail').innerHTML = '<h3>row ' + r.id + ' (' + esc(r.label) +
      ')</h3><p>kind ' + esc(r.kind) + ' · ' + esc(succ) +
      (r.retries !== null ? ' · retries ' + r.retries : '') + c('pre') + c('post') +
      c('on_fail') + '</p><p><b>runs in this trace</b>: ' + (runs.length ? runs.map((s) =>
        '<a href="#" class="goto ' + esc(s.outcome) + '" data-step="' + s.i + '">step ' + s.i +
        ' ' + esc(s.outcome) + '</a>').join(', ') : 'none') + '</p>';
  }
  scrub.addEventListener('input', () => show(Number(scrub.value)));
  if (video) {  // playing the video moves the scrubber (and every view) along with it
    video.addEventListener('timeupdate', () => {
      if (video.paused || video.seeking) return;
      const ft = D.timing.frame_times || [];
      const f = Math.min(ft.length - 1, Math.floor(video.currentTime * D.timing.fps));
      if (f < 0) return;
      let k = 0;
      steps.forEach((s, j) => { if (s.t0 <= ft[f] + 1e-6 && s.t1 > s.t0) k = j; });
      if (k !== Number(scrub.value)) show(k, true);
    });
  }
  document.getElementById('prev-step').addEventListener('click', () => show(Number(scrub.value) - 1));
  document.getElementById('next-step').addEventListener('click', () => show(Number(scrub.value) + 1));
  document.addEventListener('keydown', (ev) => {
    if (ev.target === scrub) return;
    if (ev.key === 'ArrowRight') show(Number(scrub.value) + 1);
    if (ev.key === 'ArrowLeft') show(Number(scrub.value) - 1);
  });
  document.querySelectorAll('svg.table-graph .row').forEach((g) => {
    g.addEventListener('click', () => showRow(Number(g.dataset.row)));
  });
  document.body.addEventListener('click', (ev) => {
    const a = ev.target.closest('[data-step]');
    if (a && !a.classList.contains('row')) { ev.preventDefault(); show(Number(a.dataset.step)); }
  });
  window.aprimReport = { show: show, showRow: showRow };
  show(0);
  showRow(steps.length ? steps[0].row : 0);
})();
"""
