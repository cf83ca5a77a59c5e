"""Issue 16: the contract violations of the 50-run sim campaign (seed 8), replayed.

- Run 48: the guarded close left a weak grip (thumb 15 N, the fingers opposite 8 and 5 N) on
  a 0.26 m book; it slid out of the hand during the pull and PICK_OUT's restore left the book
  pushed 27 mm deeper into the shelf (``near`` false after a Fail). The grip is now firmed up to
  force floors after the close (``SqueezePlan``).

Run 47 (the book knocked out of the grip on the desk's edge during RELEASE's tip-up) needs 126 s
of simulated mission before its RELEASE, too long for a test; its parts are covered by
``tests/unit/test_grasp_monitor_debounce.py`` (the one-tick unload it recorded) and by the
campaign itself (``tests/sim/test_mission_campaign.py``).
"""

from __future__ import annotations

import pytest

from backends.binding import load_binding
from backends.bound import find_binding
from backends.mujoco_campaign import replay_run
from campaigns.world_campaign import WorldRun
from planner.verification import verify
from primitives.manipulation.motion_player import MotionPlayer
from sim.world_loader import load_world, resolve_world_path
from spec.bundled import resolve_mission_path
from spec.loader import load_mission


def _run_48_to_its_pick_out() -> WorldRun:
    mission = load_mission(resolve_mission_path("book_fetch"))
    binding = load_binding(find_binding(mission, None))
    world = load_world(resolve_world_path(binding.world_arg() or "office"))
    return replay_run(mission, world, 8, 48, None, verify(mission), step_limit=5,
                      binding=binding)


@pytest.mark.slow
def test_run_48_the_grip_holds_through_the_pull() -> None:
    """Campaign seed 8, run 48, replayed up to its PICK_OUT (wheel slip, the appearance gap):
    PICK_OUT succeeds and the run so far is a path of the proved model."""
    run = _run_48_to_its_pick_out()
    picks = [o for o in run.outcomes if o[1] == "PICK_OUT"]
    assert picks and picks[0][2] == "ok", run.outcomes
    assert run.conformant, run.reason


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason=(
    "issue 16, session 6: after merging main (25 commits, among them MOVE_TO's sighting gate "
    "and localisation changes) the replay of run 48 reaches its PICK_OUT differently and the "
    "grip holds without the firm-up too (PICK_OUT ok in 12.9 s), so this control no longer "
    "plants run 48's weak grip; not diagnosed which change. It needs a scene that reproduces "
    "the weak grip directly (thumb 15 N, fingers opposite 8 and 5 N) instead of a replay"))
def test_control_run_48_without_the_firm_up_loses_the_book(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The planted bug: the grip left as the position offsets made it (no firming up). The
    same replay's PICK_OUT then loses the book in the pull, as the campaign found."""
    monkeypatch.setattr(MotionPlayer, "_firm_up", lambda self, targets, state: False)
    run = _run_48_to_its_pick_out()
    picks = [o for o in run.outcomes if o[1] == "PICK_OUT"]
    assert picks and picks[0][2] == "fail", run.outcomes
