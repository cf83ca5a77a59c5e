"""Certificates: verification conditions as self-contained SMT-LIB2 scripts, and re-checking.

Each script declares every constant it uses (``declare-fun``), asserts the *negation* of a
verification condition and ends in ``(check-sat)``; the certificate holds when every script is
``unsat``. Scripts are plain QF_LIA (booleans and integers, no z3 extensions), so any SMT
solver can re-check them; :func:`recheck` does so with a fresh z3 solver that has never seen
the search that produced the invariant.
"""

from __future__ import annotations

from collections.abc import Sequence

import z3

from proofs.verdict import Certificate

__all__ = ["recheck", "script", "scripts_for", "vacuous_script"]


def script(title: str, formulas: Sequence[z3.BoolRef], quantified: bool = False) -> str:
    """One SMT-LIB2 script asserting ``or(formulas)``: unsat iff every formula is unsat."""
    if not formulas:
        raise ValueError("a script needs at least one formula")
    ctx = formulas[0].ctx
    solver = z3.Solver(ctx=ctx)
    solver.add(formulas[0] if len(formulas) == 1 else z3.Or(*formulas))
    logic = "LIA" if quantified else "QF_LIA"
    safe = title.replace("\n", " ")
    return f"; {safe}\n(set-logic {logic})\n{solver.sexpr()}(check-sat)\n"


def vacuous_script(title: str) -> str:
    """The script of a proof with no verification condition left (every one simplified to
    false): a certificate always has at least one script, so an empty one is never valid."""
    safe = title.replace("\n", " ")
    return f"; {safe}: no verification condition is left\n(set-logic QF_LIA)\n(assert false)\n" \
        "(check-sat)\n"


def scripts_for(groups: Sequence[tuple[str, Sequence[z3.BoolRef]]],
                quantified: Sequence[tuple[str, Sequence[z3.BoolRef]]] = ()) -> tuple[str, ...]:
    """Scripts for QF groups, then for groups that need a quantifier (logic LIA)."""
    return tuple(script(title, fs) for title, fs in groups if fs) + tuple(
        script(title, fs, quantified=True) for title, fs in quantified if fs)


def recheck(certificate: Certificate, timeout: float | None = 60.0) -> bool:
    """True when every script of ``certificate`` is ``unsat`` for a fresh z3 solver (one new
    solver per script, in a context of its own); an empty certificate proves nothing."""
    if not certificate.smtlib:
        return False
    ctx = z3.Context()  # never the context of the search that found the invariant
    for text in certificate.smtlib:
        try:
            formulas = z3.parse_smt2_string(text, ctx=ctx)
        except z3.Z3Exception:
            return False
        # The plain SMT core first (no tactic preprocessing: half the cost on the many small
        # scripts of a big table); what it does not answer unsat goes to the default solver.
        if not any(_unsat(make(ctx), formulas, timeout)
                   for make in (_simple_solver, _default_solver)):
            return False
    return True


def _simple_solver(ctx: z3.Context) -> z3.Solver:
    return z3.SimpleSolver(ctx=ctx)


def _default_solver(ctx: z3.Context) -> z3.Solver:
    return z3.Solver(ctx=ctx)


def _unsat(solver: z3.Solver, formulas: z3.AstVector, timeout: float | None) -> bool:
    solver.set("random_seed", 0)
    if timeout is not None:
        solver.set("timeout", int(timeout * 1000))
    solver.add(formulas)
    return bool(solver.check() == z3.unsat)
