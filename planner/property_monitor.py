"""The run-time monitor of a mission's temporal obligations (its properties and safe give-up).

Online, by *formula progression*: after each state of the run every obligation is rewritten
into what the rest of the run must satisfy (``always p`` after a state where p holds is still
``always p``; ``p until q`` after a state with p and not q is still ``p until q``...). When the
rest becomes ``false`` no continuation can satisfy it: the prefix so far is a bad prefix, the
violation of a *safety part* of the property, and the run stops there with a located report.
Liveness parts cannot fail on a finite prefix; when the run ends (GOAL, GIVEUP) the rest is
judged on the last state repeated forever, as the checker judges a run that ends.

Abstract and MuJoCo runs go through the same :class:`planner.executor.Executor`, so both are
monitored alike.
"""

from __future__ import annotations

from dataclasses import dataclass

from proofs.engines.ltl_lasso import holds_on_lasso
from proofs.engines.property_check import obligations
from proofs.engines.property_product import run_env
from spec import ltl
from spec.errors import Location
from spec.expr import Value, evaluate
from spec.model import Mission, Outcome
from spec.semantics import Semantics, State

__all__ = ["PropertyMonitor", "PropertyViolation"]


@dataclass(frozen=True, slots=True)
class PropertyViolation:
    obligation: str  # property:<name> | giveup
    location: Location
    message: str     # one line: file:line:col: field: ...


def _and(a: ltl.Formula, b: ltl.Formula) -> ltl.Formula:
    if isinstance(a, ltl.Bool):
        return b if a.value else a
    if isinstance(b, ltl.Bool):
        return a if b.value else b
    return a if a == b else ltl.And(a, b)


def _or(a: ltl.Formula, b: ltl.Formula) -> ltl.Formula:
    if isinstance(a, ltl.Bool):
        return a if a.value else b
    if isinstance(b, ltl.Bool):
        return b if b.value else a
    return a if a == b else ltl.Or(a, b)


def progress(f: ltl.Formula, env: dict[str, Value]) -> ltl.Formula:
    """What the rest of the run must satisfy, given ``f`` now and the current state ``env``
    (``f`` in negation normal form)."""
    if isinstance(f, ltl.Bool):
        return f
    if isinstance(f, ltl.Atom):
        return ltl.Bool(bool(evaluate(f.expr, env)))
    if isinstance(f, ltl.Not):
        assert isinstance(f.arg, ltl.Atom)
        return ltl.Bool(not evaluate(f.arg.expr, env))
    if isinstance(f, ltl.And):
        return _and(progress(f.left, env), progress(f.right, env))
    if isinstance(f, ltl.Or):
        return _or(progress(f.left, env), progress(f.right, env))
    if isinstance(f, ltl.Next):
        return f.arg
    if isinstance(f, ltl.Until):
        return _or(progress(f.right, env), _and(progress(f.left, env), f))
    if isinstance(f, ltl.Release):
        return _and(progress(f.right, env), _or(progress(f.left, env), f))
    raise TypeError(f"not in normal form: {f!r}")  # pragma: no cover


class PropertyMonitor:
    """One run's monitor; :meth:`start`, then :meth:`step` per state, :meth:`finish` at the end.

    Each returns the first violation found, or None.
    """

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.sem = Semantics(mission)
        self.obligations = obligations(mission)
        self.rest: list[ltl.Formula] = []
        self.last: dict[str, Value] | None = None
        self.steps = 0

    @property
    def active(self) -> bool:
        return bool(self.obligations)

    def start(self, state: State) -> PropertyViolation | None:
        self.rest = [ltl.nnf(ob.formula) for ob in self.obligations]
        self.steps = 0
        return self._see(state, "none")

    def step(self, state: State, outcome: Outcome) -> PropertyViolation | None:
        self.steps += 1
        return self._see(state, outcome.value)

    def _see(self, state: State, outcome: str) -> PropertyViolation | None:
        env = run_env(self.sem, state, outcome)
        self.last = env
        for k in range(len(self.obligations)):
            if isinstance(self.rest[k], ltl.Bool) and self.rest[k] == ltl.Bool(True):
                continue
            self.rest[k] = progress(self.rest[k], env)
            if self.rest[k] == ltl.Bool(False):
                return self._violation(k, state, "violated by the run so far (a bad prefix "
                                                  "of its safety part)")
        return None

    def finish(self, state: State) -> PropertyViolation | None:
        """The run ended in ``state``: judge what is left on that state repeated forever."""
        if self.last is None:
            return None
        for k in range(len(self.obligations)):
            if not holds_on_lasso(self.rest[k], [self.last], 0):
                return self._violation(k, state, "violated by the run as it ended")
        return None

    def _violation(self, k: int, state: State, how: str) -> PropertyViolation:
        ob = self.obligations[k]
        row = self.mission.row(state.row)
        field = ob.name if ob.name == "giveup" else f"properties.{ob.name.split(':', 1)[1]}"
        text = (f"{ob.loc}: {field}: {how}: at step {self.steps}, row {row.id} {row.label}: "
                f"{ltl.render_ltl(ob.formula)}")
        return PropertyViolation(ob.name, ob.loc, text)
