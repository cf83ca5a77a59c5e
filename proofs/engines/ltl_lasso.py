"""LTL evaluated directly on one ultimately periodic run (a lasso), without any automaton.

The independent judge of counterexamples: a REFUTED verdict's trace must be a path of the model
(:func:`proofs.evidence.traces.replay`) *and* violate the formula by this evaluation. Positions are
``0..n-1``; the successor of the last is ``loop_start`` (a finite run repeats its last state).
``until`` is a least fixpoint, ``release`` a greatest one, each reached in n rounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from proofs.verdict import Trace
from spec import ltl
from spec.expr import Value, evaluate
from spec.model import Mission, Outcome
from spec.properties import NO_PARAM, spent_name

__all__ = ["holds_on_lasso", "holds_on_trace", "trace_envs"]


def holds_on_lasso(f: ltl.Formula, envs: Sequence[Mapping[str, Value]], loop_start: int) -> bool:
    """Whether ``f`` holds at position 0 of the run ``envs[:loop_start] (envs[loop_start:])^ω``."""
    n = len(envs)
    if n == 0 or not 0 <= loop_start < n:
        raise ValueError("a lasso needs at least one state and a loop start inside it")
    nxt = [i + 1 for i in range(n - 1)] + [loop_start]
    memo: dict[ltl.Formula, list[bool]] = {}

    def val(g: ltl.Formula) -> list[bool]:
        got = memo.get(g)
        if got is not None:
            return got
        out: list[bool]
        if isinstance(g, ltl.Bool):
            out = [g.value] * n
        elif isinstance(g, ltl.Atom):
            out = [bool(evaluate(g.expr, e)) for e in envs]
        elif isinstance(g, ltl.Not):
            out = [not x for x in val(g.arg)]
        elif isinstance(g, ltl.And):
            a, b = val(g.left), val(g.right)
            out = [x and y for x, y in zip(a, b)]
        elif isinstance(g, ltl.Or):
            a, b = val(g.left), val(g.right)
            out = [x or y for x, y in zip(a, b)]
        elif isinstance(g, ltl.Next):
            a = val(g.arg)
            out = [a[nxt[i]] for i in range(n)]
        elif isinstance(g, ltl.Until):
            a, b = val(g.left), val(g.right)
            out = [False] * n
            for _ in range(n + 1):
                out = [b[i] or (a[i] and out[nxt[i]]) for i in range(n)]
        elif isinstance(g, ltl.Release):
            a, b = val(g.left), val(g.right)
            out = [True] * n
            for _ in range(n + 1):
                out = [b[i] and (a[i] or out[nxt[i]]) for i in range(n)]
        else:
            out = val(ltl.nnf(g))
        memo[g] = out
        return out

    return val(f)[0]


def trace_envs(mission: Mission, trace: Trace) -> list[dict[str, Value]]:
    """The variables and run atoms of every step of ``trace``."""
    out: list[dict[str, Value]] = []
    before: Outcome | None = None
    budgeted = [r.id for r in mission.rows if r.retries is not None]
    for i, step in enumerate(trace.steps):
        row = mission.row(step.row)
        spent = dict(step.spent)
        env: dict[str, Value] = {"row": step.row, "primitive": row.primitive,
                                 "param": row.param if row.param is not None else NO_PARAM,
                                 "outcome": "none" if i == 0 or before is None else before.value}
        for rid in budgeted:
            env[spent_name(rid)] = spent.get(rid, 0)
        env.update(step.values)
        out.append(env)
        before = step.outcome
    return out


def holds_on_trace(mission: Mission, f: ltl.Formula, trace: Trace) -> bool:
    """``f`` on the run ``trace`` stands for (a lasso, or a finite path repeating its end)."""
    envs = trace_envs(mission, trace)
    loop = trace.loop_start if trace.loop_start is not None else len(envs) - 1
    return holds_on_lasso(f, envs, loop)
