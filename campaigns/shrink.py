"""Shrinking a failing run to a minimal fault schedule.

A failing campaign run is replayed as the :class:`~campaigns.fault_plans.Schedule` of outcomes
its fault plan chose (the backend keeps fault choices and post choices on separate RNG
streams, so this reproduces it exactly). The shrinker then looks for a smaller schedule that
fails *the same way* (same status, same check, same row):

1. every cyclic schedule of length 1, 2 and 3 over the outcomes the run used, best first
   (a livelock's witness is often just ``fail`` repeated);
2. otherwise delta debugging (ddmin) over the recorded schedule, then replacing single
   entries with ``ok`` — Hypothesis-style: shorter first, then "simpler" outcomes.

Candidates are ordered by (schedule length, steps of the run), and the search has a budget of
test runs so it always ends.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from campaigns.fault_plans import Schedule
from planner.executor import RunResult
from spec.model import Outcome

__all__ = ["Shrunk", "Signature", "ddmin", "shrink_schedule", "signature"]

T = TypeVar("T")

#: How a run failed: (status, check, row); check and row are "" / -1 when not a violation.
Signature = tuple[str, str, int]

#: Runs one schedule (with the failing run's seed) and returns the result and the choices made.
Runner = Callable[[Schedule], tuple[RunResult, tuple[Outcome, ...]]]


def signature(result: RunResult) -> Signature:
    v = result.violation
    if v is not None:
        return (result.status.value, v.check, v.row)
    return (result.status.value, "", -1)


@dataclass(frozen=True, slots=True)
class Shrunk:
    signature: Signature
    schedule: tuple[Outcome, ...]
    steps: int                 # steps of the shrunk run
    original_choices: int
    original_steps: int
    tests: int                 # runs the shrinker spent
    result: RunResult


def shrink_schedule(choices: tuple[Outcome, ...], original: RunResult, run: Runner, *,
                    budget: int = 600) -> Shrunk:
    """Shrink ``choices`` (the failing run's outcomes) to a minimal schedule failing alike."""
    want = signature(original)
    tests = 0
    best: tuple[tuple[int, int], tuple[Outcome, ...], RunResult] | None = None

    def attempt(schedule: tuple[Outcome, ...]) -> bool:
        nonlocal tests, best
        if tests >= budget or not schedule:
            return False
        tests += 1
        result, used = run(Schedule(schedule))
        if signature(result) != want:
            return False
        # A cyclic schedule longer than what the run consumed can be cut to what it used.
        effective = schedule if len(used) >= len(schedule) else schedule[:max(len(used), 1)]
        key = (len(effective), result.steps)
        if best is None or key < best[0]:
            best = (key, effective, result)
        return True

    attempt(choices)  # the recorded run itself: the fallback answer
    if best is None:  # not reproducible as a schedule (should not happen): report as is
        return Shrunk(want, choices, original.steps, len(choices), original.steps, tests,
                      original)
    alphabet = sorted(set(choices) | {Outcome.OK}, key=list(Outcome).index)
    for length in (1, 2, 3):
        found = False
        for combo in itertools.product(alphabet, repeat=length):
            found |= attempt(tuple(combo))
        if found:
            break
    if best[0][0] > 3:
        current = best[1]
        current = ddmin(current, attempt)
        for k in range(len(current)):
            if current[k] is not Outcome.OK:
                simpler = current[:k] + (Outcome.OK,) + current[k + 1:]
                if attempt(simpler):
                    current = simpler
    _, schedule, result = best
    return Shrunk(want, schedule, result.steps, len(choices), original.steps, tests, result)


def ddmin(items: tuple[T, ...], test: Callable[[tuple[T, ...]], bool]) -> tuple[T, ...]:
    """Classic delta debugging (Zeller's ddmin): drop chunks of ``items`` while ``test`` (True:
    "still fails the same way") holds; a last single item is tried away too. The one shrinker
    of the campaigns: fault schedules here, a simulated run's fault list in
    :func:`campaigns.world_campaign.shrink_faults`. A ``test`` that has spent its budget just
    answers False, which ends the search.
    """
    n = 2
    while items:
        if len(items) == 1:
            if test(()):
                items = ()
            break
        size = max(len(items) // n, 1)
        chunks = [items[i:i + size] for i in range(0, len(items), size)]
        reduced = False
        for k in range(len(chunks)):
            complement = tuple(x for j, c in enumerate(chunks) if j != k for x in c)
            if test(complement):
                items, n, reduced = complement, max(n - 1, 2), True
                break
        if not reduced:
            if n >= len(items):
                break
            n = min(n * 2, len(items))
    return items
