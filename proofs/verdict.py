"""What a check returns: one :class:`Verdict` per obligation, gathered in a :class:`CheckReport`.

Engines never raise for "the property fails" or "the solver gave up": those are verdicts with a
status. Counterexamples are :class:`Trace` objects, lassos when a cycle repeats forever.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from spec.errors import Location
from spec.expr import Value
from spec.model import Mission, Outcome

__all__ = ["Certificate", "CheckReport", "VerdictStatus", "Trace", "TraceStep", "Verdict"]


class VerdictStatus(str, Enum):
    PROVED = "proved"
    REFUTED = "refuted"
    UNKNOWN = "unknown"


@dataclass(frozen=True, slots=True)
class TraceStep:
    """A state of a counterexample and the outcome taken from it (None at the last state).

    ``spent`` lists the budgets spent so far (row id, retries used); unlisted ones are 0.
    """

    row: int
    label: str
    values: tuple[tuple[str, Value], ...]
    spent: tuple[tuple[int, int], ...] = ()
    outcome: Outcome | None = None


@dataclass(frozen=True, slots=True)
class Trace:
    """A path of the model from the initial state.

    ``loop_start`` is the index of the step the last step's outcome leads back to (a lasso that
    repeats forever); ``stuck`` says why the last state cannot go on.
    """

    steps: tuple[TraceStep, ...]
    loop_start: int | None = None
    stuck: str | None = None

    def render(self) -> str:
        """``0 START -ok-> 1 MOVE_TO(TARGET_POS) -fail-> 1 ... (repeats forever)``."""
        parts: list[str] = []
        for i, step in enumerate(self.steps):
            if i == self.loop_start:
                parts.append("[")
            parts.append(f"{step.row} {step.label}")
            if step.outcome is not None:
                parts.append(f"-{step.outcome.value}->")
        text = " ".join(parts)
        if self.loop_start is not None:
            first = self.steps[self.loop_start]
            text += f" {first.row} ...] (repeats forever)"
        if self.stuck:
            text += f" (stuck: {self.stuck})"
        return text

    @property
    def outcomes(self) -> tuple[Outcome, ...]:
        return tuple(s.outcome for s in self.steps if s.outcome is not None)


@dataclass(frozen=True, slots=True)
class Certificate:
    """Evidence for a PROVED verdict that a fresh solver re-checks without searching.

    ``smtlib`` holds self-contained SMT-LIB2 scripts; each must answer ``unsat`` (every one is
    the negation of a verification condition). ``notes`` explains the structural part of the
    argument (e.g. which budgeted edges were cut and why they run finitely often).
    """

    kind: str
    smtlib: tuple[str, ...]
    notes: tuple[str, ...] = ()
    #: The invariant the proof rests on, per row: an SMT-LIB2 term over the variables (by
    #: name) and the spent budgets of the row's SCC (``spent@<row>``); a stand-alone
    #: certificate (:mod:`proofs.evidence.certificate_assembly`) is built from it. Empty: none handed out.
    invariant: tuple[tuple[int, str], ...] = ()
    #: For termination: a ranking per row of a cycle the budgets do not cut, an SMT-LIB2 Int
    #: term over the variables that decreases along the cycle's edges between reachable states.
    ranking: tuple[tuple[int, str], ...] = ()


@dataclass(frozen=True, slots=True)
class Verdict:
    obligation: str  # well-formed | reachable | no-stuck | termination | goal | invariant:<name>
    status: VerdictStatus
    message: str
    location: Location
    engine: str
    seconds: float = 0.0
    traces: tuple[Trace, ...] = ()
    certificate: Certificate | None = None
    warnings: tuple[str, ...] = ()
    #: For a refutation: the contracts that force it along its trace (an unsat core whose
    #: assumptions are named after contracts, e.g. ``rows[1].restore``); empty when none.
    core: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class CheckReport:
    mission: Mission
    verdicts: tuple[Verdict, ...]
    engine: str
    seconds: float = 0.0
    warnings: tuple[str, ...] = field(default=())

    @property
    def all_proved(self) -> bool:
        return all(v.status is VerdictStatus.PROVED for v in self.verdicts)

    def failed(self) -> tuple[Verdict, ...]:
        return tuple(v for v in self.verdicts if v.status is not VerdictStatus.PROVED)

    def exit_code(self) -> int:
        """0 all proved, 1 something refuted, 3 something unknown (and nothing refuted)."""
        if any(v.status is VerdictStatus.REFUTED for v in self.verdicts):
            return 1
        if any(v.status is VerdictStatus.UNKNOWN for v in self.verdicts):
            return 3
        return 0
