"""The public checker API: :func:`check`, :func:`recheck`, :func:`to_smtlib`.

>>> from spec.loader import load_mission
>>> report = check(load_mission("spec/missions/book_fetch.yaml"))
>>> report.all_proved
True
"""

from __future__ import annotations

import time
from dataclasses import replace

from proofs.engines.explicit import check_explicit
from proofs.engines.property_check import RECHECKED, check_properties
from proofs.engines.z3_engine import check_z3
from proofs.evidence.certificates import recheck as _recheck
from proofs.evidence.property_certificates import KIND as PROPERTY_KIND
from proofs.export.smtlib import obligation_scripts
from proofs.verdict import Certificate, CheckReport, Verdict, VerdictStatus
from spec.model import Mission

__all__ = ["ENGINES", "check", "recheck", "to_smtlib"]

ENGINES = ("z3", "explicit")
#: Certificate scripts re-checked between two looks at the whole check's deadline.
RECHECK_BATCH = 16


def check(mission: Mission, *, engine: str = "z3", timeout: float | None = None,
          validate: bool = True) -> CheckReport:
    """Decide every obligation of ``mission``; ``timeout`` is seconds for the whole check
    (search and certificate re-checks): past it, what is not yet decided is UNKNOWN.

    With the z3 engine and ``validate`` (the default), every PROVED verdict's certificate is
    re-checked by a fresh z3 solver before it is reported: a proof found on the finite value
    graph counts only once z3 has confirmed its inductive invariant (or ranking function)
    against the contracts. A certificate that does not re-check turns the verdict UNKNOWN.

    Property outcomes are verdicts, never exceptions.

    Raises:
        ValueError: ``engine`` is not one of :data:`ENGINES`, or ``timeout`` is not positive.
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r} (expected one of {', '.join(ENGINES)})")
    if timeout is not None and not timeout > 0:
        raise ValueError("timeout must be a positive number of seconds")
    t0 = time.perf_counter()
    if engine == "z3":
        z = check_z3(mission, timeout=timeout)
        verdicts, warnings = z.verdicts, z.warnings
        left = None if timeout is None else max(0.001, timeout - (time.perf_counter() - t0))
        verdicts += check_properties(mission, engine="z3", timeout=left,  # issue 14
                                     validate=validate)
        if validate:
            deadline = None if timeout is None else t0 + timeout
            confirmed: set[str] = set()  # scripts shared by several certificates: solved once
            verdicts = tuple(_validated(v, deadline, confirmed) for v in verdicts)
    else:
        e = check_explicit(mission, timeout=timeout)
        verdicts, warnings = e.verdicts, e.warnings
        verdicts += check_properties(mission, engine="explicit", timeout=timeout)  # issue 14
    return CheckReport(mission, verdicts, engine, time.perf_counter() - t0, warnings)


def _validated(verdict: Verdict, deadline: float | None = None,
               confirmed: set[str] | None = None) -> Verdict:
    """``verdict`` once its certificate re-checks (else UNKNOWN). ``confirmed``: the scripts
    already found unsat in this check (the value invariant's inductiveness scripts are shared
    by every safety certificate); the same text is not solved again."""
    if verdict.status is not VerdictStatus.PROVED or verdict.certificate is None:
        return verdict
    cert = verdict.certificate
    done = confirmed if confirmed is not None else set()
    todo = tuple(s for s in dict.fromkeys(cert.smtlib) if s not in done)
    t0 = time.perf_counter()
    if deadline is not None and t0 >= deadline:
        return replace(verdict, status=VerdictStatus.UNKNOWN,
                       message=f"{verdict.message}; but the timeout ran out before its "
                       "certificate was re-checked, so it is not reported as proved")
    ok = bool(cert.smtlib)
    for k in range(0, len(todo), RECHECK_BATCH):  # the deadline is watched between batches
        batch = todo[k:k + RECHECK_BATCH]
        now = time.perf_counter()
        if deadline is not None and now >= deadline:
            return replace(verdict, status=VerdictStatus.UNKNOWN, seconds=verdict.seconds + now - t0,
                           message=f"{verdict.message}; but the timeout ran out while its "
                           "certificate was being re-checked, so it is not reported as proved")
        left = 60.0 if deadline is None else max(0.001, deadline - now)
        if not _recheck(replace(cert, smtlib=batch), timeout=left):
            ok = False
            break
        done.update(batch)
    spent = verdict.seconds + time.perf_counter() - t0
    if ok:
        if cert.kind == PROPERTY_KIND:  # its message said it was built, not re-checked
            return replace(verdict, seconds=spent, message=verdict.message + RECHECKED)
        return replace(verdict, seconds=spent)
    return replace(verdict, status=VerdictStatus.UNKNOWN, seconds=spent,
                   message=f"{verdict.message}; but its certificate did not re-check in a fresh "
                   "z3 solver, so it is not reported as proved")


def recheck(certificate: Certificate) -> bool:
    """Whether every script of ``certificate`` is unsat for a fresh solver."""
    return _recheck(certificate)


def to_smtlib(mission: Mission, deadline: float | None = None) -> dict[str, str]:
    """Obligation name -> an SMT-LIB2 script (HORN logic) stating it, for ``--out DIR``; past
    ``deadline`` (``time.perf_counter()``) :class:`~proofs.export.smtlib.ExportTimedOut`."""
    return obligation_scripts(mission, deadline)
