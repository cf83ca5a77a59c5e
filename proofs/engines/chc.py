"""Solving a set of Horn clauses with Spacer, and reading back what it found.

``unsat`` (the query is unreachable) comes with an interpretation of every predicate: the
inductive invariant, turned into verification conditions by :func:`verification_conditions`.
``sat`` comes with the ground facts of the derivation (the states of a counterexample, in
order), read from Spacer's hyper-resolution proof.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import z3

from proofs.model.horn import Atom, Clause, spacer

__all__ = ["ChcResult", "instantiate", "solve", "verification_conditions"]

#: Seconds a Spacer query may run past its timeout before it is interrupted, then abandoned.
GRACE = 0.25
#: Attribute set on a z3 context whose Spacer query was abandoned (still running somewhere).
ABANDONED = "aprim_abandoned"


@dataclass(frozen=True)
class ChcResult:
    status: str  # "unsat" (query unreachable) | "sat" | "unknown"
    reason: str = ""
    interpretation: Mapping[str, z3.ExprRef] = field(default_factory=dict)
    facts: tuple[tuple[str, tuple[z3.ExprRef, ...]], ...] = ()


def solve(ctx: z3.Context, preds: Sequence[z3.FuncDeclRef], clauses: Sequence[Clause],
          variables: Sequence[z3.ExprRef], timeout: float | None) -> ChcResult:
    """Is some query clause (``head`` None) derivable? Facts/invariant as described above.

    With a ``timeout`` the query runs in a worker thread watched from here: Spacer does not
    always notice its own ``timeout`` (a 1,000-row exact query ran 200 s past a 3 s one), so
    at the deadline the context is interrupted, and a query that still has not stopped a
    moment later is abandoned: the answer is ``unknown`` and the context is marked so that
    no later query of this check touches it while the worker may still be running."""
    if getattr(ctx, ABANDONED, False):
        return ChcResult("unknown", "timeout: an earlier query of this check was abandoned")
    fp = spacer(ctx, timeout)
    bad = z3.Function("Bad", z3.BoolSort(ctx))
    for p in preds:
        fp.register_relation(p)
    fp.register_relation(bad)
    # Each rule is quantified over the variables it can use (not over every declared one:
    # with hundreds of budget counters that made adding the rules of a 1,000-row exact
    # system take minutes).
    base = [v for v in variables if not _is_counter(v)]
    stop = None if timeout is None else time.perf_counter() + timeout
    for k, cl in enumerate(clauses):
        if stop is not None and k % 64 == 0 and time.perf_counter() > stop:
            return ChcResult("unknown", f"timeout after {timeout:.3g} s while adding clauses")
        head = cl.head.term() if cl.head is not None else bad()
        body = ([cl.body.term()] if cl.body is not None else []) + [cl.constraint]
        used = list(base)
        for atom in (cl.body, cl.head):
            if atom is not None:
                used += [a for a in atom.args if _is_counter(a)]
        rule = z3.Implies(z3.And(*body), head) if len(body) > 1 else z3.Implies(body[0], head)
        fp.add_rule(z3.ForAll(list(dict.fromkeys(used)), rule) if used else rule, name=cl.name)
    got: dict[str, object] = {}

    def run() -> None:
        try:
            got["answer"] = fp.query(bad())
        except z3.Z3Exception as exc:  # pragma: no cover - z3 internal trouble
            got["error"] = exc
    if timeout is None:
        run()
    else:
        worker = threading.Thread(target=run, name="spacer", daemon=True)
        worker.start()
        worker.join(timeout + GRACE)
        if worker.is_alive():
            ctx.interrupt()
            worker.join(GRACE)
        if worker.is_alive():
            setattr(ctx, ABANDONED, True)
            return ChcResult("unknown", f"timeout: Spacer did not stop within {timeout:.3g} s "
                             "(query abandoned)")
    if "error" in got or "answer" not in got:
        return ChcResult("unknown", f"z3: {got.get('error', 'no answer')}")
    answer = got["answer"]
    if answer == z3.unsat:
        live = _derivable(clauses)
        false = z3.BoolVal(False, ctx)
        solution = _solution(fp.get_answer())
        interp = {}
        for p in preds:
            if p.name() not in live:
                interp[p.name()] = false
            elif p.name() in solution:
                interp[p.name()] = solution[p.name()]
            else:
                interp[p.name()] = fp.get_cover_delta(-1, p)
        return ChcResult("unsat", interpretation=interp)
    if answer == z3.sat:
        names = {p.name() for p in preds}
        return ChcResult("sat", facts=_facts(fp.get_answer(), names))
    return ChcResult("unknown", fp.reason_unknown() or "spacer gave up")


def _is_counter(v: z3.ExprRef) -> bool:
    """A budget counter constant of :class:`proofs.model.horn.HornSystem` (``spent<row>``)."""
    return bool(z3.is_const(v) and v.decl().name().startswith("spent"))


def _solution(answer: z3.ExprRef) -> dict[str, z3.ExprRef]:
    """Spacer's model ``And(P == phi, ForAll(xs, Q(xs) == psi), ...)`` as formulas whose
    ``Var(i)`` is the predicate's i-th argument (the convention of ``get_cover_delta``)."""
    out: dict[str, z3.ExprRef] = {}
    parts = answer.children() if z3.is_and(answer) else [answer]
    for part in parts:
        if z3.is_quantifier(part):
            body = part.body()
            if not z3.is_eq(body):
                continue
            lhs, rhs = body.arg(0), body.arg(1)
            args = lhs.children()
            if not all(z3.is_var(a) for a in args):
                continue
            n = part.num_vars()
            subst: list[z3.ExprRef] = [z3.Var(0, part.var_sort(0))] * n
            for k, a in enumerate(args):
                subst[z3.get_var_index(a)] = z3.Var(k, a.sort())
            out[lhs.decl().name()] = z3.substitute_vars(rhs, *subst)
        elif z3.is_eq(part) and z3.is_app(part.arg(0)) and part.arg(0).num_args() == 0:
            out[part.arg(0).decl().name()] = part.arg(1)
    return out


def _derivable(clauses: Sequence[Clause]) -> set[str]:
    """Predicates some chain of clauses from a fact can reach (the others are empty; Spacer
    leaves them at ``true``, which would not be inductive)."""
    uses: dict[str, list[Clause]] = {}
    todo: list[str] = []
    for cl in clauses:
        if cl.head is None:
            continue
        if z3.is_false(z3.simplify(cl.constraint)):
            continue
        if cl.body is None:
            todo.append(cl.head.pred.name())
        else:
            uses.setdefault(cl.body.pred.name(), []).append(cl)
    live: set[str] = set()
    while todo:
        name = todo.pop()
        if name in live:
            continue
        live.add(name)
        todo.extend(c.head.pred.name() for c in uses.get(name, ()) if c.head is not None)
    return live


def _facts(proof: z3.ExprRef, names: set[str]) -> tuple[tuple[str, tuple[z3.ExprRef, ...]], ...]:
    """Conclusions of the hyper-resolution steps, premises before conclusions."""
    out: list[tuple[str, tuple[z3.ExprRef, ...]]] = []
    stack: list[tuple[z3.ExprRef, bool]] = [(proof, False)]
    psort = proof.sort()
    while stack:
        node, expanded = stack.pop()
        if expanded:
            if node.decl().name() == "hyper-res":
                concl = node.arg(node.num_args() - 1)
                if z3.is_app(concl) and concl.decl().name() in names:
                    out.append((concl.decl().name(), tuple(concl.children())))
            continue
        stack.append((node, True))
        kids = [k for k in node.children() if k.sort() == psort]
        for kid in reversed(kids):
            stack.append((kid, False))
    return tuple(out)


def instantiate(interp: Mapping[str, z3.ExprRef], atom: Atom) -> z3.BoolRef:
    """The invariant of ``atom``'s predicate at ``atom``'s arguments."""
    formula = interp[atom.pred.name()]
    term = z3.substitute_vars(formula, *atom.args) if atom.args else formula
    assert isinstance(term, z3.BoolRef)
    return term


def verification_conditions(interp: Mapping[str, z3.ExprRef], clauses: Sequence[Clause]
                            ) -> list[tuple[str, z3.BoolRef]]:
    """For each clause, a formula that must be unsat: body_inv and constraint and not head_inv."""
    out: list[tuple[str, z3.BoolRef]] = []
    for cl in clauses:
        parts: list[z3.BoolRef] = []
        if cl.body is not None:
            parts.append(instantiate(interp, cl.body))
        parts.append(cl.constraint)
        if cl.head is not None:
            parts.append(z3.Not(instantiate(interp, cl.head)))
        out.append((cl.name, z3.And(*parts) if len(parts) > 1 else parts[0]))
    return out
