"""Unsat cores named after contracts: which contracts a counterexample relies on.

A finite counterexample follows a row path with outcomes. Along that path, each piece of the
model is asserted under an assumption literal named after the contract it comes from
(``init``, ``rows[3].post``, ``rows[3].frame``, ``rows[4].restore``, ``rows[4].on_fail``,
``rows[2].ok_if``, ``rows[2].fail_if``, ``rows[5].giveup`` for "Give up changes nothing",
``rows[2].pre`` for "row 2 ran, so its precondition held"),
together with the *negation* of the violation at the last state. When that is unsat, no
choice of values along this path avoids the violation, and the (deletion-minimised) unsat
core says which contracts force it — e.g. ``rows[1].restore, rows[2].pre``: the Fail of row 1
restores a state in which row 2's precondition is false. When it is sat, the violation hangs
on a nondeterministic choice and there is no core to report.

In the style of z3's ``examples/python/mini_ic3.py``: ``check(assumptions)`` and
``unsat_core()``.
"""

from __future__ import annotations

from collections.abc import Sequence

import z3

from proofs.encoding import Encoding
from proofs.verdict import Trace
from spec.expr import Expr, mentioned
from spec.model import Mission, Outcome, RowKind

__all__ = ["contract_core"]


def contract_core(mission: Mission, enc: Encoding, trace: Trace, must_hold: Expr | None,
                  timeout: float | None = 5.0) -> tuple[str, ...]:
    """Contracts that force ``must_hold`` to fail at the last state of ``trace`` (see module
    docstring); ``()`` when they do not, for lassos, and when ``must_hold`` is None."""
    if must_hold is None or trace.loop_start is not None or not trace.steps:
        return ()
    ctx = enc.ctx
    solver = z3.Solver(ctx=ctx)
    solver.set("random_seed", 0)
    if timeout is not None:
        solver.set("timeout", max(1, int(timeout * 1000)))
    tracked: dict[str, z3.BoolRef] = {}
    parts: dict[str, list[z3.BoolRef]] = {}

    def add(name: str, formula: z3.BoolRef) -> None:
        parts.setdefault(name, []).append(formula)

    vecs = [enc.vector(f"@c{k}") for k in range(len(trace.steps))]
    for vec in vecs:
        solver.add(enc.bounds(vec))
    add("init", enc.initial(vecs[0]))
    names = enc.names
    for k, step in enumerate(trace.steps[:-1]):
        row = mission.row(step.row)
        v, w = vecs[k], vecs[k + 1]
        outcome = step.outcome
        assert outcome is not None
        tag = f"rows[{row.id}]"
        if row.pre is not None:  # the primitive ran, so its precondition held
            add(f"{tag}.pre", enc.holds(row.pre.expr, v))
        if outcome is Outcome.GIVEUP:
            add(f"{tag}.giveup", enc.conj([a == b for a, b in zip(w, v)]))
            continue
        guard = enc.own_guard(row, outcome, v)
        if not z3.is_true(guard):
            which = "ok_if" if outcome is Outcome.OK else (
                "fail_if" if row.fail_if is not None or row.kind is RowKind.ACTION else "ok_if")
            add(f"{tag}.{which}", guard)
        contract = (row.post if outcome is Outcome.OK else row.on_fail)
        expr = contract.expr if contract is not None else None
        changeable = set(names) if outcome is Outcome.OK else set(names) - enc.physical
        free = mentioned(expr) & changeable if expr is not None else set()
        for i, n in enumerate(names):
            if n in free:
                continue
            if outcome is Outcome.FAIL and n in enc.physical:
                add(f"{tag}.restore", w[i] == v[i])
            else:
                add(f"{tag}.frame", w[i] == v[i])
        if expr is not None:
            add(f"{tag}.{'post' if outcome is Outcome.OK else 'on_fail'}", enc.holds(expr, w, v))
    solver.add(enc.holds(must_hold, vecs[-1]))
    for name, fs in parts.items():
        lit = z3.Bool(name, ctx)
        tracked[name] = lit
        solver.add(z3.Implies(lit, enc.conj(fs)))
    if solver.check(*tracked.values()) != z3.unsat:
        return ()
    core = [str(x) for x in solver.unsat_core()]
    return tuple(sorted(_minimise(solver, tracked, core), key=_order))


def _minimise(solver: z3.Solver, tracked: dict[str, z3.BoolRef], core: Sequence[str]
              ) -> list[str]:
    """Drop every name the core does not need (deletion-based: the result is minimal)."""
    keep = list(core)
    for name in list(keep):
        trial = [n for n in keep if n != name]
        if solver.check(*[tracked[n] for n in trial]) == z3.unsat:
            keep = trial
    return keep


def _order(name: str) -> tuple[int, str]:
    if name.startswith("rows["):
        return int(name[5:name.index("]")]), name
    return -1, name
