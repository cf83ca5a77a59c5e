"""Checking missions: z3 and explicit-state engines behind one Verdict type.

``check(mission)`` returns a :class:`CheckReport`; ``recheck(certificate)`` re-checks a
proof's certificate with a fresh solver; ``to_smtlib(mission)`` writes the obligations as
SMT-LIB2 Horn-clause scripts.
"""

from proofs.check import ENGINES, check, recheck, to_smtlib
from proofs.verdict import Certificate, CheckReport, Trace, TraceStep, Verdict, VerdictStatus

__all__ = [
    "Certificate",
    "CheckReport",
    "ENGINES",
    "VerdictStatus",
    "Trace",
    "TraceStep",
    "Verdict",
    "check",
    "recheck",
    "to_smtlib",
]
