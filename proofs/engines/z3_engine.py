"""The z3 engine: structure first, z3 for what it cannot decide; certificates, replayed traces.

When the counter-free value graph of the mission is small enough to build
(:data:`MAX_VALUE_NODES`), obligations are decided on it (:mod:`proofs.engines.compositional`):
proofs come with per-row invariants and ranking functions that a fresh solver re-checks,
refutations are graph paths replayed on the semantics, and z3's exact queries (Spacer with
SCC-local budget counters, liveness-to-safety) decide what budgets make the graph unsure of.
Otherwise every obligation goes through Spacer symbolically: safety and reachability in
:mod:`proofs.engines.safety`, termination in :mod:`proofs.engines.termination`.
``timeout`` bounds the whole check: every query gets what is left of it, and once it has run
out the obligations not yet decided are UNKNOWN.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import z3

from proofs import obligations as ob
from proofs.engines.bmc import follow_rows, row_path
from proofs.engines.compositional import ValueChecker
from proofs.engines.cores import contract_core, core_label
from proofs.engines.safety import SafetyChecker, SafetyResult
from proofs.engines.termination import CycleResult, TerminationChecker
from proofs.evidence.certificates import vacuous_script
from proofs.model.encoding import Encoding
from proofs.model.horn import HornSystem
from proofs.model.smt_text import neg
from proofs.model.structure import RowGraph
from proofs.model.valuesets import Images, ValueGraph
from proofs.verdict import Certificate, Trace, Verdict, VerdictStatus
from spec.expr import Expr
from spec.gc_pause import gc_paused
from spec.model import Mission, Row, RowKind
from spec.semantics import EnumerationLimit, Semantics

__all__ = ["Z3Result", "check_z3"]

ENGINE = "z3"
MAX_COVER_QUERIES = 8
#: Largest counter-free value graph (row x values nodes) built before going symbolic.
MAX_VALUE_NODES = 300_000


@dataclass(frozen=True, slots=True)
class Z3Result:
    verdicts: tuple[Verdict, ...]
    warnings: tuple[str, ...]


class _Clock:
    """One time budget for the whole check; ``elapsed`` is per obligation (for reports)."""

    def __init__(self, timeout: float | None) -> None:
        self.timeout = timeout
        self.start = time.perf_counter()
        self.deadline = None if timeout is None else self.start + timeout

    def restart(self) -> None:
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def remaining(self) -> float | None:
        if self.deadline is None:
            return None
        return max(0.001, self.deadline - time.perf_counter())

    def expired(self) -> bool:
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def reason(self) -> str:
        return f"timeout: the whole check's {self.timeout:g} s ran out before this obligation"


def check_z3(mission: Mission, *, timeout: float | None = None) -> Z3Result:
    """Every obligation of ``mission`` but the temporal properties (see the module)."""
    with gc_paused():  # millions of long-lived acyclic objects on large tables
        return _check_z3(mission, timeout)


def _check_z3(mission: Mission, timeout: float | None) -> Z3Result:
    clock = _Clock(timeout)
    enc = Encoding(mission)
    graph = RowGraph(mission)
    sem = Semantics(mission)
    safety = SafetyChecker(mission, enc, graph, sem, clock.remaining)
    verdicts = [ob.well_formed(mission, ENGINE)]
    traces_seen: list[Trace] = []

    def safety_verdict(name: str, res: SafetyResult, good: str, bad: str,
                       must_hold: Expr | None = None) -> Verdict:
        if res.holds is True:
            return ob.verdict(mission, name, ENGINE, VerdictStatus.PROVED, good, clock.elapsed(),
                              certificate=res.certificate)
        if res.holds is False and res.trace is not None:
            traces_seen.append(res.trace)
            trace = res.trace
            if name == ob.NO_STUCK and trace.stuck and trace.stuck.startswith("precondition"):
                pre = mission.row(trace.steps[-1].row).pre
                must_hold = pre.expr if pre is not None else None
            core = contract_core(mission, enc, trace, must_hold, clock.remaining())
            if core:
                bad += f"; forced by {', '.join(core_label(mission, c) for c in core)}"
            v = ob.verdict(mission, name, ENGINE, VerdictStatus.REFUTED, bad, clock.elapsed(),
                           (trace,))
            return replace(v, core=core)
        return ob.unknown(mission, name, ENGINE, res.reason, clock.elapsed())

    goals = [r for r in mission.rows if r.kind is RowKind.GOAL]
    nonterminal = [r for r in mission.rows if not r.terminal]
    deadline = clock.deadline
    images = Images(mission)
    vg: ValueGraph | None
    try:
        vg = ValueGraph(mission, images, max_nodes=MAX_VALUE_NODES, deadline=deadline)
    except EnumerationLimit:  # too many candidates to enumerate: go symbolic
        vg = None
    vc = ValueChecker(safety, vg, max_nodes=MAX_VALUE_NODES, deadline=deadline) \
        if vg is not None and vg.complete else None
    if vg is not None and vg.timed_out:
        reason = (f"timeout after {timeout:g} s while exploring the counter-free value graph "
                  f"({len(vg.nodes)} nodes so far)")
        verdicts += [ob.unknown(mission, name, ENGINE, reason, clock.elapsed())
                     for name in ob.obligation_names(mission)[1:]]
        return Z3Result(tuple(verdicts), ())

    if clock.expired():
        return _out_of_time(mission, verdicts, clock)
    clock.restart()
    reach = vc.reach(goals) if vc is not None else safety.reach(goals)
    if reach.holds is True and reach.trace is not None:
        traces_seen.append(reach.trace)
        verdicts.append(ob.verdict(
            mission, ob.REACHABLE, ENGINE, VerdictStatus.PROVED,
            f"GOAL is reachable in {len(reach.trace.steps) - 1} steps (nominal plan below)",
            clock.elapsed(), (reach.trace,)))
    elif reach.holds is False:
        verdicts.append(ob.verdict(mission, ob.REACHABLE, ENGINE, VerdictStatus.REFUTED,
                                   "no run reaches a GOAL row", clock.elapsed(),
                                   certificate=reach.certificate))
    else:
        verdicts.append(ob.unknown(mission, ob.REACHABLE, ENGINE, reach.reason, clock.elapsed()))

    if clock.expired():
        return _out_of_time(mission, verdicts, clock)
    clock.restart()
    if vc is not None:
        stuck = vc.check(lambda g, i: i in g.stuck_nodes, vc.stuck_text, safety.stuck, nonterminal,
                         "no-stuck", safety.stuck_lemmas, stuck=True)
    else:
        stuck = safety.check(safety.stuck, nonterminal, "no-stuck", safety.stuck_lemmas())
    stuck_msg = stuck.trace.stuck if stuck.trace is not None and stuck.trace.stuck else ""
    verdicts.append(safety_verdict(ob.NO_STUCK, stuck, "no reachable state is stuck",
                                   stuck_msg))

    if clock.expired():
        return _out_of_time(mission, verdicts, clock)
    clock.restart()
    verdicts.append(_termination(mission, graph, safety, vc, stuck, clock, traces_seen))

    if clock.expired():
        return _out_of_time(mission, verdicts, clock)
    clock.restart()
    if mission.goal is None:
        verdicts.append(ob.verdict(mission, ob.GOAL, ENGINE, VerdictStatus.PROVED,
                                   "no goal condition to check", 0.0))
    else:
        goal = mission.goal

        def not_goal(hs: HornSystem, row: Row) -> z3.BoolRef:
            return z3.Not(enc.holds(goal.expr, enc.cur))
        if vc is not None:
            text = neg(vc.certs.text.expr(goal.expr))
            res = vc.check(lambda g, i: not images.holds(goal.expr, g.nodes[i][1]),
                           lambda row: text, not_goal, goals, "goal")
        else:
            res = safety.check(not_goal, goals, "goal")
        verdicts.append(safety_verdict(ob.GOAL, res,
                                       f"{goal} holds at every reachable GOAL",
                                       f"a run reaches GOAL where {goal} is false",
                                       goal.expr))
    for inv in mission.invariants:
        if clock.expired():
            return _out_of_time(mission, verdicts, clock)
        clock.restart()
        contract = inv.contract

        def violated(hs: HornSystem, row: Row, expr: Expr = contract.expr) -> z3.BoolRef:
            return z3.Not(enc.holds(expr, enc.cur))
        if vc is not None:
            inv_text = neg(vc.certs.text.expr(contract.expr))

            def inv_bad(row: Row, text: str = inv_text) -> str:
                return text

            def inv_node(g: ValueGraph, i: int, expr: Expr = contract.expr) -> bool:
                return not images.holds(expr, g.nodes[i][1])
            res = vc.check(inv_node, inv_bad, violated, list(mission.rows),
                           ob.invariant_name(inv.name))
        else:
            res = safety.check(violated, list(mission.rows), ob.invariant_name(inv.name))
        verdicts.append(safety_verdict(ob.invariant_name(inv.name), res,
                                       f"{contract} holds in every reachable state",
                                       f"a reachable state violates {contract}",
                                       contract.expr))
    if clock.expired():
        return _out_of_time(mission, verdicts, clock)
    clock.restart()
    if vc is not None:
        warnings = tuple(f"row {r} {mission.row(r).label} is unreachable"
                         for r in vc.unreachable_rows())
    else:
        warnings = _unreachable(mission, graph, safety, traces_seen)
    return Z3Result(tuple(verdicts), warnings)


def _out_of_time(mission: Mission, verdicts: list[Verdict], clock: _Clock) -> Z3Result:
    """The verdicts so far, and UNKNOWN for every obligation the timeout left undecided."""
    done = {v.obligation for v in verdicts}
    rest = [ob.unknown(mission, name, ENGINE, clock.reason())
            for name in ob.obligation_names(mission) if name not in done]
    return Z3Result(tuple(verdicts + rest), ())


def _termination(mission: Mission, graph: RowGraph, safety: SafetyChecker,
                 vc: ValueChecker | None, stuck: SafetyResult, clock: _Clock,
                 traces_seen: list[Trace]) -> Verdict:
    checker = TerminationChecker(safety)
    results: list[CycleResult] = []
    extra: tuple[str, ...] = ()
    components = graph.suffix_components()
    if vc is not None:
        results, extra = vc.termination(checker, components)
    else:
        for rows, edges in components:
            results += checker.component(rows, edges)
    unknown_reason = ""
    for res in results:
        if res.infinite is None and not unknown_reason:
            unknown_reason = f"rows {list(res.rows)}: {res.reason}"
    lassos = tuple(t for r in results if r.infinite for t in r.lassos)
    traces_seen.extend(lassos)
    stuck_traces = (stuck.trace,) if stuck.holds is False and stuck.trace is not None else ()
    if stuck_traces or lassos:
        parts = []
        if stuck_traces:
            parts.append("a run gets stuck")
        if lassos:
            parts.append(f"{len(lassos)} cycle(s) can repeat forever")
        return ob.verdict(mission, ob.TERMINATION, ENGINE, VerdictStatus.REFUTED, "; ".join(parts),
                          clock.elapsed(), stuck_traces + lassos)
    if stuck.holds is None:
        return ob.unknown(mission, ob.TERMINATION, ENGINE,
                          f"no-stuck undecided: {stuck.reason}", clock.elapsed())
    if unknown_reason:
        return ob.unknown(mission, ob.TERMINATION, ENGINE, unknown_reason, clock.elapsed())
    cut = graph.cut_edges()
    notes = [
        "every infinite run eventually stays in a nontrivial SCC of the suffix graph "
        "(ok, unbudgeted fail and exhausted edges): budgeted Fail edges run at most "
        "'retries' times each",
        "cut budgeted edges: " + (", ".join(str(e) for e in cut) or "none"),
    ]
    scripts: list[str] = list(stuck.certificate.smtlib) if stuck.certificate else []
    for r in results:
        how = "its value graph is acyclic (ranking function)" if r.tier == 0 \
            else f"tier {r.tier}"
        notes.append(f"suffix SCC rows {list(r.rows)}: no cycle ({how})")
        scripts.extend(r.scripts)
    scripts.extend(extra)
    if not results:
        notes.append("the suffix graph has no reachable cycle")
    if not scripts:
        scripts.append(vacuous_script("termination"))
    cert = Certificate("termination", tuple(scripts), tuple(notes),
                       ranking=vc.certs.ranking_claims() if vc is not None else ())
    return ob.verdict(mission, ob.TERMINATION, ENGINE, VerdictStatus.PROVED,
                      "every run ends in GOAL or GIVEUP", clock.elapsed(), certificate=cert)


def _unreachable(mission: Mission, graph: RowGraph, safety: SafetyChecker,
                 traces: list[Trace]) -> tuple[str, ...]:
    """Rows no run reaches: structurally, or proved by the approximation (sound, may miss
    rows that only budgets make unreachable)."""
    seen = {s.row for t in traces for s in t.steps}
    unreachable = {r.id for r in mission.rows if r.id not in graph.reachable}
    todo = [r for r in mission.rows if r.id in graph.reachable and r.id not in seen]
    for row in list(todo):
        if row.id in seen:
            continue
        path = row_path(graph, {row.id})
        trace = None if path is None else follow_rows(mission, safety.enc, safety.sem, path,
                                                      safety.deadline())
        if trace is not None:
            seen |= {s.row for s in trace.steps}
    todo = [r for r in todo if r.id not in seen]
    hs = safety.system(False)
    for _ in range(MAX_COVER_QUERIES):
        if not todo:
            break
        res, _clauses = safety.run(hs, lambda h, row: safety.enc.true(), todo)
        if res.status == "unsat":
            unreachable |= {r.id for r in todo}
            break
        if res.status != "sat":
            break
        hit = {int(name[1:]) for name, _args in res.facts if name.startswith("R")}
        todo = [r for r in todo if r.id not in hit]
    return tuple(f"row {r.id} {r.label} is unreachable" for r in mission.rows
                 if r.id in unreachable)
