"""Exports of a mission to other tools' languages: ``export(mission, to=...)``.

========  =============================================================  ======
``to``    what                                                           type
========  =============================================================  ======
promela   Promela for SPIN, LTL claims for termination and reachability  str
prism     PRISM language: a DTMC when the mission has rates on every      str
          action row (else the adversarial MDP)
mdp       the adversarial MDP even when rates are given                  str
smtlib    each obligation as SMT-LIB2 (HORN), joined by ``(reset)``      str
dot       Graphviz DOT of the table (counterexample highlighted)         str
png, svg  the DOT rendered by Graphviz                                   bytes
========  =============================================================  ======
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from spec.errors import SpecError
from spec.model import Mission

if TYPE_CHECKING:
    from proofs.analysis.rates import Rates
    from proofs.verdict import Trace

# The exporters are imported where a format is asked for, not with the package: the checker
# imports ``proofs.export.smtlib`` for ``check --out``, and the PRISM exporter's sparse
# matrices (SciPy) would otherwise cost every ``aprim check`` most of a second.

__all__ = ["FORMATS", "export"]

FORMATS = ("promela", "prism", "mdp", "smtlib", "dot", "png", "svg")


def _mission_rates(mission: Mission) -> Rates | None:
    """Rates when every action row has them (so the PRISM export can be a DTMC)."""
    from proofs.analysis.rates import Rates

    rates = Rates()
    try:
        for row in mission.rows:
            if not row.terminal:
                rates.weights(row)
    except SpecError:
        return None
    return rates


def export(mission: Mission, to: str, counterexample: Trace | None = None) -> bytes | str:
    """``mission`` in format ``to`` (see the table above); ``counterexample`` is drawn by
    ``dot``/``png``/``svg`` and ignored by the others.

    Raises:
        ValueError: unknown format, or a contract with too many new-value vectors to export.
        ToolMissing: ``png``/``svg`` without Graphviz.
        ToolFailed: Graphviz failed.
    """
    if to == "promela":
        from proofs.export.promela import to_promela
        return to_promela(mission)
    if to in ("prism", "mdp"):
        from proofs.export.prism import to_prism
        return to_prism(mission, _mission_rates(mission) if to == "prism" else None)
    if to == "smtlib":
        from proofs.export.smtlib import to_smtlib_text
        return to_smtlib_text(mission)
    if to == "dot":
        from proofs.export.dot import to_dot
        return to_dot(mission, counterexample)
    if to in ("png", "svg"):
        from proofs.export.picture import render_picture
        return render_picture(mission, to, counterexample)
    raise ValueError(f"unknown export format {to!r} (expected one of {', '.join(FORMATS)})")
