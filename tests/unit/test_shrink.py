"""The one shrinker (``campaigns.shrink.ddmin``): fault schedules of abstract runs and the fault
lists of simulated runs (``campaigns.world_campaign.shrink_faults``) are cut by the same code."""

from __future__ import annotations

from campaigns.shrink import ddmin
from campaigns.world_campaign import WorldRun, shrink_faults


def test_ddmin_finds_the_two_items_the_failure_needs() -> None:
    calls: list[tuple[int, ...]] = []

    def fails(items: tuple[int, ...]) -> bool:
        calls.append(items)
        return {2, 5} <= set(items)

    assert ddmin(tuple(range(8)), fails) == (2, 5)
    assert len(calls) < 40  # ddmin, not every subset (2^8)


def test_ddmin_drops_everything_when_nothing_is_needed_and_nothing_when_all_is() -> None:
    assert ddmin((1, 2, 3), lambda items: True) == ()
    assert ddmin((1, 2, 3), lambda items: len(items) == 3) == (1, 2, 3)
    assert ddmin((), lambda items: True) == ()


def _run(index: int, seed: int, keep: tuple[int, ...] | None, needed: frozenset[int],
         ran: list[tuple[int, ...] | None]) -> WorldRun:
    ran.append(keep)
    kept = tuple(range(6)) if keep is None else keep
    bad = needed <= set(kept)
    return WorldRun(index=index, seed=seed, status="violation" if bad else "goal",
                    reason="planted" if bad else "", conformant=True, delivered=not bad,
                    steps=len(kept), sim_seconds=1.0, wall_seconds=0.0,
                    faults=tuple({"i": i} for i in range(6)), kept=keep, outcomes=(),
                    restores=(), check="post" if bad else "")


class _Fn:
    def __init__(self, needed: set[int]) -> None:
        self.needed = frozenset(needed)
        self.ran: list[tuple[int, ...] | None] = []

    def __call__(self, index: int, seed: int, keep: tuple[int, ...] | None = None) -> WorldRun:
        return _run(index, seed, keep, self.needed, self.ran)


def test_shrink_faults_keeps_only_the_fault_the_failure_needs() -> None:
    fn = _Fn({4})
    failing = fn(3, 99)
    shrunk = shrink_faults(fn, failing, budget=50)
    assert shrunk.keep == (4,) and shrunk.run.kept == (4,) and shrunk.run.status == "violation"
    assert shrunk.tests == len(fn.ran) - 1 and all(k is not None for k in fn.ran[1:])


def test_shrink_faults_stops_at_its_budget() -> None:
    fn = _Fn({0, 5})
    shrunk = shrink_faults(fn, fn(0, 1), budget=2)
    assert shrunk.tests == 2 and len(fn.ran) == 3  # the failing run + two re-runs, no more
    assert {0, 5} <= set(shrunk.keep)
