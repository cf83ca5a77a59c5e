"""Verified by default: a mission runs only when every obligation of its check is PROVED.

The checker is injected (``checker(mission) -> CheckReport``); the default is ``proofs.check``
(imported when first needed: the planner reads ``proofs`` only to refuse unproved missions). ``unverified=True`` skips the check and marks the run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from proofs.verdict import CheckReport
from spec.model import Mission

__all__ = ["Checker", "Verification", "default_checker", "verify"]

Checker = Callable[[Mission], CheckReport]


@dataclass(frozen=True, slots=True)
class Verification:
    """Whether runs may start; ``verified`` False with ``allowed`` True means --unverified."""

    allowed: bool
    verified: bool
    reason: str
    failed: tuple[str, ...] = ()   # obligations not PROVED
    exit_code: int = 0             # what the command line should exit with when refused

    @staticmethod
    def trusted(reason: str = "checked by the caller") -> Verification:
        return Verification(True, True, reason)


def default_checker() -> Checker:
    """``proofs.check`` (imported here, so that importing the planner does not load z3)."""
    from proofs import check

    return check


def verify(mission: Mission, *, checker: Checker | None = None, unverified: bool = False,
           report: CheckReport | None = None) -> Verification:
    """Decide whether ``mission`` may run; never raises for an unproved mission."""
    if unverified:
        return Verification(True, False, "run with --unverified: the check was skipped")
    if report is None:
        report = (checker or default_checker())(mission)
    if report.all_proved:
        return Verification(True, True, f"all {len(report.verdicts)} obligations proved "
                                        f"({report.engine})")
    bad = report.failed()
    first = bad[0]
    return Verification(
        False, False,
        f"not verified: obligation '{first.obligation}' is {first.status.value.upper()} at "
        f"{first.location}: {first.message}"
        + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else "")
        + "; run --unverified to execute anyway",
        tuple(v.obligation for v in bad),
        report.exit_code() or 1,
    )
