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

from collections.abc import Callable, Sequence
from functools import partial

import z3

from proofs.model.encoding import Encoding
from proofs.verdict import Trace
from spec.expr import Expr, mentioned
from spec.model import Mission, Outcome, Row, RowKind

__all__ = ["contract_core", "core_label"]


def contract_core(mission: Mission, enc: Encoding, trace: Trace, must_hold: Expr | None,
                  timeout: float | None = 5.0) -> tuple[str, ...]:
    """Contracts that force ``must_hold`` to fail at the last state of ``trace`` (see module
    docstring); ``()`` when they do not, for lassos, and when ``must_hold`` is None.

    Only the pieces connected to ``must_hold`` through shared (step, variable) pairs are given
    to the solver (a cone of influence): the others share no variable with it and the trace's
    own values satisfy them, so leaving them out changes neither the answer nor the core, and a
    1,000-step trace costs what its few relevant variables cost."""
    if must_hold is None or trace.loop_start is not None or not trace.steps:
        return ()
    # Suffix windows first (32 steps, doubling): with the window's first state left free
    # (bounds only), an unsat window is a core of the whole trace; on a 10,000-row table the
    # contracts that force a violation are near its end, and the whole trace's cone (a
    # variable's frame chain back to the start) costs seconds to build and solve.
    last = len(trace.steps) - 1
    window = WINDOW
    while True:
        lo = max(0, last - window)
        got = _core(mission, enc, trace, must_hold, timeout, lo)
        if got is not None or lo == 0:
            return got or ()
        window *= 2


#: Steps of the first suffix window :func:`contract_core` tries.
WINDOW = 32


def _core(mission: Mission, enc: Encoding, trace: Trace, must_hold: Expr,
          timeout: float | None, lo: int) -> tuple[str, ...] | None:
    """The minimised core of the pieces of steps ``lo..`` (``init`` only when ``lo`` is 0);
    None when they do not force the violation."""
    ctx = enc.ctx
    names = enc.names
    index = {n: i for i, n in enumerate(names)}
    vecs: dict[int, list[z3.ExprRef]] = {}

    def vec(k: int) -> list[z3.ExprRef]:
        got = vecs.get(k)
        if got is None:
            got = vecs[k] = enc.vector(f"@c{k}")
        return got

    # (name, the (step, variable) pairs it reads, how to build its formula)
    pieces: list[tuple[str, frozenset[tuple[int, int]], Callable[[], z3.BoolRef]]] = []

    def at(k: int, expr: Expr | None) -> frozenset[tuple[int, int]]:
        return frozenset() if expr is None else frozenset((k, index[n]) for n in mentioned(expr))

    init = [v.init for v in mission.variables]

    def initial(i: int) -> z3.BoolRef:
        return enc.conj([vec(0)[i] == enc.literal(i, init[i])])

    def same(k: int, i: int) -> z3.BoolRef:
        return enc.conj([vec(k + 1)[i] == vec(k)[i]])

    def holds(e: Expr, k: int, old: int | None) -> z3.BoolRef:
        return enc.holds(e, vec(k), None if old is None else vec(old))

    def guard(row: Row, outcome: Outcome, k: int) -> z3.BoolRef:
        return enc.own_guard(row, outcome, vec(k))
    if lo == 0:
        for i in range(len(names)):
            pieces.append(("init", frozenset({(0, i)}),
                           partial(initial, i)))
    for k, step in enumerate(trace.steps[:-1]):
        if k < lo:
            continue
        row = mission.row(step.row)
        outcome = step.outcome
        assert outcome is not None
        tag = f"rows[{row.id}]"
        if row.pre is not None:  # the primitive ran, so its precondition held
            pre = row.pre.expr
            pieces.append((f"{tag}.pre", at(k, pre), partial(holds, pre, k, None)))
        if outcome is Outcome.GIVEUP:
            for i in range(len(names)):
                pieces.append((f"{tag}.giveup", frozenset({(k, i), (k + 1, i)}),
                               partial(same, k, i)))
            continue
        reads = at(k, row.ok_if.expr if row.ok_if else None) | \
            at(k, row.fail_if.expr if row.fail_if else None)
        which = "ok_if" if outcome is Outcome.OK else (
            "fail_if" if row.fail_if is not None or row.kind is RowKind.ACTION else "ok_if")
        pieces.append((f"{tag}.{which}", reads,
                       partial(guard, row, outcome, k)))
        contract = (row.post if outcome is Outcome.OK else row.on_fail)
        expr = contract.expr if contract is not None else None
        changeable = set(names) if outcome is Outcome.OK else set(names) - enc.physical
        free = mentioned(expr) & changeable if expr is not None else set()
        for i, n in enumerate(names):
            if n in free:
                continue
            kind = "restore" if outcome is Outcome.FAIL and n in enc.physical else "frame"
            pieces.append((f"{tag}.{kind}", frozenset({(k, i), (k + 1, i)}),
                           partial(same, k, i)))
        if expr is not None:
            pieces.append((f"{tag}.{'post' if outcome is Outcome.OK else 'on_fail'}",
                           at(k, expr) | at(k + 1, expr),
                           partial(holds, expr, k + 1, k)))
    last = len(trace.steps) - 1
    keep = _cone(at(last, must_hold), [p[1] for p in pieces])
    solver = z3.Solver(ctx=ctx)
    solver.set("random_seed", 0)
    if timeout is not None:
        solver.set("timeout", max(1, int(timeout * 1000)))
    for k, i in sorted(keep):
        solver.add(enc.bound(i, vec(k)[i]))
    solver.add(enc.holds(must_hold, vec(last)))
    parts: dict[str, list[z3.BoolRef]] = {}
    for name, reads, build in pieces:
        # a piece that reads nothing is a constant the real trace satisfied: true
        if reads and reads <= keep:
            parts.setdefault(name, []).append(build())
    tracked: dict[str, z3.BoolRef] = {}
    for name, fs in parts.items():
        lit = z3.Bool(name, ctx)
        tracked[name] = lit
        solver.add(z3.Implies(lit, enc.conj(fs)))
    if solver.check(*tracked.values()) != z3.unsat:
        return None
    core = [x.decl().name() for x in solver.unsat_core()]  # str() pretty-prints: slow
    return tuple(sorted(_minimise(solver, tracked, core), key=_order))


def _cone(seed: frozenset[tuple[int, int]], reads: Sequence[frozenset[tuple[int, int]]]
          ) -> frozenset[tuple[int, int]]:
    """The (step, variable) pairs connected to ``seed`` by pieces that read several."""
    parent: dict[tuple[int, int], tuple[int, int]] = {}

    def find(x: tuple[int, int]) -> tuple[int, int]:
        root = x
        while parent.get(root, root) != root:
            root = parent[root]
        while parent.get(x, x) != root:
            parent[x], x = root, parent[x]
        return root
    for r in reads:
        items = list(r)
        for other in items[1:]:
            a, b = find(items[0]), find(other)
            if a != b:
                parent[b] = a
    roots = {find(x) for x in seed}
    everything = set(seed) | {x for r in reads for x in r}
    return frozenset(x for x in everything if find(x) in roots)


#: Solver calls spent shrinking a core (each drops one name or confirms it is needed).
MAX_MINIMISE = 48


def _minimise(solver: z3.Solver, tracked: dict[str, z3.BoolRef], core: Sequence[str]
              ) -> list[str]:
    """Drop every name the core does not need (deletion-based, each success replaced by the
    solver's new, often smaller core). Minimal when it ends within :data:`MAX_MINIMISE`
    calls; past that (a long trace whose frame conditions all matter) the core found so far,
    which is still a core."""
    keep = list(core)
    tried: set[str] = set()
    for _ in range(MAX_MINIMISE):
        name = next((n for n in keep if n not in tried), None)
        if name is None:
            break
        tried.add(name)
        trial = [n for n in keep if n != name]
        if solver.check(*[tracked[n] for n in trial]) == z3.unsat:
            smaller = {x.decl().name() for x in solver.unsat_core()}
            keep = [n for n in trial if n in smaller]
    return keep


def core_label(mission: Mission, name: str) -> str:
    """A core entry as people read it, naming the row by id and primitive like load errors do:
    ``rows[3].post`` → ``row 3 (APPROACH(TARGET)).post``; other names unchanged."""
    if not name.startswith("rows[") or "]" not in name:
        return name
    rid = int(name[5:name.index("]")])
    label = next((r.label for r in mission.rows if r.id == rid), None)
    rest = name[name.index("]") + 1:]
    return f"row {rid} ({label}){rest}" if label is not None else name


def _order(name: str) -> tuple[int, str]:
    if name.startswith("rows["):
        return int(name[5:name.index("]")]), name
    return -1, name
