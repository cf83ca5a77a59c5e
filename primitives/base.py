"""The action-primitive base: a final driver over a few hooks, py_trees style.

A primitive owns the robot while it runs. The decision program calls :meth:`ActionPrimitive.run`
and nothing else; ``run`` drives the hooks and guarantees the seed's three endings:

* ``start(call)`` — take the parameter and the knowledge the decision program hands over.
* ``step()`` — one control tick; returns a :class:`Status` (RUNNING until it ends).
* ``monitor()`` — watch for structural surprises after each running tick (an obstacle on the
  path, no book where the model says); RUNNING means "carry on", FAIL aborts, GIVEUP stops.
* ``restore()`` — after a Fail, bring the robot back to the state it started in; returning
  ``Status.GIVEUP`` instead of None says it could not, and the run ends in Give up.
* ``terminate(outcome)`` — always called once, last of the motion hooks, with how the run
  ended (after ``restore``; also with GIVEUP when a hook raised, before the error goes on):
  the place to stop all motion on a Give up, py_trees' ``terminate(new_status)``.

A hook that returns something other than a :class:`Status` is a :class:`TypeError`, never a
silent conversion. The base knows nothing about MuJoCo or any robot; subclasses get their robot
through their constructor.

Example::

    class Wait(ActionPrimitive):
        def start(self, call: Call) -> None:
            self.left = 3
        def step(self) -> Status:
            self.left -= 1
            return Status.SUCCESS if self.left == 0 else Status.RUNNING
        def restore(self) -> None:
            pass

    Wait().run(Call(row=1, primitive="WAIT")).outcome  # Outcome.OK
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import final

from spec.expr import Value
from spec.model import Outcome

__all__ = ["DEFAULT_MAX_TICKS", "ActionPrimitive", "Call", "PrimitiveResult", "Status"]

#: A primitive that is still RUNNING after this many ticks gives up (all motion stops).
DEFAULT_MAX_TICKS = 1_000_000


class Status(str, Enum):
    """What one tick (or the monitor) says."""

    RUNNING = "running"
    SUCCESS = "success"
    FAIL = "fail"
    GIVEUP = "giveup"


_OUTCOME = {Status.SUCCESS: Outcome.OK, Status.FAIL: Outcome.FAIL, Status.GIVEUP: Outcome.GIVEUP}


@dataclass(frozen=True, slots=True)
class Call:
    """One invocation: which table row, the primitive and its parameter, what is known.

    ``knowledge`` holds the decision program's knowledge variables at the start (e.g. how many
    shelves are left), so CHANGE(TARGET) can pick the next shelf.
    """

    row: int
    primitive: str
    param: str | None = None
    knowledge: Mapping[str, Value] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class PrimitiveResult:
    """How the primitive ended, and what it learned.

    ``knowledge`` holds new values of knowledge variables (a SEARCH that found the book reports
    ``located = true``); physical variables are never reported here — the decision program
    abstracts those from the world itself.
    """

    outcome: Outcome
    ticks: int = 0
    message: str = ""
    knowledge: Mapping[str, Value] = field(default_factory=dict)
    restored: bool = False
    sim_time: float = 0.0


class ActionPrimitive(ABC):
    """Abstract base of every primitive; subclasses implement the hooks, never ``run``."""

    max_ticks: int = DEFAULT_MAX_TICKS

    @final
    def run(self, call: Call) -> PrimitiveResult:
        """Drive the primitive to Success, Fail (after restoring) or Give up."""
        if type(call) is not Call and not isinstance(call, Call):
            raise TypeError(f"run() takes a Call, not {type(call).__name__}")
        try:
            status, ticks, message, restored = self.__drive(call)
        except BaseException:
            self.terminate(Outcome.GIVEUP)  # a broken hook: all motion stops, the error goes on
            raise
        outcome = _OUTCOME[status]
        self.terminate(outcome)
        knowledge = self.learned()
        if type(knowledge) is not dict and not isinstance(knowledge, Mapping):
            raise TypeError(f"learned() must return a mapping, not {type(knowledge).__name__}")
        sim_time = self.elapsed()
        if type(sim_time) is not float and (not isinstance(sim_time, (int, float))
                                            or isinstance(sim_time, bool)):
            raise TypeError(f"elapsed() must return seconds, not {type(sim_time).__name__}")
        return PrimitiveResult(outcome, ticks, message or self.feedback(),
                               knowledge, restored, float(sim_time))

    def __drive(self, call: Call) -> tuple[Status, int, str, bool]:
        """start, the tick loop with the monitor, and restore after a Fail."""
        self.start(call)
        ticks = 0
        message = ""
        while True:
            ticks += 1
            status = self.step()
            if type(status) is not Status:
                _expect_status(status, "step")
            if status is not Status.RUNNING:
                break
            surprise = self.monitor()
            if type(surprise) is not Status or surprise is Status.SUCCESS:
                _expect_status(surprise, "monitor")
            if surprise is not Status.RUNNING:
                status = surprise
                message = self.feedback() or f"monitor: {surprise.value}"
                break
            if ticks >= self.max_ticks:
                status = Status.GIVEUP
                message = f"still running after {ticks} ticks"
                break
        restored = False
        if status is Status.FAIL:
            back = self.restore()
            if back is Status.GIVEUP:  # could not return: all motion stopped, the run gives up
                status = Status.GIVEUP
                message = self.feedback() or "restore failed: giving up"
            elif back is not None:
                raise TypeError(f"restore() must return None or Status.GIVEUP, not {back!r}")
            else:
                restored = True
        return status, ticks, message, restored

    # ------------------------------------------------------------ hooks

    @abstractmethod
    def start(self, call: Call) -> None:
        """Take the parameter and knowledge; no motion yet."""

    @abstractmethod
    def step(self) -> Status:
        """One control tick."""

    def monitor(self) -> Status:
        """Structural surprise watch after a RUNNING tick (default: none)."""
        return Status.RUNNING

    @abstractmethod
    def restore(self) -> Status | None:
        """After a Fail: return the robot to the state it started in.

        Return None when it is back. A primitive that cannot get back (the way is blocked too,
        a timeout) stops all motion and returns :attr:`Status.GIVEUP`: the run then ends in
        Give up, not Fail, since a Fail promises the start state.
        """

    def terminate(self, outcome: Outcome) -> None:
        """The run has ended in ``outcome`` (after any restore): stop what must stop. On
        GIVEUP all motion stops (the seed's third ending). Default: nothing to do."""
        return None

    def learned(self) -> Mapping[str, Value]:
        """Knowledge variables this run established (default: nothing)."""
        return {}

    def feedback(self) -> str:
        """A one-line message on the current state (for traces)."""
        return ""

    def elapsed(self) -> float:
        """Simulated (or real) seconds this run took (default: 0)."""
        return 0.0


def _expect_status(value: object, hook: str) -> None:
    if not isinstance(value, Status):
        raise TypeError(f"{hook}() must return a Status, not {value!r}")
    if hook == "monitor" and value is Status.SUCCESS:
        raise TypeError("monitor() may return RUNNING, FAIL or GIVEUP, not SUCCESS")
