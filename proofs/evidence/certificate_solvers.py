"""Running certificate scripts through z3 and cvc5, sharing one prelude per solver process.

A stand-alone certificate (:mod:`proofs.evidence.certificate_assembly`) is a prelude (the mission's
transition relation: the same text in every script of a mission) followed by a claim and
``(push 1) (assert F) (check-sat) (pop 1)`` blocks. :func:`run_batch` gives each solver the
prelude once, then every script's remainder inside one more push/pop, so the relation is
parsed once per solver rather than once per script; each answer is kept with its label.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import z3

__all__ = ["Chunk", "Job", "run_batch", "split_chunks"]


@dataclass(frozen=True, slots=True)
class Chunk:
    """A scope of a stand-alone script: its definitions, then (label, check block) pairs."""

    defs: str
    checks: tuple[tuple[str, str], ...]


@dataclass(frozen=True, slots=True)
class Job:
    """One script: its ``file``; ``body`` after the shared prelude (or the whole script when
    ``shared`` is False); ``labels`` names each check-sat in it, in order; ``chunks`` its
    scopes when known, so that a check already answered under the same definitions (the
    same invariant's inductiveness in another obligation's script) is not asked again."""

    file: str
    body: str
    labels: tuple[str, ...]
    shared: bool = True
    chunks: tuple[Chunk, ...] = ()


def split_chunks(body: str, start: str, check: str) -> tuple[Chunk, ...]:
    """The scopes of ``body``: each begins at a line starting with ``start``; its checks at
    lines starting with ``check`` (the layout :mod:`proofs.evidence.certificate_assembly` writes)."""
    out = []
    for part in body.split("\n" + start)[1:]:
        pieces = part.split("\n" + check)
        inner = pieces[0].split("\n", 1)[1] if "\n" in pieces[0] else ""
        defs = inner.removeprefix("(push 1)\n")
        checks = []
        for k, piece in enumerate(pieces[1:], 1):
            label, _, block = piece.partition("\n")
            block = block.strip()
            if k == len(pieces) - 1:
                block = block.removesuffix("(pop 1)").strip()  # the scope's own pop
            checks.append((label.split(": ", 1)[-1], block + "\n"))
        out.append(Chunk(defs.strip() + "\n", tuple(checks)))
    return tuple(out)


def _z3_eval(ctx: z3.Context, text: str) -> list[str]:
    try:
        out = z3.Z3_eval_smtlib2_string(ctx.ref(), text)
    except z3.Z3Exception as exc:
        return [f"error: {' '.join(str(exc).split())[:200]}"]
    return [line.strip() for line in str(out).splitlines() if line.strip()]


def _chunked(job: Job, run: Callable[[str], list[str]], seen: dict[tuple[str, str], str]
             ) -> list[str]:
    """The answers of ``job``'s checks, asking only those not answered under the same
    definitions before (one scope per chunk)."""
    answers: list[str] = []
    for chunk in job.chunks:
        todo = [(label, block) for label, block in chunk.checks
                if (chunk.defs, block) not in seen]
        if todo:
            got = run("(push 1)\n" + chunk.defs + "".join(b for _, b in todo) + "(pop 1)\n")
            if len(got) != len(todo):
                return got
            for (_, block), answer in zip(todo, got):
                seen[(chunk.defs, block)] = answer
        answers += [seen[(chunk.defs, block)] for _, block in chunk.checks]
    return answers


def _z3(prelude: str, jobs: Sequence[Job], timeout: float) -> list[list[str]]:
    opt = f"(set-option :timeout {max(1, int(timeout * 1000))})\n"
    shared = z3.Context()
    head = _z3_eval(shared, opt + prelude) if prelude else []
    seen: dict[tuple[str, str], str] = {}
    out = []
    for job in jobs:
        if not job.shared:
            out.append(_z3_eval(z3.Context(), opt + job.body))
        elif head:  # the prelude itself failed to load
            out.append(head)
        elif job.chunks:
            out.append(_chunked(job, lambda text: _z3_eval(shared, text), seen))
        else:
            out.append(_z3_eval(shared, "(push 1)\n" + job.body + "(pop 1)\n"))
    return out


def _cvc5_session(timeout: float) -> tuple[object, object]:
    import cvc5

    tm = cvc5.TermManager()
    solver = cvc5.Solver(tm)
    solver.setOption("incremental", "true")
    solver.setOption("tlimit-per", str(max(1, int(timeout * 1000))))
    return solver, None


def _cvc5_eval(solver: object, symbols: object, text: str) -> tuple[list[str], object]:
    import cvc5

    parser = cvc5.InputParser(solver) if symbols is None else cvc5.InputParser(solver, symbols)
    parser.setStringInput(cvc5.InputLanguage.SMT_LIB_2_6, text, "certificate")
    sm = parser.getSymbolManager()
    answers: list[str] = []
    try:
        while True:
            cmd = parser.nextCommand()
            if cmd.isNull():
                break
            got = str(cmd.invoke(solver, sm)).strip()
            if str(cmd).startswith("(check-sat"):
                answers.append(got)
            elif got.startswith("(error"):
                return [f"error: {got[:200]}"], sm
    except RuntimeError as exc:
        return [f"error: {' '.join(str(exc).split())[:200]}"], sm
    return answers, sm


def _cvc5(prelude: str, jobs: Sequence[Job], timeout: float) -> list[list[str]]:
    solver, symbols = _cvc5_session(timeout)
    head: list[str] = []
    if prelude:
        head, symbols = _cvc5_eval(solver, symbols, prelude)
    seen: dict[tuple[str, str], str] = {}
    out = []
    for job in jobs:
        if not job.shared:
            own, _ = _cvc5_session(timeout)
            out.append(_cvc5_eval(own, None, job.body)[0])
        elif head:
            out.append(head)
        elif job.chunks:
            out.append(_chunked(job, lambda text: _cvc5_eval(solver, symbols, text)[0], seen))
        else:
            out.append(_cvc5_eval(solver, symbols, "(push 1)\n" + job.body + "(pop 1)\n")[0])
    return out


def run_batch(solver: str, prelude: str, jobs: Sequence[Job], timeout: float
              ) -> list[tuple[str, str, str]]:
    """Every check of ``jobs`` that did not answer ``unsat``: (file, label, answer).

    Raises:
        ValueError: ``solver`` is neither z3 nor cvc5.
    """
    if solver == "z3":
        answers = _z3(prelude, jobs, timeout)
    elif solver == "cvc5":
        answers = _cvc5(prelude, jobs, timeout)
    else:
        raise ValueError(f"unknown solver {solver!r} (expected z3 or cvc5)")
    bad = []
    for job, got in zip(jobs, answers):
        if len(got) != len(job.labels):
            why = got[0] if got and got[0].startswith("error") else \
                f"{len(got)} answers for {len(job.labels)} checks"
            bad.append((job.file, "the script", why))
            continue
        bad += [(job.file, label, a) for label, a in zip(job.labels, got) if a != "unsat"]
    return bad
