"""A sim campaign's summary reports the GOAL rate over the runs where GOAL was possible.

A run whose target vanished, in which a forced Give up fired, or whose SEARCH of the shelf
holding the target was forced to Fail (the table never searches a shelf twice) must end in
GIVEUP (the contract), so it is left out of the fidelity rate; a drawn forced Give up that
never fired (the run ended first), a vanished target a shrink dropped, or a forced Fail of
another primitive run does not exclude a run.
Books left on no support are counted per run.
"""

from __future__ import annotations

from typing import Any

from campaigns.calibration import estimate_rates
from campaigns.world_campaign import WorldRun
from campaigns.world_summary import WorldCampaignResult

ABSENT = {"fault": "TargetFault", "kind": "absent", "at": 3.0, "swap_with": None}
MOVED = {"fault": "TargetFault", "kind": "moved", "at": 0.0, "swap_with": None}
GIVEUP = {"fault": "ForcedFailure", "at": 40.0, "outcome": "giveup"}


def _run(index: int, status: str, faults: tuple[dict[str, Any], ...] = (),
         forced: tuple[tuple[int, str, float], ...] = (), kept: tuple[int, ...] | None = None,
         dropped: tuple[str, ...] = (), target_searches: tuple[int, ...] = ()) -> WorldRun:
    return WorldRun(index=index, seed=index, status=status, reason="", conformant=True,
                    delivered=status == "goal", steps=5, sim_seconds=60.0, wall_seconds=1.0,
                    faults=faults, kept=kept, outcomes=((1, "MOVE_TO", "ok", 10.0),),
                    restores=(), forced=forced, dropped=dropped,
                    target_searches=target_searches)


def _result(runs: list[WorldRun]) -> WorldCampaignResult:
    return WorldCampaignResult("book_fetch", "sim", tuple(runs), 8, 1, "local", 10.0,
                               estimate_rates(o for r in runs for o in r.outcomes), 0.6, ())


def test_possible_runs_leave_out_only_vanished_targets_and_forced_giveups_that_fired() -> None:
    runs = [
        _run(0, "goal", (MOVED,)),                                   # possible: moved, found
        _run(1, "giveup", (ABSENT,)),                                # target vanished
        _run(2, "giveup", (GIVEUP,), forced=((3, "giveup", 40.0),)),  # forced Give up fired
        _run(3, "giveup", (GIVEUP,)),              # drawn, never fired: possible, not GOAL
        _run(4, "goal", (ABSENT, GIVEUP), kept=(1,)),   # shrunk: the vanishing dropped
        _run(5, "goal", forced=((2, "fail", 12.0),), target_searches=(3,)),  # not that SEARCH
        _run(6, "giveup", forced=((3, "fail", 30.0),), target_searches=(3,)),  # lost the shelf
    ]
    assert [r.goal_possible for r in runs] == [True, False, False, True, True, True, False]
    res = _result(runs)
    assert res.possible_goal_rate()[:2] == (3, 4)
    lo, hi = res.possible_goal_rate()[2:]
    assert 0.0 < lo < 0.75 < hi < 1.0
    text = res.summary_text()
    assert ("GOAL rate where GOAL was possible (target not vanished, no forced Give up, no "
            "forced Fail of the target shelf's SEARCH): 0.750") in text
    assert ("3 of 4 runs; runs that could only give up 3; not GOAL although possible: "
            "runs 3") in text
    assert "GOAL rate 0.429" in text   # the overall rate is still printed beside it
    d = res.to_dict()
    assert d["goal_possible"]["goal"] == 3 and d["goal_possible"]["runs"] == 4
    assert [r["goal_possible"] for r in d["run_list"]] == [True, False, False, True, True, True,
                                                           False]


def test_dropped_books_are_counted_and_named_by_run() -> None:
    clean = _result([_run(0, "goal"), _run(1, "giveup")])
    assert "books dropped (on no support at a run's end) 0\n" in clean.summary_text() + "\n"
    res = _result([_run(0, "goal"), _run(1, "giveup", dropped=("b07", "b02")),
                   _run(2, "goal", dropped=("b01",))])
    assert "books dropped (on no support at a run's end) 3 (runs 1, 2)" in res.summary_text()
    assert res.to_dict()["dropped_books"] == 3
    assert res.to_dict()["run_list"][1]["dropped"] == ["b07", "b02"]
