"""The obligations of a mission's temporal properties and of its safe give-up.

* ``property:<name>`` for every entry of ``properties:``;
* ``giveup`` when the mission (or a GIVEUP row) states a ``giveup:`` condition: every GIVEUP
  state the *table* routes to — by an ok, fail or exhausted successor — satisfies it. It is the
  safety formula ``always ((row == g and outcome != giveup) implies condition_g)`` over the
  GIVEUP rows g, decided like any property. A primitive's own Give up (an emergency stop where
  the robot stands) is not part of it; where one can leave the condition false, the verdict
  carries a warning per row.

Each is decided on the product with the automaton of its negation (:mod:`proofs.
property_product`). A refutation is checked twice before it is reported — its trace must replay
on the reference semantics and violate the formula by direct evaluation on the lasso — and with
``validate`` a proof counts only once its certificate re-checks in a fresh z3 solver
(:mod:`proofs.evidence.property_certificates`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from proofs.engines.ltl_automaton import translate
from proofs.engines.ltl_lasso import holds_on_trace
from proofs.engines.property_product import Product, RunGraph
from proofs.evidence.property_certificates import certify
from proofs.evidence.traces import make_trace, replay
from proofs.verdict import Trace, Verdict, VerdictStatus
from spec import ltl
from spec.errors import Location
from spec.expr import INT, BoolOp, Compare, Const, EnumType, Expr, Value, Var, mentioned, render
from spec.model import Mission, Outcome, RowKind
from spec.properties import OUTCOME_VALUES, Property
from spec.semantics import Semantics

__all__ = ["GIVEUP_OBLIGATION", "RECHECKED", "Obligation", "certified", "check_properties",
           "giveup_formula", "obligations", "product_trace"]

GIVEUP_OBLIGATION = "giveup"
#: What :func:`proofs.check.check` adds to the message once the certificate re-checked.
RECHECKED = "; certificate re-checked by a fresh z3 solver"


def certified(checks: int, fair: bool) -> str:
    """The message's part about a certificate built but not yet re-checked."""
    kind = "a fairness ranking" if fair else "a ranking"
    return f"certificate built: {kind} in {checks} checks over the transition relation"


@dataclass(frozen=True, slots=True)
class Obligation:
    """One temporal obligation: its name, formula, whether fair runs only, where it was written."""

    name: str
    formula: ltl.Formula
    fair: bool
    loc: Location
    describe: str


def giveup_formula(mission: Mission) -> ltl.Formula | None:
    """The safe give-up as a formula, or None when no ``giveup:`` condition is stated."""
    parts: list[ltl.Formula] = []
    for row in mission.rows:
        if row.kind is not RowKind.GIVEUP:
            continue
        cond = row.giveup_condition or mission.giveup_condition
        if cond is None:
            continue
        routed: Expr = BoolOp("and", (
            Compare("==", Var("row"), Const(row.id, INT)),
            Compare("!=", Var("outcome"), Const("giveup", EnumType(OUTCOME_VALUES)))))
        parts.append(ltl.Always(ltl.implies(ltl.Atom(routed), ltl.Atom(cond.expr))))
    if not parts:
        return None
    out = parts[0]
    for p in parts[1:]:
        out = ltl.And(out, p)
    return out


def obligations(mission: Mission) -> tuple[Obligation, ...]:
    """The giveup obligation (if any) then every property, in file order."""
    out: list[Obligation] = []
    g = giveup_formula(mission)
    if g is not None:
        loc = mission.giveup_condition.loc if mission.giveup_condition else next(
            r.loc for r in mission.rows if r.giveup_condition is not None)
        out.append(Obligation(GIVEUP_OBLIGATION, g, False, loc,
                              "every give-up the table routes to satisfies its giveup condition"))
    for p in mission.properties:
        out.append(Obligation(f"property:{p.name}", p.formula, p.fair, p.loc, _describe(p)))
    return tuple(out)


def _describe(p: Property) -> str:
    kind = f" ({p.pattern})" if p.pattern else ""
    return f"property {p.name}{kind}: {p.expanded}"


def product_trace(product: Product, path: list[int], cycle: list[int]) -> Trace:
    """The counterexample as a trace of real mission states: a lasso, or a finite path that
    ends in a state where the run may stop (it stutters there forever). Stutter steps inside
    the path are dropped: they repeat a state without an outcome."""
    g = product.graph

    def squeeze(ids: list[int]) -> tuple[list[int], list[Outcome]]:
        out_ids, outs = [product.pairs[ids[0]][0]], []
        for a, b in zip(ids, ids[1:]):
            o = product.edge(a, b)
            if o is None:
                continue
            out_ids.append(product.pairs[b][0])
            outs.append(o)
        return out_ids, outs

    head, head_out = squeeze(path)
    loop_ids, loop_out = squeeze(cycle + [cycle[0]])
    if not loop_out:  # the cycle only stutters: a run that stops at the end of the path
        states = g.unfold(head)
        stuck = g.sem.stuck(states[-1])
        return make_trace(product.sem, states, head_out,
                          stuck=None if stuck is None else stuck.message)
    ids = head + loop_ids[1:-1]
    return make_trace(product.sem, g.unfold(ids), head_out + loop_out,
                      loop_start=len(head) - 1)


def _giveup_warnings(mission: Mission, sem: Semantics,
                     reached: set[tuple[int, tuple[Value, ...]]]) -> tuple[str, ...]:
    cond = mission.giveup_condition or mission.giveup.giveup_condition
    if cond is None:
        return ()
    out = []
    for row in mission.rows:
        if not row.can_give_up or row.terminal:
            continue
        for rid, values in sorted(reached, key=repr):
            if rid == row.id and not sem.holds(cond.expr, values):
                shown = ", ".join(f"{n} = {v}" for n, v in zip(sem.names, values))
                out.append(f"a Give up of row {row.id} {row.label} (an emergency stop) can leave "
                           f"the give-up condition '{render(cond.expr)}' false ({shown})")
                break
    return tuple(out)


def check_properties(mission: Mission, *, engine: str, timeout: float | None = None,
                     validate: bool = True, max_states: int = 2_000_000
                     ) -> tuple[Verdict, ...]:
    """One verdict per temporal obligation of ``mission`` (none when it states none).

    With the z3 engine (and ``validate``) a PROVED verdict carries a certificate that does
    not enumerate the product (:mod:`proofs.evidence.property_certificates`; on fair runs a fairness
    ranking), which :func:`proofs.check.check` re-checks in a fresh solver (and only then
    does the message say so: :data:`RECHECKED`).
    """
    obs = obligations(mission)
    if not obs:
        return ()
    deadline = None if timeout is None else time.perf_counter() + timeout
    sem = Semantics(mission)
    graphs: dict[bool, RunGraph | str] = {}

    def graph(quotient: bool) -> RunGraph | str:
        if quotient not in graphs:
            try:
                graphs[quotient] = RunGraph(mission, sem, quotient=quotient,
                                            max_states=max_states)
            except ValueError as exc:
                graphs[quotient] = str(exc)
        return graphs[quotient]

    verdicts: list[Verdict] = []
    cubes: dict[tuple[object, ...], str] = {}  # merged cubes, shared by the certificates
    for ob in obs:
        g = graph(not _reads_spent(ob.formula))
        verdicts.append(_decide(mission, g, ob, engine, deadline, validate, max_states, cubes))
    return tuple(verdicts)


def _reads_spent(f: ltl.Formula) -> bool:
    return any(n.startswith("spent__") for a in ltl.atoms(f) for n in mentioned(a.expr))


def _decide(mission: Mission, graph: RunGraph | str, ob: Obligation, engine: str,
            deadline: float | None, validate: bool, max_states: int,
            cubes: dict[tuple[object, ...], str]) -> Verdict:
    t0 = time.perf_counter()
    runs = "fair runs" if ob.fair else "all runs"
    if isinstance(graph, str):
        return Verdict(ob.name, VerdictStatus.UNKNOWN, f"{ob.describe}: not decided ({graph})", ob.loc,
                       engine, time.perf_counter() - t0)
    sem = graph.sem
    try:
        aut = translate(ltl.Not(ob.formula))
        product = Product(graph, aut, max_states=max_states)
        found = product.accepting_cycle(fair=ob.fair)
    except ValueError as exc:
        return Verdict(ob.name, VerdictStatus.UNKNOWN, f"{ob.describe}: not decided ({exc})", ob.loc,
                       engine, time.perf_counter() - t0)
    warnings: tuple[str, ...] = ()
    if ob.name == GIVEUP_OBLIGATION:
        reached = {(st.row, st.values) for st, _ in graph.labels}
        warnings = _giveup_warnings(mission, sem, reached)
    if found is not None:
        trace = product_trace(product, *found)
        shape = "a lasso" if trace.loop_start is not None else "a finite run"
        problem = replay(mission, trace, sem)
        if problem is None and holds_on_trace(mission, ob.formula, trace):
            problem = "the formula holds on it by direct evaluation"
        if problem is not None:
            return Verdict(ob.name, VerdictStatus.UNKNOWN,
                           f"{ob.describe}: the counterexample did not re-check ({problem})",
                           ob.loc, engine, time.perf_counter() - t0, warnings=warnings)
        return Verdict(ob.name, VerdictStatus.REFUTED,
                       f"{ob.describe}: violated on {runs} by {shape}: {trace.render()}",
                       ob.loc, engine, time.perf_counter() - t0, traces=(trace,),
                       warnings=warnings)
    if deadline is not None and time.perf_counter() > deadline:
        return Verdict(ob.name, VerdictStatus.UNKNOWN, f"{ob.describe}: past the timeout", ob.loc,
                       engine, time.perf_counter() - t0, warnings=warnings)
    message = f"{ob.describe}: holds on {runs} ({len(product.pairs)} product states)"
    if engine != "z3":
        return Verdict(ob.name, VerdictStatus.PROVED, message, ob.loc, engine,
                       time.perf_counter() - t0, warnings=warnings)
    cert, why = None, "not asked for"
    if validate:  # a fair-run obligation's certificate is a fairness ranking
        cert, why = certify(product, ob.formula, deadline, cubes, fair=ob.fair)
        if cert is None and deadline is not None and time.perf_counter() > deadline:
            return Verdict(ob.name, VerdictStatus.UNKNOWN, f"{message}; but the timeout ran out while "
                           "its certificate was being built, so it is not reported as proved",
                           ob.loc, engine, time.perf_counter() - t0, warnings=warnings)
    if cert is None:
        message += f"; proved by the explicit product search, no certificate ({why})"
    else:
        message += "; " + certified(len(cert.smtlib), ob.fair)
    return Verdict(ob.name, VerdictStatus.PROVED, message, ob.loc, engine, time.perf_counter() - t0,
                   certificate=cert, warnings=warnings)



