"""primitives.base.ActionPrimitive: the final driver, the hooks, TypeErrors for bad returns."""

from __future__ import annotations

import pytest

from primitives.base import ActionPrimitive, Call, Status
from spec.model import Outcome


class Scripted(ActionPrimitive):
    """Plays back a list of step statuses; the monitor may report a surprise at a tick."""

    def __init__(self, steps: list[object], surprise_at: int = -1,
                 surprise: object = Status.FAIL) -> None:
        self.script, self.surprise_at, self.surprise = steps, surprise_at, surprise
        self.restored = 0
        self.tick = 0
        self.param: str | None = None

    def start(self, call: Call) -> None:
        self.tick = 0
        self.param = call.param

    def step(self) -> Status:
        value = self.script[min(self.tick, len(self.script) - 1)]
        self.tick += 1
        return value  # type: ignore[return-value]

    def monitor(self) -> Status:
        return self.surprise if self.tick == self.surprise_at else Status.RUNNING  # type: ignore

    def restore(self) -> None:
        self.restored += 1

    def learned(self) -> dict[str, object]:
        return {"located": True}  # type: ignore[dict-item]


CALL = Call(row=2, primitive="SEARCH", param="TARGET")


def test_success_after_running_ticks() -> None:
    p = Scripted([Status.RUNNING, Status.RUNNING, Status.SUCCESS])
    r = p.run(CALL)
    assert r.outcome is Outcome.OK and r.ticks == 3 and not r.restored
    assert p.param == "TARGET" and dict(r.knowledge) == {"located": True}


def test_fail_restores() -> None:
    p = Scripted([Status.RUNNING, Status.FAIL])
    r = p.run(CALL)
    assert r.outcome is Outcome.FAIL and r.restored and p.restored == 1


def test_giveup_does_not_restore() -> None:
    p = Scripted([Status.GIVEUP])
    r = p.run(CALL)
    assert r.outcome is Outcome.GIVEUP and p.restored == 0


def test_monitor_surprise_aborts_and_restores() -> None:
    p = Scripted([Status.RUNNING] * 10, surprise_at=2)
    r = p.run(CALL)
    assert r.outcome is Outcome.FAIL and r.ticks == 2 and p.restored == 1
    assert "monitor" in r.message


def test_max_ticks_gives_up() -> None:
    p = Scripted([Status.RUNNING])
    p.max_ticks = 5
    r = p.run(CALL)
    assert r.outcome is Outcome.GIVEUP and r.ticks == 5 and "5 ticks" in r.message


@pytest.mark.parametrize("bad", [True, "success", None, Outcome.OK, 1])
def test_wrong_step_return_is_type_error(bad: object) -> None:
    with pytest.raises(TypeError, match="step"):
        Scripted([bad]).run(CALL)


def test_monitor_may_not_report_success() -> None:
    with pytest.raises(TypeError, match="monitor"):
        Scripted([Status.RUNNING], surprise_at=1, surprise=Status.SUCCESS).run(CALL)


def test_run_needs_a_call() -> None:
    with pytest.raises(TypeError, match="Call"):
        Scripted([Status.SUCCESS]).run("MOVE_TO")  # type: ignore[arg-type]


def test_a_primitive_without_restore_cannot_be_built() -> None:
    # start, step and restore are the hooks every primitive must write: a primitive that
    # forgets restore (the seed's "Fail returns to the start state") is refused when built,
    # naming the hook, not when its first Fail comes
    class NoRestore(ActionPrimitive):
        def start(self, call: Call) -> None:
            pass

        def step(self) -> Status:
            return Status.FAIL

    with pytest.raises(TypeError, match="restore"):
        NoRestore()  # type: ignore[abstract]

    class Minimal(NoRestore):  # the control: the three hooks are enough, the rest default
        def restore(self) -> None:
            pass

    r = Minimal().run(CALL)
    assert r.outcome is Outcome.FAIL and r.restored and r.ticks == 1
    assert r.knowledge == {} and r.sim_time == 0.0 and r.message == ""


class CannotReturn(Scripted):
    """A primitive whose restore reports that it could not get back."""

    def __init__(self, steps: list[object], back: object) -> None:
        super().__init__(steps)
        self.back = back

    def restore(self) -> Status | None:  # type: ignore[override]
        self.restored += 1
        return self.back  # type: ignore[return-value]


def test_restore_that_cannot_return_gives_up() -> None:
    p = CannotReturn([Status.RUNNING, Status.FAIL], Status.GIVEUP)
    r = p.run(CALL)
    assert r.outcome is Outcome.GIVEUP and not r.restored and p.restored == 1
    assert "giving up" in r.message


@pytest.mark.parametrize("bad", [Status.FAIL, Status.SUCCESS, Status.RUNNING, True, "giveup"])
def test_restore_returning_anything_else_is_type_error(bad: object) -> None:
    with pytest.raises(TypeError, match="restore"):
        CannotReturn([Status.FAIL], bad).run(CALL)


class Recording(Scripted):
    """Records every hook call in order, terminate's outcome included."""

    def __init__(self, steps: list[object], **kw: object) -> None:
        super().__init__(steps, **kw)  # type: ignore[arg-type]
        self.calls: list[str] = []

    def restore(self) -> None:
        self.calls.append("restore")

    def terminate(self, outcome: Outcome) -> None:
        self.calls.append(f"terminate:{outcome.value}")

    def learned(self) -> dict[str, object]:
        self.calls.append("learned")
        return {}


@pytest.mark.parametrize(("steps", "surprise_at", "ending", "calls"), [
    ([Status.RUNNING, Status.SUCCESS], -1, Outcome.OK, ["terminate:ok", "learned"]),
    ([Status.FAIL], -1, Outcome.FAIL, ["restore", "terminate:fail", "learned"]),
    ([Status.GIVEUP], -1, Outcome.GIVEUP, ["terminate:giveup", "learned"]),
    ([Status.RUNNING], 2, Outcome.FAIL, ["restore", "terminate:fail", "learned"]),
])
def test_terminate_is_called_once_with_the_ending_after_restore(
        steps: list[object], surprise_at: int, ending: Outcome, calls: list[str]) -> None:
    p = Recording(steps, surprise_at=surprise_at)
    assert p.run(CALL).outcome is ending
    assert p.calls == calls


def test_terminate_sees_giveup_when_restore_cannot_return_or_ticks_run_out() -> None:
    class Stuck(Recording):
        def restore(self) -> Status:  # type: ignore[override]
            self.calls.append("restore")
            return Status.GIVEUP

    p = Stuck([Status.FAIL])
    assert p.run(CALL).outcome is Outcome.GIVEUP
    assert p.calls == ["restore", "terminate:giveup", "learned"]
    q = Recording([Status.RUNNING])
    q.max_ticks = 5
    assert q.run(CALL).outcome is Outcome.GIVEUP and q.calls == ["terminate:giveup", "learned"]


def test_a_hook_that_raises_still_stops_all_motion() -> None:
    p = Recording(["not a status"])
    with pytest.raises(TypeError, match="step"):
        p.run(CALL)
    assert p.calls == ["terminate:giveup"]  # motion stopped; nothing learned from a crash


@pytest.mark.parametrize(("forced", "ending", "restored"), [
    ("giveup", Outcome.GIVEUP, False), ("fail", Outcome.FAIL, True)])
def test_a_forced_ending_reaches_the_inner_primitives_terminate(
        forced: str, ending: Outcome, restored: bool) -> None:
    # Stopping the base after the Give up is the backend's (tests/sim/test_give_up_stops.py).
    from sim.injection import ForcedPattern, Injected, Injector

    clock = [0.0]
    inner = Recording([Status.RUNNING])

    def step_clock() -> float:
        clock[0] += 0.1
        return clock[0]

    injector = Injector(step_clock, pattern=ForcedPattern((forced,), after=0.5))  # type: ignore
    r = Injected(lambda _: inner, injector).run(CALL)
    assert r.outcome is ending and "forced" in r.message and r.restored is restored
    assert inner.calls[-2:] == [f"terminate:{ending.value}", "learned"]
    assert ("restore" in inner.calls) is restored  # a forced Fail restores, a Give up does not


def test_a_wrapper_whose_choice_fails_still_reports_the_real_error() -> None:
    from sim.injection import Injected, Injector

    def choose(call: Call) -> ActionPrimitive:
        raise LookupError("no SEARCH for shelf_z")

    with pytest.raises(LookupError, match="shelf_z"):  # not an AssertionError from terminate
        Injected(choose, Injector(lambda: 0.0)).run(CALL)
