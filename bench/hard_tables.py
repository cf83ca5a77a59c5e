"""Hard tables for the checker: where budgets, not structure, decide the verdict (issue #20).

A seeded generator of missions made of 6-row *blocks* (MOVE_TO, SEARCH, APPROACH, CHANGE,
PICK_OUT, RELEASE) with retry budgets of 1-3, a shared counter ``k`` that every block's
CHANGE counts down, forward skips (an exhausted MOVE_TO budget jumps to the next block) and
back edges (p = 0.3: a failed RELEASE retries from an earlier block's MOVE_TO, on a budget)
that merge blocks into large SCCs. One block at about 80 % depth carries the planted case:

* ``proved``: nothing planted; every obligation holds;
* ``stuck``: that block's SEARCH needs ``k > 0``, which the shared counter can have spent;
* ``livelock``: that block's APPROACH Fail goes back to SEARCH without a budget;
* ``budget-refuted``: that block's MOVE_TO counts its Fails in ``n`` (``on_fail``) on a
  budget of 2 retries (so 3 Fails, the last one exhausted) while the invariant says
  ``n <= 2`` — only the exact budget tells;
* ``budget-proved``: the same on a budget of 1 retry (2 Fails), so the invariant holds —
  again only the exact budget tells (the counter-free graph lets ``n`` reach 3).

Used by ``bench/check_scaling.py --hard`` and by the differential tests.
"""

from __future__ import annotations

import random

__all__ = ["CASES", "BLOCK", "hard_mission_text"]

CASES = ("proved", "stuck", "livelock", "budget-refuted", "budget-proved")
BLOCK = 6

_HEADER = """mission: hard_{case}_{n}
vars:
  k: {{type: int, min: 0, max: 3, init: 3}}
  n: {{type: int, min: 0, max: 3, init: 0}}
  holding: {{type: bool, init: false, physical: true}}
invariants:
  few_fails: n <= 2
rows:
  - {{id: 0, primitive: START, ok: 3}}
  - {{id: 1, primitive: GOAL}}
  - {{id: 2, primitive: GIVEUP}}
"""


def hard_mission_text(rows: int, seed: int, case: str = "proved", max_retries: int = 3) -> str:
    """A mission of about ``rows`` rows of the shape in the module docstring; the drawn budgets
    are 1..``max_retries`` (a smaller bound keeps the explicit oracle's product of budget
    counters small enough for differential tests at 20-40 rows; the planted budgets stay)."""
    if case not in CASES:
        raise ValueError(f"unknown case {case!r} (expected one of {', '.join(CASES)})")
    rng = random.Random(f"{seed}:{rows}:{case}")
    blocks = max(1, (rows - 3) // BLOCK)
    bug = min(blocks - 1, (blocks * 4) // 5)
    goal, giveup = 1, 2
    lines = [_HEADER.format(case=case.replace("-", "_"), n=rows)]

    def budget() -> int:
        return rng.randint(1, max_retries)

    for b in range(blocks):
        base = 3 + BLOCK * b
        move, search, approach, change, pick, release = range(base, base + BLOCK)
        nxt = goal if b == blocks - 1 else base + BLOCK
        planted = b == bug
        move_fail = f"fail: {move}, retries: {budget()}"
        if b < blocks - 1 and rng.random() < 0.2:
            move_fail += f", exhausted: {base + BLOCK}"  # forward skip
        move_extra = ""
        if planted and case in ("budget-refuted", "budget-proved"):
            tries = 2 if case == "budget-refuted" else 1  # R retries: R + 1 Fails in all
            move_fail = f"fail: {move}, retries: {tries}"
            move_extra = ", on_fail: n == old(n) + 1"
        search_pre = ', pre: "k > 0"' if planted and case == "stuck" else ""
        approach_fail = f"fail: {search}" if planted and case == "livelock" \
            else f"fail: {search}, retries: {budget()}"
        if b > 0 and rng.random() < 0.3:
            back = 3 + BLOCK * rng.randrange(max(0, b - 3), b)
            release_fail = f"fail: {back}, retries: {budget()}"  # back edge: a bigger SCC
        else:
            release_fail = f"fail: {giveup}"
        lines += [
            f"  - {{id: {move}, primitive: MOVE_TO, post: not holding, ok: {search}, "
            f"{move_fail}{move_extra}}}",
            f"  - {{id: {search}, primitive: SEARCH{search_pre}, ok: {approach}, "
            f"fail: {change}}}",
            f"  - {{id: {approach}, primitive: APPROACH, ok: {pick}, {approach_fail}}}",
            f"  - {{id: {change}, primitive: CHANGE, ok_if: k > 0, "
            f"post: k == old(k) - 1, ok: {move}, fail: {giveup}}}",
            f"  - {{id: {pick}, primitive: PICK_OUT, post: holding, ok: {release}, "
            f"fail: {approach}, retries: {budget()}}}",
            f"  - {{id: {release}, primitive: RELEASE, pre: holding, post: not holding, "
            f"ok: {nxt}, {release_fail}}}",
        ]
    return "\n".join(lines) + "\n"
