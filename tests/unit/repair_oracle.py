"""Exhaustive enumeration of a mission's repair edit space: the oracle the repair search is
checked against (explicit-state engine, so it shares no solver with the search)."""

from __future__ import annotations

from itertools import combinations

from proofs import check
from repair.edits import EditSpace, apply_edits

__all__ = ["cheapest_by_enumeration"]


def cheapest_by_enumeration(space: EditSpace, max_edits: int,
                            below: int | None = None) -> int | None:
    """The minimum total cost of an edit set (at most ``max_edits`` edits, costing less than
    ``below`` when given) after which the explicit engine proves everything; None if none."""
    edits = space.edits()
    best: int | None = None
    for k in range(max_edits + 1):
        for combo in combinations(edits, k):
            cost = sum(e.cost for e in combo)
            if (below is not None and cost >= below) or (best is not None and cost >= best):
                continue
            if not space.valid(combo):
                continue
            mission = apply_edits(space.mission, combo, space.budget)
            if check(mission, engine="explicit").all_proved:
                best = cost
    return best


